"""``pinprbm lift``: joint loads of a lifting trial (default: the bundled stoop lift)."""

from __future__ import annotations

import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..atomic import OutputSet, check_output_folder
from ..errors import InvalidInputError
from ..validation import network_address
from ._common import STRICT_STATUS
from ._device import add_device_arguments, device_files
from ._lift_inputs import add_input_arguments, input_files, lift_inputs
from ._outputs import check_output_files, figure_png, pyplot
from ._progress import terminal_progress

NAME = "lift"
#: pinprbm.exo.standing_fit.DEVICE_FITS, written out: the command line starts without
#: Pinocchio (tests/commands/test_cli_lift.py keeps the two equal).
DEVICE_FITS = ("auto", "trial", "none")
HELP = "joint moments and L5/S1 loads of a lifting trial (default: the bundled stoop lift)"


def add_arguments(parser) -> None:
    """Add the options of ``pinprbm lift``."""
    add_input_arguments(parser)
    add_device_arguments(parser)
    parser.add_argument("--no-exo", action="store_true", help="without the exoskeleton")
    parser.add_argument(
        "--device-fit", choices=DEVICE_FITS, default="auto",  # standing_fit's, kept light
        help="how the device is fitted to the subject: trial, its foot mounts where its strips "
        "hang on the trial's first frame (the subject standing with it on); none, the fitting's "
        "points as they are; auto (default): trial for the bundled device, none for a device "
        "or fitting of one's own (docs/device.md)")
    parser.add_argument("--no-residual-reduction", action="store_true",
                        help="the raw inverse dynamics: no fit of the body's inertias and the "
                        "pelvis's path to the forces (docs/residual_reduction.md)")
    parser.add_argument("--plates-with-device", action="store_true",
                        help="the trial was recorded with the device worn: its weight is in "
                        "the plates already (default: recorded without it, the weight added; "
                        "no residual reduction, which fits the body alone)")
    parser.add_argument("--out", type=Path, default=Path("loads.csv"), metavar="FILE.csv|.sto",
                        help="the loads table, CSV or OpenSim .sto (default loads.csv)")
    parser.add_argument("--plot", type=Path, metavar="FILE.png", help="plot the L5/S1 moment")
    parser.add_argument(
        "--view", action="store_true",
        help="show the trial in Meshcat as it is computed, then play it in the browser with "
        "the L5/S1 moment under it: on a terminal in a loop until Ctrl-C, otherwise once",
    )
    parser.add_argument("--open", action="store_true",
                        help="open the viewer's page in the system's web browser (with --view)")
    parser.add_argument(
        "--hold", metavar="SECONDS",  # read by check_outputs: one line for a bad value
        help="after the run keep the viewer up for SECONDS [s], the trial playing in a loop "
        "(with --view; for scripts: a browser that connects meanwhile gets the whole trial)",
    )
    parser.add_argument("--zmq-url", help="Meshcat server for --view (default: start one)")
    parser.add_argument("--html", type=Path, metavar="FILE.html",
                        help="write the trial as a standalone Meshcat recording, with the "
                        "L5/S1 moment (and the muscle model's compression) plotted under the "
                        "view")
    parser.add_argument("--opensim-loads", type=Path, metavar="DIR",
                        help="write the exoskeleton's loads on the human as OpenSim external "
                        "loads, DIR/exoskeleton_loads.mot and .xml (docs/device.md)")
    parser.add_argument("--report", type=Path, metavar="FILE.json",
                        help="write the plates, the box mass and the quality checks as JSON")
    parser.add_argument("--strict", action="store_true",
                        help=f"exit with status {STRICT_STATUS} if a quality check fails "
                        "(the outputs are still written)")


