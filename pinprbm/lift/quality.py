"""Quality checks of a lifting trial, as a lab runs them, and the machine-readable report.

After Hicks, Uchida, Seth, Rajagopal & Delp (2015), "Is my model good enough? Best practices
for verification and validation of musculoskeletal models and simulations of movement",
J Biomech Eng 137:020905:

- ``marker_error_max``: the largest distance of a model marker from its measured marker over
  the trial [mm], below 40 mm ("maximum marker errors less than 2-4 cm");
- ``marker_error_rms``: the largest root mean square of the marker distances of a frame [mm],
  below 20 mm ("RMS error under 2 cm");
- ``ik_unconverged_frames``: frames whose inverse kinematics met no stopping rule, 0;
- ``pelvis_residual_force``: the largest pelvis residual force as a share of the largest
  ground reaction force [%], below 5 %;
- ``pelvis_residual_moment``: the largest pelvis residual moment, about the centre of mass, as
  a share of the static centre-of-mass height times the largest ground reaction force [%],
  below 1 %. Hicks et al. give these two limits for residuals after residual reduction; raw
  inverse dynamics from measured data often exceeds the moment limit, which then says that
  the model and the data disagree by that much.

And two checks of the inputs against each other:

- ``static_weight``: the weight on the plates of the static trial against that of the trial's
  quiet standing start [% of the static weight], below 5 %: plate drift and sway stay within
  about 2 %, another subject's static trial or a plate left out differs by 10 % or more;
- ``box_mass``: a given box mass against the one measured (:mod:`pinprbm.mocap.box`) [% of the
  measured], below 10 %.

With the exoskeleton, ``exo_failed_frames``: frames whose equilibrium could not be found
(their loads are NaN), 0. The residual and marker checks judge the trial and the human model,
so they use the run without the exoskeleton. After a residual reduction
(:mod:`pinprbm.lift.reduction`) they judge the reduced run, with these same limits: Hicks et
al. give them for residuals after reduction; the tighter targets of the reduction are
reported beside them, not as checks. And what the device does to the wearer:

- ``exo_standing_force``, ``exo_standing_moment``: the standing check
  (:mod:`pinprbm.exo.standing`) on the trial's first and last frames, in which a lifting
  trial has the subject standing: the largest force at an interface [N], below 30 N, and the
  moment about L5/S1 of the device's loads beyond its weight [N m], below 3 N m;
- ``joint_peak_rise``, a **warning**: the largest rise of another joint's peak moment than
  L5/S1's with the device (:mod:`pinprbm.lift.joint_table`) [%], below 10 %. A warning
  check that does not pass says WARNING, not FAILED, and does not fail ``--strict``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..beams.shape_checks import COARSE_JOINT_DEG
from ..body.human import LUMBAR_JOINT
from ..exo.standing import FORCE_LIMIT, MOMENT_LIMIT, l5s1_moment
from ..mocap.subject import Subject
from ..validation import json_safe
from .joint_table import TARGET, joint_table

MARKER_MAX_LIMIT = 40.0  # [mm]
MARKER_RMS_LIMIT = 20.0  # [mm]
RESIDUAL_FORCE_LIMIT = 5.0  # [%]
RESIDUAL_MOMENT_LIMIT = 1.0  # [%]
STATIC_WEIGHT_LIMIT = 5.0  # [%]
BOX_MASS_LIMIT = 10.0  # [%]
JOINT_RISE_LIMIT = 10.0  # [%] rise of another joint's peak moment with the device: a warning


@dataclass
class Check:
    """One quality check.

    Attributes:
        name: Name in the report.
        value: Measured value (NaN: could not be measured).
        limit: Largest value that passes.
        unit: Unit of value and limit.
        what: What was measured, in words (for the summary).
        warning: Beyond its limit the check warns (WARNING) rather than fails (FAILED).

    """

    name: str
    value: float
    limit: float
    unit: str
    what: str
    warning: bool = False

    @property
    def passed(self) -> bool:
        """Whether the value is within its limit (a value that could not be measured is not)."""
        return bool(np.isfinite(self.value) and self.value <= self.limit)

    @property
    def failed(self) -> bool:
        """Whether the check fails the run: not passed, and not a warning."""
        return not (self.passed or self.warning)

    def as_dict(self) -> dict:
        """The report's entry: name, value (None if not finite), limit, unit, passed, warning."""
        value = float(self.value) if math.isfinite(self.value) else None
        return {"name": self.name, "value": value, "limit": self.limit, "unit": self.unit,
                "passed": self.passed, "warning": self.warning}

    def line(self) -> str:
        """One line for the summary."""
        shown = "n/a" if not math.isfinite(self.value) else f"{self.value:.3g}"
        verdict = "passed" if self.passed else "WARNING" if self.warning else "FAILED"
        return f"{self.what}: {shown} {self.unit} (limit {self.limit:g} {self.unit}), {verdict}"


