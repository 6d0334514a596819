"""Exact reference solver for the planar large-deflection Euler elastica of a cantilever.

An inextensible beam of length L [m] and bending stiffness EI [N m^2] is clamped at the origin
along +x and bends in the x-y plane. At its tip act a dead force (Fx, Fy) [N] (fixed direction)
and a moment M [N m] about +z. With theta(s) the angle of the centre line at arc length s,

    x' = cos(theta),  y' = sin(theta),  EI theta'(s) = m(s),
    m(s) = M + (x_L - x(s)) Fy - (y_L - y(s)) Fx,

m(s) being the bending moment at s of the loads beyond s (counter-clockwise positive), so a
downward force (Fy < 0) bends the tip down and a positive M bends the beam up into an arc of
curvature M / EI. Differentiating gives EI theta'' = Fx sin(theta) - Fy cos(theta) with
theta(0) = 0 and EI theta'(L) = M.

Method: shooting on the clamp curvature kappa0 = theta'(0). Everything is solved in the
dimensionless form (s / L, kappa L, F L^2 / EI, M L / EI). The load is ramped from zero along
its ray, t in [0, 1], by pseudo-arclength continuation in the plane (t, kappa0 L / S), where
S = sqrt((M L / EI)^2 + 4 |F| L^2 / EI) bounds |kappa L| everywhere on the beam (from the
first integral of the elastica). The continuation uses a cheap fixed-step RK4 shooting with the
variational (Jacobi) equations. Every accepted step must be stable (second variation of the
potential energy positive: the Jacobi field u with u(0) = 0, u'(0) = 1 stays positive and
u'(L) > 0), which keeps the path on the natural branch, the one reached continuously from the
unloaded beam. The converged clamp curvature is then polished by Newton with a tight DOP853
integration whose dense output gives the shape.

Pure axial compression (force exactly along -x, no moment) beyond the buckling load
pi^2 EI / (4 L^2) is the one symmetric case: the straight beam is unstable and the two buckled
shapes are mirror images. The solver returns the one that buckles downward (-y), the limit of
the natural branch for a force direction approaching -180 deg from the lower half plane. Its
starting guess comes from the closed form sqrt(F L^2 / EI) = K(sin(phi / 2)), phi the tip
rotation. A transverse force or moment below 1e-12 of the axial force counts as zero there.

Range: validated for load indices F L^2 / EI up to 12 in every direction (with tip moments) and
tried up to about 100; the shooting sensitivity grows like exp(sqrt(F L^2 / EI)), so loads of
index beyond about 200 fail with a RuntimeError (and take seconds below that).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from scipy.integrate import OdeSolution, solve_ivp
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk, ellipkm1

__all__ = ["ElasticaSolution", "solve_elastica", "solve_elastica_for_tip"]

_RTOL = 1e-11  # relative tolerance of the final (polishing) integration
_ATOL = 1e-13  # absolute tolerance of the final integration (dimensionless states)
_POLISH_MAX_ITER = 8
_AXIAL_TOL = 1e-12  # |Fy|, |M L| below this fraction of |Fx| L: pure axial compression
_CRITICAL_LOAD = math.pi**2 / 4.0  # cantilever buckling load index F L^2 / EI

# Continuation controls (dimensionless arclength in the (t, kappa0 L / S) plane).
_DS_INIT = 0.25
_DS_MAX = 1.0
_DS_MIN = 1e-9
_MAX_CORRECTION = 0.3  # corrector distance / step length
_MIN_TURN_COS = math.cos(0.5)  # largest accepted turn of the tangent per step [rad]
_NEWTON_MAX_ITER = 8
_W_MAX = 2.0  # bound on the iterates of t and w = k0 / S (solutions have |w| <= 1)
_NEWTON_TOL = 1e-7  # last Newton update of the scaled curvature: converged (quadratically)
_STEPS_PER_CURVATURE = 8.0  # RK4 steps per unit of S (h S <= 1/8)
_MIN_RK4_STEPS = 16

# Inverse (tip target) controls.
_INVERSE_NEWTON_MAX_ITER = 10
_INVERSE_CONTRACTION = 0.7  # largest accepted ratio of successive tip errors
_INVERSE_PATH_TOL = 1e-6  # tip tolerance on the intermediate targets of the path [L]
_INVERSE_MIN_INCREMENT = 1e-4  # smallest fraction of the path per step


@dataclass(frozen=True, eq=False)
class ElasticaSolution:
    """Equilibrium shape of the tip-loaded cantilever elastica.

    Attributes:
        length: Beam length L [m].
        ei: Bending stiffness EI [N m^2].
        force: Tip force (Fx, Fy) [N], dead load.
        moment: Tip moment M about +z [N m].
        kappa0: Clamp curvature theta'(0) [1/m].
        residual: Tip moment-balance residual EI theta'(L) - M [N m].
    """

    length: float
    ei: float
    force: np.ndarray
    moment: float
    kappa0: float
    residual: float
    _dense: OdeSolution = field(repr=False)
    _end: np.ndarray = field(repr=False)

    def tip(self) -> np.ndarray:
        """Return the tip position (x_L, y_L) [m], shape (2,)."""
        return self.length * self._end[2:4]

    def tip_angle(self) -> float:
        """Return the tip angle theta(L) [rad] (counter-clockwise from +x)."""
        return float(self._end[0])

    def strain_energy(self) -> float:
        """Return the bending strain energy (EI / 2) * integral of theta'^2 ds [J]."""
        return self.ei / self.length * float(self._end[6])

    def _states(self, s) -> np.ndarray:
        """Return the dimensionless states (theta, kappa L, x / L, y / L) at arc lengths s [m]."""
        s_bar = np.asarray(s, dtype=float) / self.length
        if np.any(s_bar < -1e-12) or np.any(s_bar > 1.0 + 1e-12):
            raise ValueError(f"arc lengths must lie in [0, {self.length}] m")
        states = self._dense(np.clip(s_bar, 0.0, 1.0).ravel())
        return states[:4].reshape((4,) + s_bar.shape)

    def points(self, s) -> np.ndarray:
        """Return the centre-line positions at arc lengths s.

        Args:
            s: Arc lengths from the clamp [m], in [0, L].

        Returns:
            Positions [m], shape s.shape + (2,), e.g. (len(s), 2).
        """
        states = self._states(s)
        return self.length * np.moveaxis(states[2:4], 0, -1)

    def angles(self, s) -> np.ndarray:
        """Return the centre-line angles theta(s) [rad] at arc lengths s [m], shape of s."""
        return self._states(s)[0]

    def bending_moment(self, s) -> np.ndarray:
        """Return the bending moment EI theta'(s) [N m] at arc lengths s [m], shape of s."""
        return self.ei / self.length * self._states(s)[1]