def check_outputs(args) -> None:
    """Refuse, before any work, bad outputs and viewer options.

    An output that cannot be written or would overwrite an input, a --zmq-url that is not
    tcp://host:port, a --hold that is not a finite number of seconds >= 0 (else it becomes
    that number), and the viewer's options without --view.
    """
    inputs = input_files(args) + device_files(args)
    if args.opensim_loads is not None:  # its folder first, for messages about the folder
        check_output_folder("--opensim-loads", args.opensim_loads,
                            [path.name for _, path, _ in _opensim_outputs(args)], inputs)
    check_output_files(
        [("--out", args.out, (".csv", ".sto")), ("--plot", args.plot, (".png",)),
         ("--html", args.html, (".html", ".htm")), ("--report", args.report, (".json",)),
         *_opensim_outputs(args)],
        inputs,
    )
    if args.opensim_loads is not None and args.no_exo:
        raise InvalidInputError("--opensim-loads writes the exoskeleton's loads; drop --no-exo")
    if args.device_fit != "auto" and args.no_exo:
        raise InvalidInputError(f"--device-fit {args.device_fit} says how the exoskeleton is "
                                "fitted to the subject, but --no-exo leaves it out; drop one")
    if args.plates_with_device and args.no_exo:
        raise InvalidInputError(
            "--plates-with-device says the plates hold the device's weight, but --no-exo leaves "
            "the device out: the body would carry its weight; drop --no-exo to model the device "
            "worn, or drop --plates-with-device for a trial recorded without it")
    for option, given, what in (
        ("--zmq-url", args.zmq_url is not None, "names the Meshcat server of --view"),
        ("--open", args.open, "opens the page of --view"),
        ("--hold", args.hold is not None, "keeps the viewer of --view up"),
    ):
        if given and not args.view:
            raise InvalidInputError(f"{option} {what}; add --view")
    if args.zmq_url is not None:
        network_address("--zmq-url", args.zmq_url, ("tcp",), "tcp://127.0.0.1:6000")
    args.hold = hold_seconds(args.hold)


def _opensim_outputs(args) -> list:
    """The two files of --opensim-loads, as outputs to check (none if not asked for)."""
    from ..lift.opensim_loads import MOT_NAME, XML_NAME

    if args.opensim_loads is None:
        return []
    return [("--opensim-loads", args.opensim_loads / name, (Path(name).suffix,))
            for name in (MOT_NAME, XML_NAME)]


def hold_seconds(text: str | None) -> float | None:
    """--hold as seconds [s]: a finite number >= 0 (None if not given).

    Raises:
        InvalidInputError: Anything else, in one line (argparse's own error for a value that
            is not a number would print the usage first).
    """
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value >= 0):
        raise InvalidInputError(f"--hold must be a finite number of seconds >= 0, got '{text}'")
    return value


def _viewer_failed(error) -> None:
    print(f"pinprbm lift: viewer: {error}; the results are still written", file=sys.stderr)


def _open_viewer(args, scene):
    """A live viewer of the run's scene, or None (reported) if none can be had."""
    from ..viewer.live import SceneViewer, ViewerError

    try:
        viewer = SceneViewer(scene, zmq_url=args.zmq_url, open_browser=args.open)
    except ViewerError as error:
        _viewer_failed(error)
        return None
    print(f"pinprbm lift: Meshcat at {viewer.url}", file=sys.stderr)
    return viewer


def _scene(subject, exo):
    from ..viewer.trial import trial_scene  # the viewer's modules only when shown

    return trial_scene(subject, exo)


def _streaming(exo, viewer):
    """The exoskeleton hook: the exoskeleton, shown as it is solved when there is a viewer."""
    if viewer is None:
        return exo
    from ..viewer.trial import StreamingExoskeleton

    return StreamingExoskeleton(exo, viewer, _viewer_failed)


def _frames(inputs, result, exo):
    from ..viewer.trial import trial_frames

    return trial_frames(inputs.trial, inputs.subject, inputs.options, result, exo)


def _l5s1_plot(inputs, baseline, result, exo):
    """The L5/S1 plot under the view (with the published curves for the bundled trial)."""
    from ..mocap.bundled import published_l5s1
    from ..viewer.trial import l5s1_plot

    return l5s1_plot(baseline, None if exo is None else result,
                     published_l5s1() if inputs.bundled_name else None)


def interactive() -> bool:
    """Whether a person runs the command at a terminal (standard input and error are one)."""
    return sys.stdin.isatty() and sys.stderr.isatty()


