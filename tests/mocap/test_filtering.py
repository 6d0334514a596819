import numpy as np
import pinocchio as pin
import pytest
from scipy.signal import butter, filtfilt

from pinprbm.errors import InvalidInputError
from pinprbm.mocap.filtering import (
    butterworth,
    derivatives,
    derivatives_euclidean,
    filter_configurations,
    lowpass,
)


@pytest.mark.parametrize("cutoff", [2.0, 6.0, 12.0, 24.0])
def test_coefficients_are_scipy_butter(cutoff):
    """The filter's coefficients are scipy.signal.butter's 2nd-order low-pass at any cut-off."""
    b, a = butter(2, cutoff / 25.0)
    ours_b, ours_a = butterworth(50.0, cutoff)
    np.testing.assert_allclose(ours_b, b, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(ours_a, a, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("cutoff", [2.0, 6.0, 20.0])
def test_lowpass_is_scipy_filtfilt(cutoff):
    """The zero-lag low-pass equals scipy.signal.filtfilt on a drifting noisy signal."""
    signal = 5.0 + np.cumsum(np.random.default_rng(0).normal(size=(181, 7)), axis=0)
    b, a = butter(2, cutoff / 25.0)
    np.testing.assert_allclose(lowpass(signal, 50.0, cutoff), filtfilt(b, a, signal, axis=0),
                               atol=1e-9)


def test_lowpass_keeps_a_slow_sine_and_removes_a_fast_one():
    """A 0.5 Hz sine passes the 6 Hz filter within 0.1 %, a 20 Hz one is cut to under 2 %."""
    t = np.arange(300) / 100.0
    slow, fast = np.sin(2 * np.pi * 0.5 * t), np.sin(2 * np.pi * 20.0 * t)
    inner = slice(50, 250)  # away from the ends
    assert np.max(np.abs(lowpass(slow, 100.0, 6.0) - slow)[inner]) < 1e-3
    assert np.max(np.abs(lowpass(fast, 100.0, 6.0))[inner]) < 0.02


def _gain(b, a, frequency, rate):
    """|H(e^jw)| of the filter (b, a) at `frequency` [Hz]."""
    z = np.exp(-1j * 2 * np.pi * frequency / rate * np.arange(3))
    return abs(b @ z / (a @ z))


@pytest.mark.parametrize(("rate", "cutoff"), [(50.0, 6.0), (100.0, 6.0), (200.0, 40.0)])
def test_gain_is_one_half_at_the_cut_off(rate, cutoff):
    """Butterworth's -3 dB: each pass has gain 1/sqrt(2) at the cut-off, both passes 1/2.

    Hand values of the 2nd-order Butterworth with a pre-warped cut-off: |H| = 1/sqrt(2) at the
    cut-off, 1 at zero frequency and 0 at half the rate. Run forwards and backwards, a steady
    sine at the cut-off comes out at half its amplitude with no phase shift (the start-up
    transient, a few tens of samples, is left out).
    """
    b, a = butterworth(rate, cutoff)
    assert _gain(b, a, cutoff, rate) == pytest.approx(1 / np.sqrt(2), abs=1e-12)
    assert _gain(b, a, 0.0, rate) == pytest.approx(1.0, abs=1e-12)
    assert _gain(b, a, rate / 2, rate) == pytest.approx(0.0, abs=1e-12)
    t = np.arange(2000) / rate
    sine = np.sin(2 * np.pi * cutoff * t + 0.3)
    inner = slice(500, 1500)
    np.testing.assert_allclose(lowpass(sine, rate, cutoff)[inner], 0.5 * sine[inner], atol=1e-9)


def test_central_differences_of_a_sine_on_a_joint(subject):
    """A knee swinging as A sin(w t) has the velocity and acceleration of central differences.

    Hand values: the central difference of A sin(w t) over +-h is A w cos(w t) sin(w h)/(w h),
    the second difference -A w^2 sin(w t) (sin(w h/2)/(w h/2))^2 (0.07 % and 0.03 % below the
    derivatives at 1 Hz and 50 Hz); the ends are one-sided. Every other joint stays still.
    """
    model = subject.human.model
    rate, amplitude, w = 50.0, 0.4, 2 * np.pi * 1.0
    h, t = 1 / rate, np.arange(60) / rate
    knee = model.joints[model.getJointId("left_knee_Z")]
    q = np.tile(subject.q_static, (t.size, 1))
    q[:, knee.idx_q] += amplitude * np.sin(w * t)
    v, a = derivatives(model, q, rate)
    expected_v = amplitude * w * np.cos(w * t) * np.sin(w * h) / (w * h)
    expected_a = -amplitude * w**2 * np.sin(w * t) * (np.sin(w * h / 2) / (w * h / 2)) ** 2
    x = q[:, knee.idx_q]
    expected_v[0], expected_v[-1] = (x[1] - x[0]) / h, (x[-1] - x[-2]) / h
    expected_a[0], expected_a[-1] = expected_a[1], expected_a[-2]
    np.testing.assert_allclose(v[:, knee.idx_v], expected_v, atol=1e-9)
    np.testing.assert_allclose(a[:, knee.idx_v], expected_a, atol=1e-8)
    others = np.arange(model.nv) != knee.idx_v
    assert np.abs(v[:, others]).max() < 1e-12 and np.abs(a[:, others]).max() < 1e-9


def test_euclidean_derivatives_of_a_sine():
    """Velocity and acceleration of a point moving as A sin(w t): central differences by hand.

    The second derivative is the central difference of the first (over +-2h in all):
    -A w^2 sin(w t) (sin(w h)/(w h))^2 away from the two frames at each end.
    """
    rate, amplitude, w = 50.0, 0.25, 2 * np.pi * 0.8
    h, t = 1 / rate, np.arange(100) / rate
    x = np.column_stack([amplitude * np.sin(w * t), np.full(t.size, 1.0)])
    first, second = derivatives_euclidean(x, rate)
    shrink = np.sin(w * h) / (w * h)
    inner = slice(2, -2)
    np.testing.assert_allclose(first[1:-1, 0], (amplitude * w * np.cos(w * t) * shrink)[1:-1],
                               atol=1e-12)
    np.testing.assert_allclose(second[inner, 0],
                               (-amplitude * w**2 * np.sin(w * t) * shrink**2)[inner], atol=1e-10)
    assert np.abs(first[:, 1]).max() == 0.0 and np.abs(second[:, 1]).max() == 0.0


def test_cutoff_at_nyquist_and_short_signals_are_refused():
    """A cut-off at half the rate and a signal shorter than the padding are refused."""
    with pytest.raises(InvalidInputError, match="half the rate"):
        lowpass(np.zeros(100), 50.0, 25.0)
    with pytest.raises(InvalidInputError, match="at least 10 frames"):
        lowpass(np.zeros(9), 50.0, 6.0)


def test_configuration_derivatives_of_a_steady_turn(subject):
    """A root turning at a steady rate has that velocity and no acceleration, after filtering."""
    model = subject.human.model
    rate, omega = 50.0, np.array([0.0, 0.0, 0.0, 0.3, -0.2, 0.5])  # [rad/s], local frame
    velocity = np.r_[omega, np.zeros(model.nv - 6)]
    q = np.array([pin.integrate(model, subject.q_static, velocity * k / rate) for k in range(60)])
    smooth = filter_configurations(model, q, rate)
    v, a = derivatives(model, smooth, rate)
    inner = slice(15, -15)  # the filter's start-up transient (as filtfilt's) stays at the ends
    np.testing.assert_allclose(v[inner], np.tile(velocity, (30, 1)), atol=1e-5)
    np.testing.assert_allclose(a[inner], 0.0, atol=1e-4)