class _Loads(NamedTuple):
    """Dimensionless loads: fx, fy = F L^2 / EI and mu = M L / EI."""

    fx: float
    fy: float
    mu: float

    @property
    def scale(self) -> float:
        """Bound S of |kappa L| on the beam, from the first integral of the elastica."""
        return math.sqrt(self.mu**2 + 4.0 * math.hypot(self.fx, self.fy))


class _Shot(NamedTuple):
    """Coarse shooting result at load fraction t and clamp curvature k0 (dimensionless)."""

    residual: float  # kappa(1) - t mu
    d_k0: float  # d residual / d k0 (= u'(1), the Jacobi field slope at the tip)
    d_t: float  # d residual / d t
    stable: bool  # Jacobi field positive on (0, 1] and u'(1) > 0


# ---------------------------------------------------------------------------------------------
# Coarse shooting (fixed-step RK4) used by the continuation
# ---------------------------------------------------------------------------------------------


def _rk4_steps(loads: _Loads) -> int:
    return max(_MIN_RK4_STEPS, math.ceil(_STEPS_PER_CURVATURE * loads.scale))


def _coarse_rhs(y: tuple, fx: float, fy: float, t: float) -> tuple:
    """Derivatives of (theta, k, u, v, p, q): shape, Jacobi field in k0, sensitivity in t."""
    theta, k, u, v, p, q = y
    sn, cs = math.sin(theta), math.cos(theta)
    g = fx * sn - fy * cs  # d(k')/dt
    a = t * (fx * cs + fy * sn)  # Jacobi coefficient d(k')/d(theta)
    return k, t * g, v, a * u, q, a * p + g