def _watch(args, viewer, frames, plot) -> bool:
    """Hand the trial to the browser and keep the viewer up as asked; False if it failed.

    At a terminal the trial loops until Ctrl-C; otherwise it plays once (the viewer stays up
    that long, as for a replay), or loops for --hold seconds: with --hold 0 it is left
    looping in a server of the user's (--zmq-url), and in none that this run started.
    """
    from ..viewer.live import ViewerError

    if viewer.closed:  # it failed while streaming: reported then
        return False
    try:
        if args.hold is None and not interactive():
            viewer.wait(viewer.play(frames, loop=False, plot=plot))
            return True
        if args.hold == 0 and viewer.server is not None:
            return True  # nothing would keep the trial: the server this run started ends now
        viewer.play(frames, loop=True, plot=plot)
        if args.hold is None:
            until = " until Ctrl-C"
        else:
            until = f" for {args.hold:g} s (Ctrl-C stops it sooner)" if args.hold else ""
        seek = ", or click the plot" if viewer.has_panel else ""
        print(f"pinprbm lift: the trial plays in a loop at {viewer.url}{until}; pause, scrub "
              f"and speed under Open Controls > Animations{seek}", file=sys.stderr, flush=True)
        viewer.wait(args.hold)
    except ViewerError as error:
        _viewer_failed(error)
        return False
    finally:
        viewer.close()
    return True


def make_exoskeleton(args, subject):
    """Return the exoskeleton of the run on the subject (the one place where it is created)."""
    from ..lift.exoskeleton import TrialExoskeleton

    return TrialExoskeleton(subject.human, exoskeleton=args.exoskeleton, fitting=args.fitting,
                            device_fit=args.device_fit)


def run(args) -> int:
    """Run ``pinprbm lift``; return the exit status."""
    from ..body.human import load_human
    from ..lift.pipeline import compute_kinematics, run_lift
    from ..lift.quality import trial_checks

    check_outputs(args)  # every output is checked before the run, so a typo costs no trial
    start = time.perf_counter()
    shown = args.view or args.html is not None
    inputs = lift_inputs(args, load_human(with_visuals=shown))
    inputs = replace(inputs, options=replace(
        inputs.options, residual_reduction=not args.no_residual_reduction,
        plates_with_device=args.plates_with_device))
    trial, subject, options = inputs.trial, inputs.subject, inputs.options
    exo = None if args.no_exo else make_exoskeleton(args, subject)
    scene = _scene(subject, exo) if shown else None
    viewer = _open_viewer(args, scene) if args.view else None
    progress = terminal_progress()
    kinematics = compute_kinematics(trial, subject, options, progress)
    baseline = run_lift(inputs, progress=progress, kinematics=kinematics)
    result = baseline
    if exo is not None:  # the same reduction: the device's run differs by the device alone
        result = run_lift(trial, subject, options, device=_streaming(exo, viewer),
                          progress=progress, kinematics=kinematics, loads=baseline.loads,
                          reduction=baseline.reduction)
    fit = None if exo is None else exo.standing_fit
    checks = trial_checks(inputs, baseline, result, fit)
    frames = _frames(inputs, result, exo) if shown else None
    plot = _l5s1_plot(inputs, baseline, result, exo) if shown else None
    # The outputs and the summary come first: they are whole whatever the viewer does next.
    written = _write_outputs(args, inputs, baseline, result, checks, scene, frames, plot, fit)
    _print_summary(args, inputs, kinematics, baseline, result, checks, written,
                   time.perf_counter() - start, fit)
    sys.stdout.flush()  # before the viewer holds the process: a pipe sees the summary now
    status = 0
    if args.strict and any(check.failed for check in checks):
        status = STRICT_STATUS
    if args.view and not (viewer is not None and _watch(args, viewer, frames, plot)):
        status = status or 1
    return status


def _reduction_lines(args, baseline, result) -> list[str]:
    """The summary's lines of the residual reduction (or why there was none)."""
    if baseline.reduction is None:
        why = "--no-residual-reduction" if args.no_residual_reduction else "--plates-with-device"
        return [f"residual reduction: not run ({why}): the raw inverse dynamics"]
    return baseline.reduction.lines(baseline, None if args.no_exo else result)


