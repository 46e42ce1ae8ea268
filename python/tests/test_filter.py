"""filtfilt, butter_lowpass and decimate against scipy."""

import numpy as np
import pytest
import scipy.signal

import gaitcal

RATES = [100.0, 200.0, 500.0, 1000.0]
CUTOFFS = [1.0, 5.0, 15.0, 40.0]
LENGTHS = [10, 11, 17, 100, 1_000, 10_000, 100_000]


def cases():
    for fs in RATES:
        for fc in CUTOFFS:
            if fc < fs / 2:
                for n in LENGTHS:
                    yield fs, fc, n


@pytest.mark.parametrize("fs,fc,n", list(cases()))
def test_filtfilt_matches_scipy_to_1e12_relative(fs, fc, n):
    rng = np.random.default_rng(int(fs * 1000 + fc * 10 + n))
    # A raw gyroscope rides on a large offset; a calibrated one does not.
    offset = 1310.0 if n % 2 else 0.0
    x = offset + np.cumsum(rng.standard_normal(n)) + 5.0 * rng.standard_normal(n)
    want = scipy.signal.filtfilt(*scipy.signal.butter(2, fc, fs=fs), x)
    got = gaitcal.filtfilt(x, fs, cutoff_hz=fc)
    assert got.dtype == np.float64 and got.shape == x.shape
    assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(x))


def test_matlab_padding_is_scipy_with_padlen_6():
    x = np.random.default_rng(3).standard_normal(500) + 2.0
    b, a = scipy.signal.butter(2, 15.0, fs=1000.0)
    want = scipy.signal.filtfilt(b, a, x, padlen=6)
    got = gaitcal.filtfilt(x, 1000.0, padding="matlab")
    assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(x))


@pytest.mark.parametrize("fs,fc", [(1000.0, 15.0), (1000.0, 1.0), (100.0, 40.0), (204.8, 15.0)])
def test_butter_coefficients_match_scipy(fs, fc):
    b, a = gaitcal.butter_lowpass(fc, fs)
    wb, wa = scipy.signal.butter(2, fc, fs=fs)
    np.testing.assert_allclose(b, wb, rtol=1e-14, atol=0)
    np.testing.assert_allclose(a, wa, rtol=1e-14, atol=1e-16)


def test_any_numeric_array_like_is_accepted_and_float64_comes_out():
    base = np.arange(200) % 7
    want = gaitcal.filtfilt(base.astype(np.float64), 100.0)
    for x in [base.astype(np.int32), base.astype(np.float32), list(base), tuple(base)]:
        got = gaitcal.filtfilt(x, 100.0)
        assert got.dtype == np.float64
        np.testing.assert_array_equal(got, want)
    wide = np.zeros(400)
    wide[::2] = base
    strided = wide[::2]
    assert not strided.flags["C_CONTIGUOUS"]
    np.testing.assert_array_equal(gaitcal.filtfilt(strided, 100.0), want)


def test_decimate_keeps_every_qth_sample():
    x = np.arange(1001.0)
    np.testing.assert_array_equal(gaitcal.decimate(x, 5), x[::5])
    assert len(gaitcal.decimate(x, 3)) == len(x[::3])


def test_only_order_2_is_supported():
    with pytest.raises(gaitcal.ParameterError, match="order 4"):
        gaitcal.butter_lowpass(15.0, 1000.0, order=4)
    with pytest.raises(gaitcal.ParameterError, match="order 3"):
        gaitcal.filtfilt(np.ones(100), 1000.0, order=3)