def _ratio(part: float, whole: float) -> float:
    return 100.0 * part / whole if whole > 0 else math.nan


def com_height(subject: Subject) -> float:
    """Height of the centre of mass above the soles in the static pose [m]."""
    model = subject.human.model
    data = model.createData()
    com = pin.centerOfMass(model, data, subject.q_static)
    pin.framesForwardKinematics(model, data, subject.q_static)
    sole = min(data.oMf[subject.human.frame_id(f"{s}_sole")].translation[2]
               for s in ("left", "right"))
    return float(com[2] - sole)


def marker_checks(result) -> list[Check]:
    """The inverse kinematics' checks of a run."""
    fit = result.ik
    frame, marker = fit.worst()
    name = fit.marker_names[marker] if fit.marker_names else f"marker {marker}"
    return [
        Check("ik_unconverged_frames", float(np.sum(~fit.converged)), 0.0, "frames",
              f"inverse kinematics frames not converged (of {fit.converged.size})"),
        Check("marker_error_max", 1e3 * float(fit.residuals[frame, marker]), MARKER_MAX_LIMIT,
              "mm", f"largest marker error ({name}, frame {frame})"),
        Check("marker_error_rms", 1e3 * float(np.nanmax(fit.rms_residual)), MARKER_RMS_LIMIT,
              "mm", "largest marker RMS error of a frame"),
    ]


def residual_checks(result, subject: Subject) -> list[Check]:
    """The pelvis residual's checks of a run (Hicks et al. 2015)."""
    ground = np.linalg.norm(result.loads.feet_force.sum(axis=1), axis=1)
    largest = float(np.nanmax(ground))
    force = result.pelvis_residual[:, :3]
    # The moment about the centre of mass: about the pelvis origin, moved by the residual force.
    about_com = result.pelvis_residual[:, 3:] + np.cross(result.q[:, :3] - result.com, force)
    height = com_height(subject)
    return [
        Check("pelvis_residual_force",
              _ratio(float(np.nanmax(np.linalg.norm(force, axis=1))), largest),
              RESIDUAL_FORCE_LIMIT, "%", "largest pelvis residual force / largest ground force"),
        Check("pelvis_residual_moment",
              _ratio(float(np.nanmax(np.linalg.norm(about_com, axis=1))), height * largest),
              RESIDUAL_MOMENT_LIMIT, "%",
              f"largest pelvis residual moment / (COM height {height:.2f} m x largest ground "
              "force)"),
    ]


def static_weight_check(static_weight: float, trial_weight: float) -> Check:
    """The static trial's weight [N] against the trial's quiet standing [N]."""
    return Check("static_weight", _ratio(abs(static_weight - trial_weight), static_weight),
                 STATIC_WEIGHT_LIMIT, "%",
                 f"static trial's weight {static_weight:.0f} N against the trial's quiet "
                 f"standing {trial_weight:.0f} N")


def box_mass_check(given: float, measured: float | None) -> Check:
    """A given box mass [kg] against the measured one [kg] (None: the data show no box)."""
    if measured is None:
        return Check("box_mass", math.nan, BOX_MASS_LIMIT, "%",
                     f"given box mass {given:g} kg against the data, which show no box")
    return Check("box_mass", _ratio(abs(given - measured), measured), BOX_MASS_LIMIT, "%",
                 f"given box mass {given:g} kg against {measured:.1f} kg measured")


def exoskeleton_check(result) -> Check:
    """Frames of a run with the exoskeleton whose equilibrium failed."""
    converged = result.device.converged
    return Check("exo_failed_frames", float(np.sum(~converged)), 0.0, "frames",
                 f"exoskeleton frames not solved (of {converged.size})")


def exoskeleton_joint_check(result) -> Check:
    """The largest PRBM joint angle of the exoskeleton over the frames, against 45 deg."""
    angles = result.device.largest_joint_angle_deg
    largest = float(np.nanmax(angles)) if np.any(np.isfinite(angles)) else math.nan
    where = f"frame {int(np.nanargmax(angles))}; " if math.isfinite(largest) else ""
    return Check("exo_largest_joint_angle", largest, COARSE_JOINT_DEG, "deg",
                 f"largest joint angle of the exoskeleton's springs ({where}beyond the limit "
                 "their pieces follow the bend coarsely)")