def _write_outputs(args, inputs, baseline, result, checks, scene, frames, plot,
                   fit) -> list[Path]:
    """Prepare every output of the run, then replace them together (see pinprbm.atomic)."""
    from ..lift import quality
    from ..lift.device_report import device_report
    from ..lift.export import joint_loads_text

    with OutputSet() as outputs:
        outputs.add(args.out, joint_loads_text(result, args.out))
        if args.plot is not None:
            outputs.add(args.plot, _plot(baseline, None if args.no_exo else result,
                                         inputs.bundled_name is not None))
        if args.html is not None:
            from ..viewer.live import Recording

            recording = Recording(scene, plot=plot).extend(frames)
            outputs.add(args.html, recording.html(title=inputs.trial.source))
        if args.opensim_loads is not None:
            from ..lift.opensim_loads import opensim_loads

            for (_, path, _), text in zip(_opensim_outputs(args),
                                          opensim_loads(result.device, result.time), strict=True):
                outputs.add(path, text)
        if args.report is not None:
            box_mass = inputs.options.box_mass if inputs.box_source != "none" else None
            outputs.add(args.report, quality.report_json(
                inputs.trial.n_frames, int(result.ik.converged.sum()), box_mass,
                inputs.box_source, inputs.options.plates.as_dict(), checks,
                quality.spine_report(baseline, None if args.no_exo else result),
                device_report(baseline, None if args.no_exo else result,
                              inputs.subject.human.model, fit),
                None if baseline.reduction is None else baseline.reduction.report(
                    baseline, None if args.no_exo else result)))
        return outputs.commit()


def _box_text(inputs, result) -> str:
    mass, measured = inputs.options.box_mass, inputs.box_measurement
    if inputs.box_source == "none":
        return f"no box ({measured.detail})"
    if mass == 0:
        return "no box (--box-mass 0)"
    if inputs.box_source == "given":
        seen = ("the data show none" if measured.mass is None else
                f"{measured.mass:.1f} kg measured from the {measured.source}")
        text = f"{mass:g} kg given ({seen})"
    else:
        text = f"{mass:.1f} kg measured from the {measured.source} ({measured.detail})"
    motion = result.loads.box_motion
    if motion == "none":  # no box file and gaps in the hand markers: say so, it is a guess
        return text + "; its acceleration taken as zero (no box trajectory, hand markers missing)"
    return text + "; its acceleration from the " + motion


def _print_summary(args, inputs, kinematics, baseline, result, checks, written, wall,
                   device_fit) -> None:
    from ..lift.device_report import summary_lines

    trial, subject = inputs.trial, inputs.subject
    exo_text = "without the exoskeleton" if args.no_exo else "with the exoskeleton"
    print(f"pinprbm lift: {trial.source}, {trial.n_frames} frames at {trial.rate:g} Hz, {exo_text}")
    print(f"  plates: {inputs.options.plates.describe()}")
    print(f"  box: {_box_text(inputs, result)}")
    print(f"  subject {subject.mass:.1f} kg, scaled to {inputs.static_source}; cut-off "
          f"{args.cutoff:g} Hz; {trial.gaps.summary()}")
    fit = baseline.ik  # the reduced run's: the pelvis correction moves the markers
    frame, marker = fit.worst()
    print(f"  inverse kinematics: {int(fit.converged.sum())}/{fit.converged.size} frames "
          "converged (Levenberg-Marquardt, stopped on the gradient or the relative decrease); "
          f"marker error mean {1e3 * np.nanmean(fit.residuals):.1f} mm, frame RMS up to "
          f"{1e3 * np.nanmax(fit.rms_residual):.1f} mm, largest "
          f"{1e3 * fit.residuals[frame, marker]:.1f} mm ({fit.marker_names[marker]}, frame "
          f"{frame})")
    print("  peak L5/S1 extension moment " + _peak_text(baseline) + " without the exoskeleton")
    if not args.no_exo:
        change = _peak(result.l5s1_extension) / _peak(baseline.l5s1_extension) - 1.0
        print("  peak L5/S1 extension moment " + _peak_text(result)
              + f" with the exoskeleton ({100 * change:+.1f} %)")
        print("  exoskeleton: " + _exo_summary(result))
        print("  exoskeleton fitted to the subject: " + _fit_text(device_fit))
    print("  peak L5/S1 compression with the back extensors " + _compression_text(baseline)
          + " without the exoskeleton")
    if not args.no_exo:
        print("  peak L5/S1 compression with the back extensors " + _compression_text(result)
              + " with the exoskeleton")
    for line in _muscle_lines(baseline, None if args.no_exo else result) + summary_lines(
            baseline, None if args.no_exo else result, subject.human.model):
        print("  " + line)
    residuals = [_residual_text(baseline) + " without the exoskeleton"]
    if not args.no_exo:
        weight = ("in the plates as recorded" if args.plates_with_device
                  else "added to the plates' forces")
        residuals.append(_residual_text(result) + f" with it (its weight {weight})")
    print("  max pelvis residual " + "; ".join(residuals))
    for line in _reduction_lines(args, baseline, result):
        print("  " + line)
    print("  checks (Hicks et al. 2015; inputs against each other):")
    for check in checks:
        print(f"    {check.line()}")
    stages = ", ".join(f"{k.replace('_', ' ')} {v:.2f} s"
                       for k, v in _stage_times(kinematics, baseline, result).items())
    print(f"  wall time {wall:.2f} s ({stages}); wrote {', '.join(str(p) for p in written)}")
    for check in checks:
        if not check.passed:
            print(f"pinprbm lift: warning: {check.line()}", file=sys.stderr)


