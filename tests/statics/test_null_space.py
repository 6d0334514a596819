"""A Hessian restricted to the constraints' null space: both bases, and a column's buckling."""

import numpy as np
import pinocchio as pin
import pytest
from scipy.linalg import null_space as scipy_null_space

from pinprbm.beams.cantilever import Cantilever
from pinprbm.beams.prbm import BeamProperties
from pinprbm.statics.constraints import PointOnTarget
from pinprbm.statics.equilibrium import SolverOptions, solve_equilibrium
from pinprbm.statics.null_space import EXPLICIT_UP_TO, restrict


def reference_eigenvalues(matrix, rows):
    """Eigenvalues of `matrix` on the null space of `rows`, through scipy's basis."""
    basis = scipy_null_space(rows, rcond=1e-10)
    return np.linalg.eigvalsh(basis.T @ matrix @ basis)


@pytest.mark.parametrize("n", [EXPLICIT_UP_TO - 26, EXPLICIT_UP_TO + 1, 300])
@pytest.mark.parametrize("m", [1, 8])
def test_restriction_has_the_eigenvalues_and_the_basis_of_the_null_space(n, m):
    """Both bases give the null space's spectrum, orthonormal and in the null space.

    Explicit up to EXPLICIT_UP_TO joints, compact WY above; u^T (Z^T H Z) u = (Z u)^T H (Z u).
    """
    rng = np.random.default_rng(n + m)
    rows = rng.standard_normal((m, n))
    matrix = rng.standard_normal((n, n))
    matrix += matrix.T
    restriction = restrict(matrix, rows)
    assert (restriction.basis_v is None) == (n <= EXPLICIT_UP_TO)
    assert restriction.motions == n - m
    assert np.linalg.eigvalsh(restriction.matrix) == pytest.approx(
        reference_eigenvalues(matrix, rows), abs=1e-11 * np.abs(matrix).max() * n)
    for u in rng.standard_normal((3, n - m)):
        x = restriction.lift(u)
        assert np.abs(rows @ x).max() < 1e-12 * np.abs(rows).max() * n
        assert np.linalg.norm(x) == pytest.approx(np.linalg.norm(u), rel=1e-12)
        assert x @ matrix @ x == pytest.approx(u @ restriction.matrix @ u, rel=1e-10, abs=1e-10)


@pytest.mark.filterwarnings("error")  # no division by a reflector's zero tau
def test_dependent_rows_and_unit_rows_leave_the_right_null_space():
    """Dependent rows and joint-bound rows leave the null space they should.

    A row that is the sum of two others removes no motion; unit rows (held joints, whose
    Householder reflector may be the identity) remove their joints.
    """
    rng = np.random.default_rng(1)
    n = 100
    matrix = np.diag(np.arange(1.0, n + 1.0))
    rows = rng.standard_normal((3, n))
    dependent = np.vstack([rows, rows[0] + rows[1]])
    restriction = restrict(matrix, dependent)
    assert restriction.motions == n - 3
    assert np.linalg.eigvalsh(restriction.matrix) == pytest.approx(
        reference_eigenvalues(matrix, rows), abs=1e-10)
    bounds = np.eye(n)[[0, 5]]  # joints 0 and 5 held: their eigenvalues 1 and 6 are gone
    assert np.linalg.eigvalsh(restrict(matrix, bounds).matrix) == pytest.approx(
        np.delete(np.arange(1.0, n + 1.0), [0, 5]), abs=1e-12)


@pytest.mark.parametrize("load_factor", [0.5, 1.5])
def test_a_clamped_pinned_column_of_100_pieces_has_the_least_eigenvalue_of_its_hessian(
        load_factor):
    """A clamped-pinned column of 100 pieces: the least eigenvalue of its Hessian written out.

    Straight, clamped at x = 0, its tip held at y = 0 and pushed along -x: the solver's least
    eigenvalue on the constraint's null space is that of K - P C^T diag(l) C by hand (phi = C
    theta the links' angles), positive below the buckling load (about 2.05 pi^2 EI / L^2) and
    negative above.
    """
    beam = BeamProperties(0.8, 7.33)
    cantilever = Cantilever(beam, 100)
    load = load_factor * 2.046 * np.pi**2 * beam.ei / beam.length**2
    hold = PointOnTarget(cantilever.tip, [0.0, 0.0, 0.0], axes="y")
    problem = cantilever.problem(force=(-load, 0.0), constraints=[hold])
    result = solve_equilibrium(problem, pin.neutral(cantilever.model),
                               SolverOptions(escape_unstable=False))
    assert result.iterations == 0 and result.free_motions == 99

    model, data = cantilever.model, cantilever.model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    springs = [model.getJointId(spring.joint) for spring in cantilever.prbm.springs]
    x = [data.oMi[joint].translation[0] for joint in springs]
    x.append(data.oMf[model.getFrameId(cantilever.prbm.tip_frame)].translation[0])
    links = np.diff(x)  # from each spring to the next one, the last to the tip [m]
    stiffness = np.array([spring.stiffness for spring in cantilever.prbm.springs])
    angles = np.tril(np.ones((100, 100)))  # phi_j = sum of theta_i, i <= j
    hessian = np.diag(stiffness) - load * angles.T @ np.diag(links) @ angles
    tip_y_row = (angles.T @ links)[None, :]  # d y_tip / d theta_i = sum of l_j, j >= i
    expected = reference_eigenvalues(hessian, tip_y_row)[0]
    assert result.min_eigenvalue == pytest.approx(expected, rel=1e-9)
    assert result.stable == (load_factor < 1.0) == (expected > 0.0)
