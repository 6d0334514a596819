"""Zero-lag low-pass filtering and derivatives of trajectories, on Pinocchio's Lie groups.

Kinematics and forces are filtered at the same cut-off (default 6 Hz): filtering them
differently creates artefacts in joint moments (Kristianslund, Krosshaug & van den Bogert 2012,
J Biomech 45:666). The filter is a 2nd-order Butterworth run forwards and backwards, i.e. 4th
order and zero lag (the filter of ``scipy.signal.butter`` and ``filtfilt``, a few lines of
NumPy here; the tests compare the two).

Configurations are filtered in the tangent space: each frame is expressed as
``pin.difference(model, q_ref, q_k)`` from a reference configuration (the middle frame), the
tangent vectors are filtered and the frames rebuilt with ``pin.integrate``. Velocities and
accelerations are central differences on the group at each frame:
``v_k = (d(q_k, q_k+1) - d(q_k, q_k-1)) / (2 dt)``, ``a_k = (d(q_k, q_k+1) + d(q_k, q_k-1)) / dt^2``
with ``d = pin.difference``, both in the tangent space at q_k (one-sided at the ends).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import InvalidInputError

if TYPE_CHECKING:  # the Lie-group functions import Pinocchio when called: the command line
    import pinocchio as pin  # reads MIN_CUTOFF for its help, which must stay quick (0.15 s)

DEFAULT_CUTOFF = 6.0  # [Hz]
#: Lowest cut-off a lift may use [Hz]: a lift's joint motion has content up to about 2 Hz,
#: which a lower cut-off of this 4th-order zero-lag filter attenuates (peaks shrink and shift).
#: The command line and the studies refuse less.
MIN_CUTOFF = 2.0
PAD = 9  # samples of odd reflection at each end: 3 x (filter order + 1), as filtfilt


def butterworth(rate: float, cutoff: float) -> tuple[np.ndarray, np.ndarray]:
    """Return the coefficients ``(b, a)`` of the 2nd-order digital Butterworth low-pass.

    The bilinear transform of the analogue prototype ``1 / (s^2 + sqrt(2) s + 1)`` with the
    cut-off pre-warped, ``K = tan(pi cutoff / rate)``: the filter of ``scipy.signal.butter(2,
    cutoff / (rate / 2))``, written out so that the command line need not import
    ``scipy.signal`` (0.7 s).

    Args:
        rate: Sampling rate [Hz].
        cutoff: Cut-off frequency [Hz], in (0, rate / 2).

    """
    k = np.tan(np.pi * cutoff / rate)
    norm = 1.0 + np.sqrt(2.0) * k + k * k
    b = np.array([k * k, 2.0 * k * k, k * k]) / norm
    a = np.array([1.0, 2.0 * (k * k - 1.0) / norm, (1.0 - np.sqrt(2.0) * k + k * k) / norm])
    return b, a


def _filter_once(b: np.ndarray, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Run the 2nd-order filter along axis 0 (direct form II transposed), from a steady state.

    The start state is the filter's steady state for a constant input ``x[0]``, as scipy's
    ``lfilter_zi``, so that a signal that starts away from zero does not ring.
    """
    steady = b.sum() / a.sum()  # gain at zero frequency (1 for a low-pass)
    z2 = (b[2] - a[2] * steady) * x[0]
    z1 = (b[1] - a[1] * steady) * x[0] + z2
    y = np.empty_like(x)
    for n in range(x.shape[0]):
        y[n] = b[0] * x[n] + z1
        z1 = b[1] * x[n] - a[1] * y[n] + z2
        z2 = b[2] * x[n] - a[2] * y[n]
    return y


def lowpass(signal: np.ndarray, rate: float, cutoff: float = DEFAULT_CUTOFF) -> np.ndarray:
    """Return the zero-lag Butterworth low-pass of ``signal`` along axis 0.

    The 2nd-order filter of :func:`butterworth` run forwards and backwards on the signal
    extended at each end by its odd reflection of ``PAD`` samples (what
    ``scipy.signal.filtfilt`` does by default), so that the ends keep their value and slope.

    Args:
        signal: (frames, ...) samples; NaN-free.
        rate: Sampling rate [Hz].
        cutoff: Cut-off frequency [Hz], below the Nyquist frequency ``rate / 2``.

    Raises:
        InvalidInputError: cut-off out of range, NaN in the signal or too few frames.

    """
    signal = np.asarray(signal, dtype=float)
    if not 0 < cutoff < 0.5 * rate:
        raise InvalidInputError(
            f"cut-off {cutoff} Hz must be in (0, {0.5 * rate:g}) Hz (half the rate)"
        )
    if not np.isfinite(signal).all():
        raise InvalidInputError("cannot filter a signal with NaN or infinite samples")
    if signal.shape[0] <= PAD:
        raise InvalidInputError(
            f"at least {PAD + 1} frames are needed to filter, got {signal.shape[0]}"
        )
    b, a = butterworth(rate, cutoff)
    first, last = signal[:1], signal[-1:]
    extended = np.concatenate(
        [2 * first - signal[PAD:0:-1], signal, 2 * last - signal[-2 : -PAD - 2 : -1]]
    )
    forward = _filter_once(b, a, extended)
    both = _filter_once(b, a, forward[::-1])[::-1]
    return both[PAD:-PAD]


def filter_configurations(
    model: pin.Model, q: np.ndarray, rate: float, cutoff: float = DEFAULT_CUTOFF
) -> np.ndarray:
    """Return the low-passed configuration trajectory (tangent-space filtering, see module doc).

    Args:
        model: Model of the configurations.
        q: (frames, nq) configurations.
        rate: Frame rate [Hz].
        cutoff: Cut-off [Hz].

    """
    import pinocchio as pin

    q = np.asarray(q, dtype=float)
    ref = q[q.shape[0] // 2]
    tangent = np.array([pin.difference(model, ref, qk) for qk in q])
    smooth = lowpass(tangent, rate, cutoff)
    return np.array([pin.integrate(model, ref, dk) for dk in smooth])


def derivatives(model: pin.Model, q: np.ndarray, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Return velocities and accelerations (frames, nv) of a configuration trajectory.

    Args:
        model: Model of the configurations.
        q: (frames, nq) configurations (already smooth).
        rate: Frame rate [Hz].

    """
    import pinocchio as pin

    n = q.shape[0]
    if n < 3:
        raise InvalidInputError(f"at least 3 frames are needed for accelerations, got {n}")
    dt = 1.0 / rate
    v = np.empty((n, model.nv))
    a = np.empty((n, model.nv))
    for k in range(1, n - 1):
        forward = pin.difference(model, q[k], q[k + 1])
        backward = pin.difference(model, q[k], q[k - 1])
        v[k] = (forward - backward) / (2 * dt)
        a[k] = (forward + backward) / dt**2
    v[0] = pin.difference(model, q[0], q[1]) / dt
    v[-1] = -pin.difference(model, q[-1], q[-2]) / dt
    a[0], a[-1] = a[1], a[-2]
    return v, a


def derivatives_euclidean(x: np.ndarray, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Return first and second time derivatives (central differences) of (frames, ...) data."""
    dt = 1.0 / rate
    first = np.gradient(x, dt, axis=0)
    return first, np.gradient(first, dt, axis=0)