def standing_checks(result, model: pin.Model) -> list[Check]:
    """The standing check on a run's first and last frames (the module doc).

    The moment's check only for a device that names the segment of every interface
    (:attr:`~pinprbm.lift.device.DeviceTrajectory.segments`): else its loads cannot be placed.

    Args:
        result: The run with the device.
        model: The human's model (the one of the run's configurations).
    """
    device = result.device
    frames = sorted({0, device.frames - 1})
    forces = np.linalg.norm(device.wrenches[frames, :, :3], axis=2)  # (2, interfaces)
    if np.isfinite(forces).any():
        worst = np.unravel_index(np.nanargmax(forces), forces.shape)
        force, where = float(forces[worst]), (f"{device.interfaces[worst[1]]}, frame "
                                              f"{frames[worst[0]]}; ")
    else:
        force, where = math.nan, ""
    checks = [Check("exo_standing_force", force, FORCE_LIMIT, "N",
                    "largest force of the exoskeleton on the subject standing (first and last "
                    f"frames; {where}its weight included)")]
    if all(name in device.segments for name in device.interfaces):
        moments = [_standing_moment(device, model, result.q[k], k) for k in frames]
        sizes = [float(np.linalg.norm(m)) for m in moments]
        finite = [i for i, size in enumerate(sizes) if np.isfinite(size)]
        where = ""
        if finite:
            worst = max(finite, key=lambda i: sizes[i])
            planes = zip(("frontal", "sagittal", "transverse"), moments[worst], strict=True)
            parts = ", ".join(f"{plane} {abs(value):.1f}" for plane, value in planes)
            where = f"; frame {frames[worst]}: {parts} N m"
        checks.append(Check("exo_standing_moment", sizes[worst] if finite else math.nan,
                            MOMENT_LIMIT, "N m", "moment of the exoskeleton about L5/S1 on "
                            "the subject standing, beyond its weight (first and last frames"
                            f"{where})"))
    return checks


def _standing_moment(device, model: pin.Model, q: np.ndarray, k: int) -> np.ndarray:
    """Frame k's moment about L5/S1 of the device's loads beyond its weight, world axes [N m].

    World X is forward, Y left, Z up: its components are the frontal, sagittal and
    transverse planes' moments.
    """
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    centre = data.oMi[model.getJointId(LUMBAR_JOINT)].translation
    loads = [(device.segments[name], device.wrenches[k, j], device.points[k, j])
             for j, name in enumerate(device.interfaces)]
    mass, com = device.carried(k)
    return l5s1_moment(model, centre, loads, mass, com)


def joint_rise_check(without, with_device) -> Check:
    """The largest rise of a joint's peak moment, L5/S1 aside, with the device: a warning."""
    rows = [row for row in joint_table(without, with_device)
            if row.name != TARGET and row.change_percent is not None]
    if not rows:
        return Check("joint_peak_rise", math.nan, JOINT_RISE_LIMIT, "%",
                     "largest rise of a joint's peak moment with the exoskeleton (none "
                     "measured)", warning=True)
    row = max(rows, key=lambda r: r.change_percent)
    return Check("joint_peak_rise", row.change_percent, JOINT_RISE_LIMIT, "%",
                 f"largest rise of another joint's peak moment than L5/S1's with the "
                 f"exoskeleton ({row.name}: {row.without:.1f} -> {row.with_device:.1f} N m)",
                 warning=True)


def peak_change(value: float | None, before: float | None) -> float | None:
    """The change of a peak's size from ``before`` [%] (None if either is missing or 0)."""
    if value is None or before is None or before == 0:
        return None
    return 100.0 * (abs(value) / abs(before) - 1.0)


def spine_report(without, with_device=None) -> dict | None:
    """The report's ``spine`` entry: the muscle model's peaks without and with the device.

    Keys: ``model`` (``muscles``), ``max_stress_Pa``, ``specific_tension_Pa``, ``l5s1_share``,
    ``without_device`` and ``with_device`` (:meth:`~pinprbm.spine.SpineLoads.peaks`; None
    without a device), ``change_percent`` (``compression``, ``shear_anterior``,
    ``shear_lateral``: the peaks' sizes with the device against without; None without one).
    None for a run without the muscle model.
    """
    if without.spine is None:
        return None
    before = without.spine.peaks()
    after = with_device.spine.peaks() if with_device is not None else None
    change = None if after is None else {
        key: peak_change(after[f"{key}_N"], before[f"{key}_N"])
        for key in ("compression", "shear_anterior", "shear_lateral")}
    options = without.spine.options
    return {"model": "muscles", "max_stress_Pa": options.max_stress,
            "specific_tension_Pa": options.specific_tension, "l5s1_share": options.l5s1_share,
            "without_device": before,
            "with_device": after, "change_percent": change}


