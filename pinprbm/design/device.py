"""A design written out as a device: its URDF and fitting, for ``pinprbm lift --exoskeleton``.

The device's own URDF (the bundled one, or the problem's) with every spring joint's Gazebo
block given the design's rate and rest position (:mod:`pinprbm.exo.urdf`), at full
precision, and its fitting. The fitting is written as
``exoskeleton_fitting.json`` beside the URDF, where ``--exoskeleton`` finds it, with the
design's string rest lengths and the held tips' points on the feet: those the design was judged
with (fitted to its trial's subject, :attr:`~pinprbm.design.trial.TrialDesign.standing_fit`),
moved by the foot mounts' parameters.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError
from ..exo.assembly import fitting_path, robots_dir
from ..exo.generate import FITTING_NAME, URDF_NAME, urdf_text

__all__ = ["FITTING_NAME", "design_texts"]


def design_texts(design, p, exoskeleton=None, fitting=None) -> tuple[str, str]:
    """The URDF and fitting texts of design `p` of a :class:`~pinprbm.design.trial.TrialDesign`.

    Args:
        design: The trial design whose device is written.
        p: The design [the parameters' units].
        exoskeleton: The device's URDF the design was built with (None: the bundled one).
        fitting: Its fitting (None: beside the URDF, else the bundled one).
    """
    design.set_design(p)  # the device rebuilt for p's geometry
    stiffness, rest = design.space.springs_at(p)
    options = design.assembly.options
    if exoskeleton is not None:
        text = Path(exoskeleton).read_text(encoding="utf-8")
    elif options.changed_device():
        text = urdf_text(options.discretisation)
    else:
        text = (robots_dir() / URDF_NAME).read_text(encoding="utf-8")
    for spring, k, r in zip(design.solver.problem.springs.springs, stiffness, rest,
                            strict=True):
        text = _with_spring(text, spring.joint, float(k), float(r))
    document = json.loads(fitting_path(exoskeleton, fitting).read_text(encoding="utf-8"))
    lengths = dict(zip((s.name for s in design.strings), design.space.lengths_at(p),
                       strict=True))
    for string in document.get("strings", []):
        if string["name"] in lengths:
            string["rest_length_m"] = float(lengths[string["name"]])
    judged = {tip.name: np.array(tip.point) for tip in design.assembly.fitting.held_tips}
    for tip in document.get("held_tips", []):
        point = judged.get(tip["name"], np.array(tip["point_m"], dtype=float))
        if tip["name"] in design.space.mounts:
            point = point + design.space.mount_offset(tip["name"], p)
        tip["point_m"] = point.tolist()
    return text, json.dumps(document, indent=2) + "\n"


def _with_spring(text: str, joint: str, stiffness: float, rest: float) -> str:
    """`text` with the Gazebo block of `joint` giving `stiffness` and `rest`."""
    block = re.compile(r'(<gazebo\s+reference="' + re.escape(joint) + r'"[^>]*>)(.*?)(</gazebo>)',
                       re.DOTALL)
    found = block.search(text)
    if found is None:
        raise InvalidInputError(f"the device's URDF has no spring block of joint {joint!r}")
    body = re.sub(r"<springStiffness>[^<]*</springStiffness>",
                  f"<springStiffness>{stiffness!r}</springStiffness>", found.group(2))
    if "<springReference>" in body:
        body = re.sub(r"<springReference>[^<]*</springReference>",
                      f"<springReference>{rest!r}</springReference>", body)
    else:
        body = body.replace("</springStiffness>",
                            f"</springStiffness><springReference>{rest!r}</springReference>")
    return text[:found.start(2)] + body + text[found.end(2):]
