import numpy as np
import pytest

from pinprbm.errors import InvalidInputError
from pinprbm.lift.external_loads import trial_loads
from pinprbm.lift.inverse_dynamics import ExternalWrench
from pinprbm.lift.pipeline import ExoFrameResult, Exoskeleton, LiftOptions, run_lift
from pinprbm.mocap.bundled import BOX_MASS, published_l5s1
from pinprbm.mocap.filtering import lowpass


def _closer_published(result):
    t = result.time - result.time[0]
    curves = {k: np.interp(t, tp, m) for k, (tp, m) in published_l5s1().items()}
    r = {k: np.corrcoef(result.l5s1_extension, m)[0, 1] for k, m in curves.items()}
    return max(r.items(), key=lambda kv: kv[1])


def test_peak_l5s1_extension_matches_published(lift_result):
    """Peak L5/S1 extension moment is within 10 % of the published 207 N m, at 2.28 s +- 0.2 s."""
    k = int(np.argmax(lift_result.l5s1_extension))
    assert abs(lift_result.l5s1_extension[k] - 207.0) <= 0.1 * 207.0
    assert abs(lift_result.time[k] - lift_result.time[0] - 2.28) <= 0.2


def test_l5s1_curve_correlates_with_closer_published(lift_result):
    """The L5/S1 curve correlates with the closer published curve at r >= 0.95."""
    name, r = _closer_published(lift_result)
    assert r >= 0.95, (name, r)


def _check_peaks(result, joints):
    for joint, published in joints:
        for side in ("left", "right"):
            peak = np.max(np.abs(result.moment(f"{side}_{joint}")))
            assert abs(peak - published) <= 0.25 * published, (side, joint, peak)


def test_hip_and_knee_peaks_match_authors(lift_result):
    """Hip and knee sagittal peaks per leg are within 25 % of the authors' 2-D 130 and 26 N m."""
    _check_peaks(lift_result, (("hip_Z", 130.0), ("knee_Z", 26.0)))


@pytest.mark.xfail(
    strict=True,
    reason="open issue: ankle peaks 63/66 N m per leg against 50 N m "
    "(+26/+32 %); with the ankle centre at the malleolus markers the measured COP lever "
    "(about 0.13 m x 1080 N / 2) gives about 65 N m, see docs/lift.md",
)
def test_ankle_peaks_match_authors(lift_result):
    """Ankle sagittal peaks per leg are within 25 % of the authors' 2-D value (50 N m)."""
    _check_peaks(lift_result, (("ankle_Z", 50.0),))


def test_pelvis_residual_is_small(lift_result):
    """The pelvis residual stays small against the body weight (about 800 N)."""
    assert np.max(np.linalg.norm(lift_result.pelvis_residual[:, :3], axis=1)) < 60.0


def test_forces_are_filtered_at_the_kinematics_cut_off(lift_result, stoop_trial):
    """The run's ground force is the plate's low-passed at the run's cut-off (6 Hz), no other."""
    feet = next(p for p in stoop_trial.plates if p.name == "plate2")
    expected = lowpass(feet.force, stoop_trial.rate, lift_result.options.cutoff)
    np.testing.assert_allclose(lift_result.loads.feet_force[:, 0], expected, atol=1e-9)


class PushOnPelvis:
    """A dummy exoskeleton: a constant push on the pelvis and one named column."""

    def __init__(self, force):
        self.force = np.asarray(force, dtype=float)

    def solve_frame(self, q_human, frame_index):
        """Return the push and the columns."""
        return ExoFrameResult(
            [ExternalWrench("middle_pelvis", np.r_[self.force, 0, 0, 0])],
            {"exo_push_N": float(self.force[0]), "exo_frame": float(frame_index)},
        )


def test_exoskeleton_hook(stoop_trial, subject, lift_result):
    """An exoskeleton's wrench enters the inverse dynamics and its columns the result."""
    exo = PushOnPelvis([10.0, 0.0, 0.0])
    assert isinstance(exo, Exoskeleton)
    out = run_lift(stoop_trial, subject, LiftOptions(box_mass=BOX_MASS), exoskeleton=exo)
    assert out.exoskeleton and list(out.extra_columns) == ["exo_push_N", "exo_frame"]
    np.testing.assert_allclose(out.extra_columns["exo_frame"], np.arange(stoop_trial.n_frames))
    # A push on the pelvis changes the pelvis residual by exactly that push, not the leg moments.
    np.testing.assert_allclose(
        out.pelvis_residual[:, 0], lift_result.pelvis_residual[:, 0] - 10.0, atol=1e-6
    )
    np.testing.assert_allclose(out.l5s1_extension, lift_result.l5s1_extension, atol=1e-9)


def test_nan_box_mass_is_refused(stoop_trial):
    """A NaN box mass is refused by the options and by the external loads, naming the box mass."""
    with pytest.raises(InvalidInputError, match="box mass must be a finite number >= 0"):
        LiftOptions(box_mass=float("nan"))
    with pytest.raises(InvalidInputError, match="box mass must be a finite number >= 0"):
        trial_loads(stoop_trial, ("plate2",), "plate1", float("nan"), 6.0)
