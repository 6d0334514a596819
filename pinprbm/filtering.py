"""Zero-lag low-pass filtering and derivatives of trajectories, on Pinocchio's Lie groups.

Kinematics and forces are filtered at the same cut-off (default 6 Hz): filtering them
differently creates artefacts in joint moments (Kristianslund, Krosshaug & van den Bogert 2012,
J Biomech 45:666). The filter is a 2nd-order Butterworth run forwards and backwards
(``scipy.signal.filtfilt``), i.e. 4th order and zero lag.

Configurations are filtered in the tangent space: each frame is expressed as
``pin.difference(model, q_ref, q_k)`` from a reference configuration (the middle frame), the
tangent vectors are filtered and the frames rebuilt with ``pin.integrate``. Velocities and
accelerations are central differences on the group at each frame:
``v_k = (d(q_k, q_k+1) - d(q_k, q_k-1)) / (2 dt)``, ``a_k = (d(q_k, q_k+1) + d(q_k, q_k-1)) / dt^2``
with ``d = pin.difference``, both in the tangent space at q_k (one-sided at the ends).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .errors import InvalidInputError

DEFAULT_CUTOFF = 6.0  # [Hz]
ORDER = 2


def lowpass(signal: np.ndarray, rate: float, cutoff: float = DEFAULT_CUTOFF) -> np.ndarray:
    """Return the zero-lag Butterworth low-pass of ``signal`` along axis 0.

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
    from scipy.signal import butter, filtfilt  # here: importing scipy.signal takes ~1 s

    b, a = butter(ORDER, cutoff / (0.5 * rate))
    pad = 3 * max(len(a), len(b))
    if signal.shape[0] <= pad:
        raise InvalidInputError(
            f"at least {pad + 1} frames are needed to filter, got {signal.shape[0]}"
        )
    return filtfilt(b, a, signal, axis=0)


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