def _axpy(y: tuple, h: float, d: tuple) -> tuple:
    return (
        y[0] + h * d[0],
        y[1] + h * d[1],
        y[2] + h * d[2],
        y[3] + h * d[3],
        y[4] + h * d[4],
        y[5] + h * d[5],
    )


def _coarse_shot(loads: _Loads, t: float, k0: float, n: int) -> _Shot:
    """Integrate the shape and its sensitivities with n RK4 steps at load fraction t."""
    h, fx, fy = 1.0 / n, loads.fx, loads.fy
    y = (0.0, k0, 0.0, 1.0, 0.0, 0.0)
    u_min = math.inf
    for _ in range(n):
        d1 = _coarse_rhs(y, fx, fy, t)
        d2 = _coarse_rhs(_axpy(y, 0.5 * h, d1), fx, fy, t)
        d3 = _coarse_rhs(_axpy(y, 0.5 * h, d2), fx, fy, t)
        d4 = _coarse_rhs(_axpy(y, h, d3), fx, fy, t)
        slope = tuple(a + 2.0 * (b + c) + d for a, b, c, d in zip(d1, d2, d3, d4, strict=True))
        y = _axpy(y, h / 6.0, slope)
        u_min = min(u_min, y[2])
    return _Shot(y[1] - t * loads.mu, y[3], y[5] - loads.mu, u_min > 0.0 and y[3] > 0.0)


# ---------------------------------------------------------------------------------------------
# Pseudo-arclength continuation along the load ray
# ---------------------------------------------------------------------------------------------


class _Point(NamedTuple):
    """Continuation point: load fraction t, scaled curvature w = k0 / S and unit tangent."""

    t: float
    w: float
    tangent: tuple[float, float]


def _tangent(shot: _Shot, scale: float) -> tuple[float, float]:
    """Unit tangent (dt, dw) of the solution curve R(t, S w) = 0, oriented towards growing t."""
    dt, dw = scale * shot.d_k0, -shot.d_t
    norm = math.hypot(dt, dw)
    sign = 1.0 if dt >= 0.0 else -1.0
    return sign * dt / norm, sign * dw / norm


def _accept(shot: _Shot, point: _Point, new: _Point, predicted: tuple, ds: float) -> bool:
    """Step checks: stable, small correction, limited turn of the tangent, growing load."""
    correction = math.hypot(new.t - predicted[0], new.w - predicted[1])
    turn_cos = point.tangent[0] * new.tangent[0] + point.tangent[1] * new.tangent[1]
    return (
        shot.stable
        and correction <= _MAX_CORRECTION * ds
        and turn_cos >= _MIN_TURN_COS
        and new.t > point.t
    )


def _arclength_step(loads: _Loads, n: int, point: _Point, ds: float) -> tuple[_Point, int] | None:
    """One predictor-corrector step of length ds; (new point, Newton iterations) or None."""
    scale = loads.scale
    tt, tw = point.tangent
    t_pred, w_pred = point.t + ds * tt, point.w + ds * tw
    t, w = t_pred, w_pred
    for iteration in range(1, _NEWTON_MAX_ITER + 1):
        shot = _coarse_shot(loads, t, scale * w, n)
        # Newton on [R(t, S w), tangent . (z - z_pred)] = 0.
        a11, a12 = shot.d_t, scale * shot.d_k0
        det = a11 * tw - a12 * tt
        if det == 0.0:
            return None
        b1, b2 = -shot.residual, -(tt * (t - t_pred) + tw * (w - w_pred))
        dt, dw = (b1 * tw - a12 * b2) / det, (a11 * b2 - b1 * tt) / det
        t, w = t + dt, w + dw
        if not (abs(w) <= _W_MAX and -_W_MAX <= t <= _W_MAX):
            return None  # diverging (|w| <= 1 on every solution with t <= 1)
        if math.hypot(dt, dw) <= _NEWTON_TOL:
            new = _Point(t, w, _tangent(shot, scale))
            if new.t < 1.0 and _accept(shot, point, new, (t_pred, w_pred), ds):
                return new, iteration
            return None  # rejected, or overshot the full load: the landing step takes over
    return None


