"""strapdown against a numpy / cumulative_trapezoid implementation of docs/method.md."""

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

import gaitcal

G0 = 9.80665


def reference(omega, fx, fz, fs, theta0, drift):
    """docs/method.md, the way a careful numpy user writes it."""
    dt = 1.0 / fs
    theta = theta0 + cumulative_trapezoid(omega, dx=dt, initial=0)
    ax = np.cos(theta) * fx - np.sin(theta) * fz
    az = np.sin(theta) * fx + np.cos(theta) * fz - G0
    vx = cumulative_trapezoid(ax, dx=dt, initial=0)
    vz = cumulative_trapezoid(az, dx=dt, initial=0)
    if drift == "linear":
        ramp = np.linspace(0.0, 1.0, len(vx))
        vx = vx - vx[-1] * ramp
        vz = vz - vz[-1] * ramp
    x = cumulative_trapezoid(vx, dx=dt, initial=0)
    z = cumulative_trapezoid(vz, dx=dt, initial=0)
    return theta, vx, vz, x, z


@pytest.mark.parametrize("n,fs,drift", [(2, 100.0, "linear"), (50, 100.0, "none"), (3000, 1000.0, "linear"), (5000, 204.8, "none"), (20000, 500.0, "linear")])
def test_matches_the_numpy_reference_to_1e10(n, fs, drift):
    rng = np.random.default_rng(n)
    t = np.arange(n) / fs
    omega = 3.0 * np.sin(2 * np.pi * 0.7 * t) + 0.1 * rng.standard_normal(n)
    fx = 2.0 * np.cos(2 * np.pi * 1.3 * t) + 0.05 * rng.standard_normal(n)
    fz = G0 + np.sin(2 * np.pi * 0.9 * t)
    theta0 = -0.6
    traj = gaitcal.strapdown(omega, fx, fz, fs, theta0=theta0, drift=drift)
    for got, want in zip((traj.theta, traj.vx, traj.vz, traj.x, traj.z), reference(omega, fx, fz, fs, theta0, drift)):
        assert got.dtype == np.float64
        assert np.max(np.abs(got - want)) <= 1e-10 * max(1.0, np.max(np.abs(want)))
    assert traj.displacement == (traj.x[-1], traj.z[-1])
    np.testing.assert_allclose(traj.time, np.arange(n) / fs, rtol=1e-14)
    assert len(traj) == n


def test_a_level_foot_at_rest_goes_nowhere():
    n = 1000
    traj = gaitcal.strapdown(np.zeros(n), np.zeros(n), np.full(n, G0), 1000.0)
    assert traj.displacement == (0.0, 0.0)
    assert np.all(traj.theta == 0.0)


def test_the_prepared_strapdown_is_the_search_pass():
    rng = np.random.default_rng(7)
    n, fs = 1500, 1000.0
    rate = 0.5 * np.sin(np.linspace(0, 6, n)) + 0.01 * rng.standard_normal(n)
    fx = rng.standard_normal(n)
    fz = G0 + rng.standard_normal(n)
    sd = gaitcal.Strapdown(rate, fx, fz, fs, theta0=-0.4)
    assert len(sd) == n
    for s in [0.6, 1.0, 1.3]:
        _, _, _, x, z = reference(rate / s, fx, fz, fs, -0.4, "linear")
        dx, dz = sd.displacement(s)
        assert abs(dx - x[-1]) < 1e-12 and abs(dz - z[-1]) < 1e-12
        assert sd.trajectory(s).displacement == pytest.approx((dx, dz), abs=1e-12)
    with pytest.raises(gaitcal.ParameterError):
        sd.displacement(0.0)


def test_inputs_of_any_layout_give_the_same_trajectory_and_outputs_are_read_only():
    """float64 contiguous arrays are borrowed; float32, strided views, int and lists are converted
    once by numpy. All give the float64 result; the returned arrays cannot be written (the
    Trajectory is immutable: a write would otherwise change what the next read returns)."""
    rng = np.random.default_rng(3)
    n, fs = 4001, 200.0
    omega = rng.standard_normal(n)
    fx, fz = rng.standard_normal(n), G0 + rng.standard_normal(n)
    as32 = [a.astype(np.float32) for a in (omega, fx, fz)]
    want = gaitcal.strapdown(*[a.astype(np.float64) for a in as32], fs, theta0=0.2)
    wide = [np.repeat(a, 3)[::3] for a in (omega, fx, fz)]
    assert not wide[0].flags.c_contiguous
    for args in (as32, [a.astype(np.float64) for a in as32][:1] + as32[1:]):
        got = gaitcal.strapdown(*args, fs, theta0=0.2)
        np.testing.assert_array_equal(got.x, want.x)
    np.testing.assert_array_equal(gaitcal.strapdown(*wide, fs).z, gaitcal.strapdown(omega, fx, fz, fs).z)
    ints = gaitcal.strapdown(np.zeros(n, dtype=np.int64), [0] * n, np.full(n, 10, dtype=np.int32), fs)
    np.testing.assert_array_equal(ints.z, gaitcal.strapdown(np.zeros(n), np.zeros(n), np.full(n, 10.0), fs).z)
    traj = gaitcal.strapdown(omega, fx, fz, fs)
    for a in (traj.time, traj.theta, traj.vx, traj.vz, traj.x, traj.z):
        assert a.dtype == np.float64 and a.flags.c_contiguous and not a.flags.writeable
        with pytest.raises(ValueError):
            a[0] = 1.0
    assert traj.x is traj.x  # one array, not a copy per read
    with pytest.raises(TypeError, match="omega_radps must be a 1-D array"):
        gaitcal.strapdown(np.zeros((n, 2)), fx, fz, fs)
    with pytest.raises(TypeError, match="fx_mps2 must be a 1-D array"):
        gaitcal.strapdown(omega, "abc", fz, fs)


def test_a_non_finite_input_is_named_with_its_index():
    n = 100
    fz = np.full(n, G0)
    fz[37] = np.inf
    with pytest.raises(gaitcal.GaitcalError, match=r"fz.*37"):
        gaitcal.strapdown(np.zeros(n), np.zeros(n), fz, 100.0)
    omega = np.zeros(n)
    omega[5] = np.nan
    with pytest.raises(gaitcal.GaitcalError, match=r"gyroscope rate.*5"):
        gaitcal.Strapdown(omega, np.zeros(n), np.full(n, G0), 100.0)
