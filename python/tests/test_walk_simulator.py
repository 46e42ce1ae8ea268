"""The six-axis walk simulator from Python: known truth in, the sensitivity back out."""

import pytest

import gaitcal


def test_fit_recovers_the_sensitivity_of_a_simulated_walk_through_lost_landings():
    rec, strides = gaitcal.simulate_walk(
        3, sensitivity=1.05, turn_deg=10.0, lost_impact_mps=(0.3, 0.2), gyro_noise_dps=0.1, acc_noise_mps2=0.02
    )
    assert len(strides) == 6 and {"start_s", "end_s", "dx_m", "dz_m"} <= set(strides[0])
    assert rec.gyro.shape == (len(rec), 3) and rec.rate_hz == 200.0
    # The simulated foot creeps out of its stances: a strict stance threshold keeps the rests still.
    step = gaitcal.fit_recording(rec, strides, axes="all", bracket=(0.7, 1.4), stance_dps=2.0, detector="gyro")
    assert step.converged and step.sensitivity == pytest.approx(1.05, rel=5e-3)
    ramp = gaitcal.fit_recording(rec, strides, axes="all", bracket=(0.7, 1.4), stance_dps=2.0, detector="gyro", impact_step=False, strict=False)
    assert abs(ramp.sensitivity / 1.05 - 1) > 0.05


def test_a_bad_walk_is_an_error():
    with pytest.raises(gaitcal.GaitcalError, match="at least one stride"):
        gaitcal.simulate_walk(strides=0)
    with pytest.raises(gaitcal.GaitcalError, match="noise"):
        gaitcal.simulate_walk(gyro_noise_dps=-1.0)


def test_a_z_down_imu_is_named_for_its_frame():
    """An IMU in a z-down frame (x forward, y right, z down: the simulated walk turned half a
    turn about x) reads gravity from below at rest: the warning says so and how to turn it; the
    walk as recorded (z up) gets no such warning, and the 2-D fit that fails on the turned one
    carries it."""
    import warnings as w

    import numpy as np
    rec, strides = gaitcal.simulate_walk(5, strides=6)
    flip = np.array([1.0, -1.0, -1.0])
    down = gaitcal.Recording.from_arrays(rec.gyro * flip, rec.acc * flip, rec.rate_hz)
    with pytest.warns(gaitcal.GaitcalWarning, match="gravity from below at rest \\(its z axis 1[2-8][0-9]° from up\\)"):
        gaitcal.reconstruct_strides(down)
    with w.catch_warnings():
        w.simplefilter("ignore")
        assert not any("from below" in m for m in gaitcal.reconstruct_strides(rec).warnings)
        fit = gaitcal.fit_recording(down, strides, method="2d", strict=False)
    assert any('map=["acc_z=COLUMN:UNIT:-1"]' in m for m in fit.warnings)