def report_json(frames: int, converged: int, box_mass: float | None, box_source: str,
                plates: dict[str, str], checks: list[Check], spine: dict | None = None,
                device: dict | None = None,
                residual_reduction: dict | None = None) -> str:
    """The report (``--report``): valid JSON, None (null) for any number that is not finite.

    Keys: ``frames``, ``ik_converged_frames``, ``box_mass_kg``, ``box_mass_source``
    (``given``, ``measured`` or ``none``), ``plates`` (plate -> role), ``checks`` (``name``,
    ``value``, ``limit``, ``unit``, ``passed``, ``warning``), ``spine`` (:func:`spine_report`,
    or None), the entries of ``device``
    (:func:`~pinprbm.lift.device_report.device_report`: ``joints``, ``load_path``,
    ``interface_forces``; each None if not given) and ``residual_reduction``
    (:func:`pinprbm.lift.reduction.reduction_report`, or None: the raw inverse dynamics).
    """
    mass = float(box_mass) if box_mass is not None and math.isfinite(box_mass) else None
    payload = {
        "frames": int(frames),
        "ik_converged_frames": int(converged),
        "box_mass_kg": mass,
        "box_mass_source": box_source,
        "plates": dict(plates),
        "checks": [check.as_dict() for check in checks],
        "spine": spine,
        **(device or dict.fromkeys(("joints", "load_path", "interface_forces"))),
        "residual_reduction": residual_reduction,
    }
    return json.dumps(json_safe(payload), indent=2, allow_nan=False) + "\n"


#: A device fitted to its wearer on a posture whose pelvis is turned further than this from
#: upright was fitted in a stoop, not standing [deg] (stoop1's first frame: 4.6 deg).
FIT_TILT_LIMIT = 15.0
#: A foot mount moved further than this to fit the wearer is beyond what a bar's clamp
#: adjusts: the device does not fit the subject as designed [mm] (stoop1 74 mm, stoop3 84 mm).
FIT_SHIFT_LIMIT = 100.0


def fit_checks(fit) -> list[Check]:
    """The device's fit to the subject: upright (a check), within a bar's reach (a warning).

    Args:
        fit: The fit (:class:`~pinprbm.exo.standing_fit.StandingFit`).
    """
    name, shift = max(fit.shifts_mm.items(), key=lambda item: item[1])
    return [Check("exo_fit_upright", fit.tilt_deg, FIT_TILT_LIMIT, "deg",
                  "tilt from upright of the segment the exoskeleton is worn on, in the posture "
                  "it was fitted to the subject in (the trial's first frame)"),
            Check("exo_fit_shift", shift, FIT_SHIFT_LIMIT, "mm",
                  f"largest move of a mount to fit the exoskeleton to the subject ({name})",
                  warning=True)]


def trial_checks(inputs, without, with_device=None, fit=None) -> list[Check]:
    """Every quality check of a trial's run: marker fit, residuals, the inputs, the device.

    Args:
        inputs: The trial's inputs (:class:`~pinprbm.lift.inputs.TrialInputs`).
        without: The run without the device: the residual and marker checks judge the trial
            and the human model (the plates were recorded without the device); after a
            residual reduction, the reduced run with its fitted subject.
        with_device: The run with the device, if any (its frames solved, its springs' bends).
        fit: The device's fit to the subject, if it was fitted
            (:class:`~pinprbm.exo.standing_fit.StandingFit`): its posture is checked upright.

    Returns:
        The checks, in the order of the summary; ``all(c.passed for c in checks)`` is the
        verdict.
    """
    reduction = getattr(without, "reduction", None)  # the fitted subject's, if reduced
    subject = inputs.subject if reduction is None else reduction.subject
    checks = marker_checks(without) + residual_checks(without, subject)
    if inputs.static_weight is not None:
        checks.append(static_weight_check(inputs.static_weight, inputs.trial_weight))
    measured = inputs.box_measurement.mass
    if inputs.box_source == "given" and (inputs.options.box_mass > 0 or measured is not None):
        checks.append(box_mass_check(inputs.options.box_mass, measured))  # "no box" too
    if with_device is not None and with_device.device is not None:
        checks.append(exoskeleton_check(with_device))
        device = with_device.device
        if not device.converged.any() or np.isfinite(device.largest_joint_angle_deg).any():
            checks.append(exoskeleton_joint_check(with_device))  # a device with PRBM beams
        if fit is not None:
            checks += fit_checks(fit)
        checks += standing_checks(with_device, inputs.subject.human.model)
        checks.append(joint_rise_check(without, with_device))
    return checks
