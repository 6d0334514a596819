"""What the device does to the wearer, for the summary and the report of a lift.

One place that puts together the load path (:mod:`pinprbm.lift.load_path`), the interface
forces as the body feels them (:mod:`pinprbm.lift.interface_forces`) and the joint table
(:mod:`pinprbm.lift.joint_table`): :func:`device_report` for the JSON report,
:func:`summary_lines` for the summary. Forces in N, moments in N m.
"""

from __future__ import annotations

import pinocchio as pin

from .interface_forces import interface_forces
from .joint_table import joint_table
from .load_path import load_path


def device_report(without, with_device, model: pin.Model, fit=None) -> dict:
    """The report's entries on the device: its joints, load path, interface forces and fit.

    ``joints``: the joint table's rows; ``load_path`` (with the names of its ``held`` and
    ``root`` interfaces) and ``interface_forces``: their peaks, None without a device or for
    one without those roles; ``device_fit``: its held tips' points and shifts when it was
    fitted to the subject.

    Args:
        without: The run without the device.
        with_device: The run with it, or None.
        model: The human's model of the runs.
        fit: The device's fit to the subject (:class:`~pinprbm.exo.standing_fit.StandingFit`:
            ``device_fit`` gives its held tips' points and shifts), or None: its fitting as
            given (``device_fit`` None).
    """
    path, forces = _device_parts(with_device, model)
    summary = None
    if path is not None:
        summary = {"held": list(path.held_names), "root": path.root_name, **path.summary()}
    return {"joints": [row.as_dict() for row in joint_table(without, with_device)],
            "load_path": summary,
            "interface_forces": None if forces is None else forces.peaks(),
            "device_fit": None if fit is None else fit.as_dict()}


def _device_parts(with_device, model):
    """The load path and the interface forces of a run (each None if not given)."""
    if with_device is None or with_device.device is None:
        return None, None
    device = with_device.device
    return load_path(device), interface_forces(device, model, with_device.q)


def summary_lines(without, with_device, model: pin.Model) -> list[str]:
    """The summary's lines: the load path, the interface forces, the joint table."""
    path, forces = _device_parts(with_device, model)
    lines = []
    if path is not None:
        lines.append(_load_path_line(path, with_device.time))
    if forces is not None:
        lines.append(_forces_line(forces))
    head = "without  with the exoskeleton  change" if with_device is not None else "without"
    lines.append(f"peak joint moments, sagittal, max |M| ({head}):")
    lines += ["  " + row.line() for row in joint_table(without, with_device)]
    return lines


def _load_path_line(path, time) -> str:
    summary = path.summary()
    if summary["at_peak"] is None:
        return "load path of the glove load: n/a (no frame solved)"
    held = "+".join(path.held_names) or "no held tip"

    def shares(entry) -> str:
        def percent(value):
            return "" if value is None else f" ({value:.0f} %)"

        return (f"{entry['glove_N']:.0f} N at the gloves -> to the {held} "
                f"{entry['held_N']:.0f} N{percent(entry['held_percent'])}, into the "
                f"{path.root_name} {entry['root_N']:.0f} N{percent(entry['root_percent'])}")

    peak = summary["at_peak"]
    at = time[peak["frame"]] - time[0]
    return (f"load path of the glove load (down is positive; shares in % of the glove load; "
            f"with the device's weight {path.weight:.1f} N): at its peak ({at:.2f} s) "
            f"{shares(peak)}; mean over the trial {shares(summary['over_trial'])}")


def _forces_line(forces) -> str:
    peaks = forces.peaks()
    root = peaks["root"]

    def newtons(value, positive="", negative="") -> str:
        if value is None:
            return "n/a"
        side = positive if value >= 0 else negative
        return f"{abs(value):.0f} N" + (f" {side}" if side else "")

    text = (f"interface forces as the body feels them: {root['name']} pad ({root['frame']} "
            f"axes) normal {newtons(root['normal_N'], 'pressing forward', 'pulling back')}, "
            f"along the skin {newtons(root['along_N'])} (its Y part "
            f"{newtons(root['up_N'], 'up the back', 'down the back')})")
    for name, held in peaks["held"].items():
        text += (f"; {name} vertical {newtons(held['vertical_N'], 'up', 'down')}, horizontal "
                 f"{newtons(held['horizontal_N'])}")
    return text + " (peaks)"