def _landing_step(loads: _Loads, n: int, point: _Point) -> float | None:
    """Final step onto the full load t = 1 (Newton on w alone); the scaled curvature or None."""
    scale = loads.scale
    tt, tw = point.tangent
    ds = (1.0 - point.t) / tt
    w_pred = point.w + ds * tw
    w = w_pred
    for _ in range(_NEWTON_MAX_ITER):
        shot = _coarse_shot(loads, 1.0, scale * w, n)
        if shot.d_k0 == 0.0:
            return None
        dw = -shot.residual / (scale * shot.d_k0)
        w += dw
        if not abs(w) <= _W_MAX:
            return None
        if abs(dw) <= _NEWTON_TOL:
            new = _Point(1.0, w, _tangent(shot, scale))
            return w if _accept(shot, point, new, (1.0, w_pred), ds) else None
    return None


def _continuation_kappa0(loads: _Loads) -> float:
    """Dimensionless clamp curvature of the natural branch at the full load (coarse accuracy)."""
    scale = loads.scale
    n = _rk4_steps(loads)
    point = _Point(0.0, 0.0, _tangent(_coarse_shot(loads, 0.0, 0.0, n), scale))
    ds = _DS_INIT
    while ds >= _DS_MIN:
        if point.t + ds * point.tangent[0] >= 1.0:
            w = _landing_step(loads, n, point)
            if w is not None:
                return scale * w
            ds = 0.5 * min(ds, (1.0 - point.t) / point.tangent[0])
            continue
        result = _arclength_step(loads, n, point, ds)
        if result is None:
            ds *= 0.5
            continue
        point, iterations = result
        if iterations <= 4:
            ds = min(1.6 * ds, _DS_MAX)
    raise RuntimeError(
        f"elastica load continuation failed for dimensionless loads {tuple(loads)}"
        " (shooting is ill-conditioned for load indices F L^2 / EI beyond about 200)"
    )


# ---------------------------------------------------------------------------------------------
# Pure axial compression: the downward-buckled first mode
# ---------------------------------------------------------------------------------------------


def _is_axial_buckling(loads: _Loads) -> bool:
    """True for a compressive force along -x beyond the buckling load, without moment."""
    axial = -loads.fx
    return (
        axial > _CRITICAL_LOAD
        and abs(loads.fy) <= _AXIAL_TOL * axial
        and abs(loads.mu) <= _AXIAL_TOL * axial
    )


def _buckled_kappa0(axial: float) -> float:
    """Clamp curvature of the downward-buckled column (closed form): sqrt(P) = K(sin(phi / 2))."""

    def mismatch(phi: float) -> float:
        return float(ellipkm1(math.cos(0.5 * phi) ** 2)) - math.sqrt(axial)

    phi_max = math.pi * (1.0 - 1e-15)
    phi = phi_max if mismatch(phi_max) < 0.0 else brentq(mismatch, 0.0, phi_max, xtol=1e-15)
    # First integral: kappa^2 = 2 P (cos(theta) - cos(phi)); theta goes from 0 down to -phi.
    return -2.0 * math.sqrt(axial) * math.sin(0.5 * phi)


# ---------------------------------------------------------------------------------------------
# Accurate integration (DOP853, dense output) and Newton polishing
# ---------------------------------------------------------------------------------------------


def _shape_rhs(loads: _Loads):
    """Right-hand side of (theta, k, x, y, u, v, e) at the full load (e: strain energy)."""
    fx, fy = loads.fx, loads.fy

    def rhs(_s, y):
        theta, k, _x, _y, u, v, _e = y
        sn, cs = math.sin(theta), math.cos(theta)
        return [k, fx * sn - fy * cs, cs, sn, v, (fx * cs + fy * sn) * u, 0.5 * k * k]

    return rhs


def _integrate_shape(loads: _Loads, k0: float):
    return solve_ivp(
        _shape_rhs(loads),
        (0.0, 1.0),
        [0.0, k0, 0.0, 0.0, 0.0, 1.0, 0.0],
        method="DOP853",
        rtol=_RTOL,
        atol=_ATOL,
        dense_output=True,
    )


