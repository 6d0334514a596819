"""What ``pinprbm optimize`` writes: the design's files, its report, history and plot.

:func:`verify` runs each trial through :func:`~pinprbm.lift.pipeline.run_lift` with the
written URDF (``--exoskeleton``'s way) and its fitting, and computes the objective from the
lift's own L5/S1 curves, so the report shows that the files hold the design the optimiser
judged. A device fitted to each trial's subject has a fitting per trial
(:func:`fitting_names`: the foot points differ).
"""

from __future__ import annotations

import csv
import io
import re
import tempfile
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from ..exo.standing_fit import resolved_fit
from ..lift.exoskeleton import TrialExoskeleton
from ..lift.pipeline import run_lift
from .device import FITTING_NAME, design_texts
from .objectives import cumulative
from .space import KINDS

URDF_FILE = "design.urdf"


def fitting_names(problem) -> list[str]:
    """The file name of each trial's fitting, in the problem's order of trials.

    The first trial's is ``exoskeleton_fitting.json`` (where ``--exoskeleton`` finds it). A
    device fitted to each trial's subject has one per trial
    (``exoskeleton_fitting_<index>_<trial>.json``); else they are all that first one.
    """
    if len(problem.trials) == 1 or resolved_fit(problem.device_fit, problem.exoskeleton,
                                                problem.fitting) == "none":
        return [FITTING_NAME] * len(problem.trials)
    stem = Path(FITTING_NAME).stem
    names = [FITTING_NAME]
    for i, trial in enumerate(problem.trials[1:], start=1):
        tag = trial if isinstance(trial, str) else Path(trial["c3d"]).stem
        names.append(f"{stem}_{i}_{re.sub(r'[^A-Za-z0-9_.-]', '_', tag)}.json")
    return names


def design_files(problem, result) -> dict[str, str]:
    """The final design's URDF and each trial's fitting texts, by file name."""
    files = {}
    for design, name in zip(result.designs, fitting_names(problem), strict=True):
        urdf, fitting = design_texts(design, result.final, problem.exoskeleton, problem.fitting)
        files.setdefault(URDF_FILE, urdf)
        files.setdefault(name, fitting)
    return files


def verify(problem, result, files: dict[str, str]) -> dict:
    """The objective of the written design, from lifts run with its URDF (see the module doc)."""
    values = []
    with tempfile.TemporaryDirectory() as folder:
        for name, text in files.items():
            Path(folder, name).write_text(text, encoding="utf-8")
        for design, outputs, fitting in zip(result.designs, result.first.outputs,
                                            fitting_names(problem), strict=True):
            device = TrialExoskeleton(design.subject.human, exoskeleton=Path(folder, URDF_FILE),
                                      fitting=Path(folder, fitting))
            lift = run_lift(design.inputs, device=device, kinematics=design.kinematics,
                            reduction=design.reduction)
            values.append(problem.objective.value(_lift_outputs(lift, design),
                                                  _reference(problem, outputs))[0])
    value = float(np.mean(values))
    final = result.objective["final"]
    return {"objective_from_lift": value,
            "relative_difference": abs(value - final) / abs(final) if final else abs(value)}


def _lift_outputs(lift, design):
    """A lift's L5/S1 curves on the design's frames, as the objectives read them."""
    frames = design.frames
    extension = lift.l5s1_extension[frames]
    compression = lift.l5s1_compression_with_extensors[frames]
    zero = np.zeros((frames.size, 1))
    muscles = (lift.spine.compression[frames] if lift.spine is not None
               else np.full(frames.size, np.nan))  # a lift without the muscle model
    return SimpleNamespace(time=lift.time[frames], extension=extension, d_extension=zero,
                           compression=compression, d_compression=zero,
                           muscle_compression=muscles, d_muscle_compression=zero)


def _reference(problem, outputs):
    return tuple(part[0] for part in problem.objective.parts(outputs))


def trial_summary(judged, designs, tags, limits) -> dict:
    """Per trial: peak and cumulative L5/S1, peak compression, interface forces, joints."""
    out = {}
    for outputs, design, tag in zip(judged.outputs, designs, tags, strict=True):
        joints = {joint: float(np.abs(outputs.moments[:, design.joint_names.index(joint)]).max())
                  for joint in limits.other_joints}
        out[tag] = {
            "peak_l5s1_extension_Nm": float(outputs.extension.max()),
            "cumulative_l5s1_Nms": cumulative(outputs)[0],
            "peak_l5s1_compression_N": float(outputs.compression.max()),
            "peak_interface_force_N": {name: float(outputs.forces[:, i].max())
                                       for i, name in enumerate(design.interfaces)},
            "peak_joint_moment_Nm": joints,
            "peak_spring_stress_MPa": float(np.abs(outputs.stress).max() / 1e6),
        }
        if outputs.muscle_compression is not None:
            out[tag]["peak_l5s1_muscle_compression_N"] = float(outputs.muscle_compression.max())
    return out


def report(problem, result, verification: dict) -> dict:
    """The report.json contents."""
    return {
        "problem": problem.source,
        "frames": {tag: [int(design.frames[0]), int(design.frames[-1]) + 1]
                   for tag, design in zip(result.tags, result.designs, strict=True)},
        "objective": {"kind": problem.objective.kind, **result.objective},
        "evaluations": result.evaluations,
        "iterations": result.iterations,
        "message": result.message,
        "converged": result.converged,
        "seconds": result.seconds,
        "parameters": {
            b.name: {"unit": KINDS[b.name].unit, "lower": b.lower, "upper": b.upper,
                     "initial": float(result.initial[i]), "final": float(result.final[i])}
            for i, b in enumerate(problem.parameters)},
        "gradient_check": result.gradient_check,
        "binding": [limit for limit in result.limits if limit["binding"]] + result.bounds,
        "limits": result.limits,
        "verification": verification,
        "device_fit": {tag: None if design.standing_fit is None else design.standing_fit.as_dict()
                       for tag, design in zip(result.tags, result.designs, strict=True)},
        "trials": {which: trial_summary(judged, result.designs, result.tags, problem.limits)
                   for which, judged in (("initial", result.first), ("final", result.last))},
    }


def history_csv(result) -> str:
    """The history, one row per iteration."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(result.history[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(result.history)
    return buffer.getvalue()


def plot(result, plt):
    """The L5/S1 curves before and after, and the objective per iteration (a figure)."""
    fig, (curves, history) = plt.subplots(1, 2, figsize=(11, 4))
    for first, last, tag in zip(result.first.outputs, result.last.outputs, result.tags,
                                 strict=True):
        time = first.time - first.time[0]
        line, = curves.plot(time, first.extension, "--", label=f"{tag} initial")
        curves.plot(time, last.extension, color=line.get_color(), label=f"{tag} optimised")
    curves.set(xlabel="time [s]", ylabel="L5/S1 extension moment [N m]")
    curves.legend()
    history.plot([h["iteration"] for h in result.history],
                 [h["objective"] for h in result.history], "o-")
    history.set(xlabel="iteration", ylabel="objective")
    fig.tight_layout()
    return fig