def _stage_times(kinematics, baseline, result) -> dict[str, float]:
    """Each stage's time [s] over both runs, in the pipeline's order, the shared kinematics once."""
    if result is baseline:
        return dict(result.timings)
    return {stage: seconds + (0.0 if stage in kinematics.timings else
                              baseline.timings.get(stage, 0.0))
            for stage, seconds in result.timings.items()}


def _residual_text(result) -> str:
    residual = np.linalg.norm(result.pelvis_residual.reshape(-1, 2, 3), axis=2)
    return f"{_peak(residual[:, 0]):.1f} N, {_peak(residual[:, 1]):.1f} N m"


def _peak(values) -> float:
    """The largest finite value, NaN when there is none (every frame unsolved)."""
    return float(np.nanmax(values)) if np.isfinite(values).any() else float("nan")


def _peak_text(result) -> str:
    if not np.isfinite(result.l5s1_extension).any():
        return "n/a (no frame solved)"
    k = int(np.nanargmax(result.l5s1_extension))
    return (f"{result.l5s1_extension[k]:.1f} N m at {result.time[k] - result.time[0]:.2f} s "
            f"(bottom-up {np.nanmax(result.l5s1_extension_bottom_up):.1f} N m)")


def _compression_text(result) -> str:
    """The peak compression with the extensors, its parts, and where it lies against NIOSH."""
    from ..lift.extensors import niosh_text

    compression = result.l5s1_compression_with_extensors
    if not np.isfinite(compression).any():
        return "n/a (no frame solved)"
    k = int(np.nanargmax(compression))
    return (f"{compression[k]:.0f} N at {result.time[k] - result.time[0]:.2f} s (extensor "
            f"{result.l5s1_extensor_force[k]:.0f} N at {100 * result.extensor_moment_arm:g} cm "
            f"+ net {result.l5s1_force[k, 1]:.0f} N; {niosh_text(compression[k])})")


def _muscle_lines(baseline, with_device) -> list[str]:
    """The muscle model's peaks without and with the device, its frames, its assumptions."""
    if baseline.spine is None:
        return ["lumbar muscles: not computed (spine model: the single extensor only)"]
    runs = [(baseline, "without the exoskeleton")]
    if with_device is not None:
        runs.append((with_device, "with the exoskeleton"))
    lines, first = [], baseline.spine.peaks()
    for result, name in runs:
        lines += _muscle_peaks(result, name, None if result is baseline else first)
    lines.append("lumbar muscles: " + "; ".join(_frames_text(result.spine, name)
                                                for result, name in runs))
    lines.append("lumbar muscles' assumptions: " + _assumptions(baseline.spine))
    return lines


def _muscle_peaks(result, name: str, before: dict | None) -> list[str]:
    """The compression and shear lines of a run, their change from `before`'s peaks if given."""
    from ..lift.extensors import niosh_text, shear_text

    peaks = result.spine.peaks()
    compression, shear, lateral = (
        peaks["compression_N"], peaks["shear_anterior_N"], peaks["shear_lateral_N"])
    changed, sheared = "", ""
    if before is not None:
        changed = f" ({_change(compression, before['compression_N'])})"
        sheared = (f" (AP {_change(shear, before['shear_anterior_N'])}, lateral "
                   f"{_change(lateral, before['shear_lateral_N'])})")
    ap_text = _shear(shear, "anterior", "posterior")
    lateral_text = _shear(lateral, "to the right", "to the left")
    return [
        f"peak L5/S1 compression with the lumbar muscles {_newtons(compression)} at "
        f"{_peak_time(result, result.spine.compression)} (along the trunk "
        f"{_newtons(peaks['compression_trunk_axis_N'])}; {niosh_text(_number(compression))}) "
        f"{name}{changed}",
        f"peak L5/S1 shear with the lumbar muscles: {ap_text} at "
        f"{_peak_time(result, np.abs(result.spine.ap_shear))}, lateral {lateral_text} "
        f"({shear_text(_number(shear))}) {name}{sheared}",
    ]