def _polish(loads: _Loads, k0: float):
    """Newton on the clamp curvature with the accurate integrator; (k0, residual, ode result)."""
    tol = 1e-12 * (1.0 + loads.scale)
    best = None
    for _ in range(_POLISH_MAX_ITER):
        result = _integrate_shape(loads, k0)
        if not result.success:
            raise RuntimeError(f"elastica integration failed: {result.message}")
        residual, slope = result.y[1, -1] - loads.mu, result.y[5, -1]
        if best is None or abs(residual) < abs(best[1]):
            best = (k0, residual, result)
        if abs(residual) <= tol or slope == 0.0:
            break
        step = residual / slope
        if abs(step) <= 1e-13 * (1.0 + abs(k0)):
            break  # converged to round-off
        k0 -= step
    if abs(best[1]) <= 1e3 * tol:
        return best
    raise RuntimeError(
        f"elastica Newton polishing did not converge for dimensionless loads {tuple(loads)}"
        " (shooting is ill-conditioned for load indices F L^2 / EI beyond about 200)"
    )


def _natural_kappa0(loads: _Loads) -> float:
    """Initial clamp curvature (dimensionless) on the natural branch."""
    if loads.scale == 0.0:
        return 0.0
    if _is_axial_buckling(loads):
        return _buckled_kappa0(-loads.fx)
    return _continuation_kappa0(loads)


def _solve_dimensionless(loads: _Loads):
    """Solve on the natural branch; (k0, residual, ode result), all dimensionless."""
    return _polish(loads, _natural_kappa0(loads))


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be positive and finite, got {value}")
    return value


def _force_vector(force) -> np.ndarray:
    vector = np.asarray(force, dtype=float).reshape(-1)
    if vector.shape != (2,) or not np.all(np.isfinite(vector)):
        raise ValueError(f"force must be a finite (2,) vector [N], got {force!r}")
    return vector


def _make_solution(length, ei, force, moment, k0, residual, result) -> ElasticaSolution:
    return ElasticaSolution(
        length=length,
        ei=ei,
        force=force.copy(),
        moment=moment,
        kappa0=k0 / length,
        residual=residual * ei / length,
        _dense=result.sol,
        _end=result.y[:, -1].copy(),
    )


def solve_elastica(length: float, ei: float, force, moment: float = 0.0) -> ElasticaSolution:
    """Solve the cantilever elastica under a dead tip force and a tip moment.

    The solution is the natural branch, reached continuously from the unloaded beam by ramping
    the loads from zero along their ray. For a pure axial compression (force exactly along -x,
    no moment) beyond the buckling load pi^2 EI / (4 L^2) it is the downward-buckled shape.

    Args:
        length: Beam length L [m].
        ei: Bending stiffness EI [N m^2].
        force: Tip force (Fx, Fy) [N], fixed direction.
        moment: Tip moment M about +z [N m]; positive bends the beam up.

    Returns:
        The equilibrium shape.

    Raises:
        ValueError: On a non-positive length or stiffness or a malformed force.
        RuntimeError: If the continuation or the Newton polishing fails.
    """
    length, ei = _positive("length", length), _positive("bending stiffness", ei)
    force = _force_vector(force)
    moment = float(moment)
    scale_f = length**2 / ei
    loads = _Loads(force[0] * scale_f, force[1] * scale_f, moment * length / ei)
    k0, residual, result = _solve_dimensionless(loads)
    return _make_solution(length, ei, force, moment, k0, residual, result)


# ---------------------------------------------------------------------------------------------
# Inverse problem: the tip force that puts the tip at a target
# ---------------------------------------------------------------------------------------------


def _sensitivity_rhs(loads: _Loads):
    """Right-hand side of the shape and its derivatives in (k0, fx, fy), 16 states."""
    fx, fy = loads.fx, loads.fy

    def rhs(_s, y):
        theta, k = y[0], y[1]
        sn, cs = math.sin(theta), math.cos(theta)
        a = fx * cs + fy * sn
        out = [k, fx * sn - fy * cs, cs, sn]
        forcing = (0.0, sn, -cs)  # d(k')/d(k0, fx, fy) at fixed theta
        for j in range(3):
            d_theta, d_k = y[4 + 4 * j], y[5 + 4 * j]
            out += [d_k, a * d_theta + forcing[j], -sn * d_theta, cs * d_theta]
        return out

    return rhs


def _tip_jacobian(loads: _Loads, k0: float) -> np.ndarray:
    """Derivative of the dimensionless tip (x, y) / L in (fx, fy) along the equilibria, (2, 2)."""
    y0 = np.zeros(16)
    y0[1], y0[5] = k0, 1.0
    result = solve_ivp(
        _sensitivity_rhs(loads), (0.0, 1.0), y0, method="DOP853", rtol=1e-10, atol=1e-12
    )
    end = result.y[:, -1]
    d_tip_k0, d_res_k0 = end[6:8], end[5]
    jacobian = np.empty((2, 2))
    for col, j in enumerate((1, 2)):
        d_k0 = -end[5 + 4 * j] / d_res_k0  # keep the tip moment balance
        jacobian[:, col] = end[6 + 4 * j : 8 + 4 * j] + d_tip_k0 * d_k0
    return jacobian


def _initial_force(target: np.ndarray, direction_guess) -> np.ndarray:
    """Dimensionless initial force for a target below the x axis.

    Linear beam theory, (0, 3 y), or a force of comparable size along direction_guess.
    """
    guess = np.array([0.0, 3.0 * target[1]])
    if direction_guess is None:
        return guess
    direction = _force_vector(direction_guess)
    if not direction[1] < 0.0:
        raise ValueError("direction_guess must point to the side (sign of y) of the target")
    distance = float(np.linalg.norm(target - np.array([1.0, 0.0])))
    magnitude = max(float(np.linalg.norm(guess)), 3.0 * distance)
    return magnitude * direction / float(np.linalg.norm(direction))


def _buckled_column_tip(p: float) -> np.ndarray:
    """Dimensionless tip of the downward-buckled column of elliptic modulus p = sin(phi / 2)."""
    m = p * p
    k, e = float(ellipk(m)), float(ellipe(m))
    return np.array([2.0 * e / k - 1.0, -2.0 * p / k])


def _buckled_column_radius(polar_angle: float) -> float:
    """Distance from the clamp of the buckled-column tip curve at a polar angle in (-pi, 0).

    The tips of the natural branch under a tip force below the x axis fill the region between
    this curve (the limit of a force along -x beyond the buckling load) and the circle of
    radius L.
    """

    def mismatch(p: float) -> float:
        tip = _buckled_column_tip(p)
        return math.atan2(tip[1], tip[0]) - polar_angle

    p_max = 1.0 - 1e-15
    p = p_max if mismatch(p_max) > 0.0 else brentq(mismatch, 0.0, p_max, xtol=1e-15)
    return float(np.linalg.norm(_buckled_column_tip(p)))


class _Polar(NamedTuple):
    """Dimensionless tip position below the x axis in the coordinates of the reachable band.

    The radius is r_b + band (1 - r_b) at the polar angle, r_b the buckled-column radius there
    (band 0 on the buckled-column curve, 1 on the circle of radius L).
    """

    angle: float
    band: float

    @classmethod
    def of(cls, tip: np.ndarray) -> _Polar:
        """Return the band coordinates of a dimensionless tip position."""
        angle = math.atan2(tip[1], tip[0])
        inner = _buckled_column_radius(angle)
        return cls(angle, (float(np.linalg.norm(tip)) - inner) / (1.0 - inner))

    def point(self) -> np.ndarray:
        """Return the dimensionless tip position (x, y) / L."""
        inner = _buckled_column_radius(self.angle)
        radius = inner + self.band * (1.0 - inner)
        return radius * np.array([math.cos(self.angle), math.sin(self.angle)])


class _TipState(NamedTuple):
    """Natural-branch solution at the dimensionless tip force f."""

    f: np.ndarray
    tip: np.ndarray  # tip / L
    k0: float
    residual: float
    result: object

    def jacobian(self) -> np.ndarray:
        """Return the tip compliance d(tip / L) / d(f), (2, 2)."""
        return _tip_jacobian(_Loads(self.f[0], self.f[1], 0.0), self.k0)


def _tip_state(f: np.ndarray) -> _TipState:
    k0, residual, result = _solve_dimensionless(_Loads(f[0], f[1], 0.0))
    return _TipState(f, result.y[2:4, -1].copy(), k0, residual, result)