def _number(value) -> float:
    return math.nan if value is None else value


def _newtons(value) -> str:
    return "n/a" if value is None else f"{value:.0f} N"


def _shear(value, positive: str, negative: str) -> str:
    if value is None:
        return "n/a"
    return f"{abs(value):.0f} N {positive if value >= 0 else negative}"


def _change(value, before) -> str:
    """The change of a peak's size from before, in %."""
    from ..lift.quality import peak_change

    change = peak_change(value, before)
    return "n/a" if change is None else f"{change:+.1f} %"


def _peak_time(result, values) -> str:
    if not np.isfinite(values).any():
        return "n/a"
    return f"{result.time[int(np.nanargmax(values))] - result.time[0]:.2f} s"


def _frames_text(spine, name: str) -> str:
    peaks = spine.peaks()
    text = f"{peaks['solved_frames']}/{peaks['frames']} frames solved {name}"
    if peaks["reserve_frames"] == 0:
        return text + ", no reserve moment needed"
    return (f"{text}, a reserve moment in {peaks['reserve_frames']} frames (largest "
            f"{peaks['largest_reserve_Nm']:.1f} N m, where the fascicles at their maximum stress "
            f"make at most {peaks['extension_capacity_Nm']:.0f} N m of extension: they fall "
            "short there, and the compression is low)")


def _assumptions(spine) -> str:
    table, options = spine.table, spine.options
    return (f"{len(table.names)} fascicles of {table.source}; lumbar rhythm L5/S1 "
            f"{100 * options.l5s1_share:.1f} % of the lumbar flexion; maximum stress "
            f"{options.max_stress / 1e4:.0f} N/cm^2, specific tension "
            f"{options.specific_tension / 1e4:.0f} N/cm^2; disc frame L5's (the trunk frame "
            "turned back by the flexion above L5/S1); docs/spine.md")


def _fit_text(fit) -> str:
    """How the device was fitted to the subject (the summary's line)."""
    if fit is None:
        return ("its fitting's points as they are (--device-fit none, or a device or fitting of "
                "one's own: --device-fit trial fits it)")
    return ("its foot mounts moved to where its strips hang on the trial's first frame (the "
            f"subject standing with it on), by {fit.describe()} (--device-fit none: the "
            "fitting's points)")


def _exo_summary(result) -> str:
    """Frames converged and stable, and each interface's peak force and string's peak tension.

    From the device's own interfaces and strings, so that a device of one's own is summed up
    by its own.
    """
    device = result.device
    frames = device.frames

    def peak(values) -> str:
        return f"{np.nanmax(values):.0f}" if np.any(np.isfinite(values)) else "-"

    forces = [f"{name} {peak(device.force(name))}" for name in device.interfaces]
    tensions = [f"{name} {peak(device.tension(name))}" for name in device.strings]
    text = (f"{int(np.sum(device.converged))}/{frames} frames converged, "
            f"{int(np.sum(device.converged & device.stable))}/{frames} stable; peak force on the "
            "human [N]: " + ", ".join(forces))
    return text + ("; peak string tension [N]: " + ", ".join(tensions) if tensions else "")


def _plot(baseline, with_exo, bundled: bool) -> bytes:
    """L5/S1 extension moment over time, without and with the exoskeleton, and published."""
    from ..mocap.bundled import published_l5s1

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    t = baseline.time - baseline.time[0]
    ax.plot(t, baseline.l5s1_extension, label="pinprbm, without exoskeleton")
    if with_exo is not None:
        ax.plot(t, with_exo.l5s1_extension, label="pinprbm, with exoskeleton")
    if bundled:
        for key, (tp, m) in published_l5s1().items():
            ax.plot(tp, m, ":", label=f"published, {key.replace('_', '-')}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("L5/S1 extension moment [N m]")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return figure_png(fig)