def _newton_to(state: _TipState, goal: np.ndarray, tol: float) -> _TipState | None:
    """Newton on the force from `state` until the tip reaches goal; None if it does not contract.

    The force stays below the x axis (Fy < 0): the pure axial compression, where the buckled
    branch flips, is never crossed.
    """
    error = float(np.linalg.norm(state.tip - goal))
    for _ in range(_INVERSE_NEWTON_MAX_ITER):
        f_new = state.f + np.linalg.solve(state.jacobian(), goal - state.tip)
        if not f_new[1] < 0.0:
            return None
        state = _tip_state(f_new)
        new_error = float(np.linalg.norm(state.tip - goal))
        if new_error <= tol:
            return state
        if new_error > _INVERSE_CONTRACTION * error:
            return None
        error = new_error
    return None


def _inverse_below(target: np.ndarray, direction_guess, tol: float) -> _TipState:
    """Force for a dimensionless target below the x axis, by Newton along a path of targets.

    The path runs from the tip of the starting force to the target, linear in the polar angle
    and in the band fraction (see `_Polar`), so it stays among the reachable tips, where the
    tip is a smooth one-to-one function of the force.
    """
    state = _tip_state(_initial_force(target, direction_guess))
    start, end = _Polar.of(state.tip), _Polar.of(target)
    fraction, increment = 0.0, 1.0
    while fraction < 1.0:
        trial = min(1.0, fraction + increment)
        goal = target
        if trial < 1.0:
            goal = _Polar(*(a + trial * (b - a) for a, b in zip(start, end, strict=True))).point()
        new = _newton_to(state, goal, tol if trial == 1.0 else _INVERSE_PATH_TOL)
        if new is None:
            increment *= 0.5
            if increment < _INVERSE_MIN_INCREMENT:
                raise RuntimeError("tip inverse did not converge")
            continue
        state, fraction, increment = new, trial, min(1.0, 2.0 * increment)
    return state


def solve_elastica_for_tip(
    length: float, ei: float, tip_target, direction_guess=None, *, tol: float = 1e-12
) -> ElasticaSolution:
    """Find the tip force (no moment) whose natural-branch elastica puts the tip at a target.

    Newton on the two force components (Jacobian from the variational equations), each
    evaluation a full `solve_elastica`; if Newton does not contract, the target is approached
    along a path of reachable intermediate targets in adaptive fractions. Under a tip force
    alone the tip (below the x axis, mirrored above) can reach only the band between the
    circle of radius L and the tip curve of the buckled column (force along -x beyond the
    buckling load); there the force is unique (the tip compliance is symmetric positive
    definite on the natural branch, so the tip is the gradient of a strictly convex function
    of the force).

    Args:
        length: Beam length L [m].
        ei: Bending stiffness EI [N m^2].
        tip_target: Target tip position (x, y) [m] relative to the clamp.
        direction_guess: Optional expected force direction (2,) [any unit], on the side of the
            target; only its direction is used, to start Newton. Default start: the
            small-deflection force (0, 3 EI y / L^3).
        tol: Tolerance on the tip position, as a fraction of L.

    Returns:
        The equilibrium shape; its `force` is the sought tip force [N].

    Raises:
        ValueError: If the target is beyond reach: |target| >= L, or on the x axis, or inside
            the buckled-column curve (no tip force alone puts the tip there).
        RuntimeError: If Newton does not converge.
    """
    length, ei = _positive("length", length), _positive("bending stiffness", ei)
    target = _force_vector(tip_target) / length
    if float(np.linalg.norm(target)) >= 1.0 or target[1] == 0.0:
        raise ValueError(f"tip target {tip_target!r} m is beyond reach of a {length} m beam")
    mirror = np.array([1.0, 1.0 if target[1] < 0.0 else -1.0])
    if _Polar.of(target * mirror).band <= 0.0:
        raise ValueError(
            f"tip target {tip_target!r} m lies inside the buckled-column curve: no tip force"
            " alone reaches it"
        )
    guess = None if direction_guess is None else _force_vector(direction_guess) * mirror
    state = _inverse_below(target * mirror, guess, tol)
    if mirror[1] < 0.0:  # solve the mirrored (upward) problem itself
        state = _tip_state(state.f * mirror)
    force = state.f * ei / length**2
    return _make_solution(length, ei, force, 0.0, state.k0, state.residual, state.result)
