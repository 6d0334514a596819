"""``pinprbm lift``: joint loads of a lifting trial (default: the bundled stoop lift)."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError

NAME = "lift"
HELP = "joint moments and L5/S1 loads of a lifting trial (default: the bundled stoop lift)"


def add_arguments(parser) -> None:
    """Add the options of ``pinprbm lift``."""
    parser.add_argument("--c3d", type=Path, help="markers (C3D); default: the bundled stoop1 trial")
    parser.add_argument("--forces", type=Path, help="force CSV (t, then Fxyz, COPxyz per plate)")
    parser.add_argument("--box", type=Path, help="box trajectory CSV (t, x, z, angle)")
    parser.add_argument("--static", type=Path, help="static standing C3D (default: first frames)")
    parser.add_argument("--static-forces", type=Path, help="force CSV of the static trial")
    parser.add_argument("--subject-mass", type=float, metavar="KG", help="body mass [kg]")
    parser.add_argument("--box-mass", type=float, metavar="KG", help="box mass [kg] (bundled: 15)")
    parser.add_argument("--no-exo", action="store_true", help="without the exoskeleton")
    parser.add_argument(
        "--cutoff",
        type=float,
        default=6.0,
        metavar="HZ",
        help="low-pass cut-off of kinematics and forces [Hz] (default 6)",
    )
    parser.add_argument(
        "--max-gap",
        type=int,
        default=10,
        metavar="FRAMES",
        help="longest marker gap filled by interpolation (default 10)",
    )
    parser.add_argument("--out", type=Path, default=Path("loads.csv"), help="FILE.csv or FILE.sto")
    parser.add_argument("--plot", type=Path, metavar="FILE.png", help="plot the L5/S1 moment")


def make_exoskeleton(args, subject):
    """Return the exoskeleton of the run on the subject (the one place where it is created)."""
    from ..exo_trial import TrialExoskeleton

    return TrialExoskeleton(subject.human)


def _progress():
    if not sys.stderr.isatty():
        return None

    def show(stage: str, done: int, total: int) -> None:
        width = 30
        filled = int(width * done / total)
        sys.stderr.write(f"\r{stage:<20} [{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
        if done == total:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return show


def _inputs(args):
    from ..lifting_data import BOX_MASS, BundledTrial
    from ..subject import SubjectOptions, build_subject
    from ..trial import load_trial

    if args.c3d is None:
        if args.forces or args.box or args.static:
            raise InvalidInputError("--forces, --box and --static need --c3d")
        b = BundledTrial()
        trial = load_trial(b.c3d, b.forces, b.box, args.max_gap)
        static = load_trial(b.static_c3d, b.static_forces, None, args.max_gap)
        box_mass = BOX_MASS if args.box_mass is None else args.box_mass
        subject = build_subject(static, SubjectOptions(mass=args.subject_mass))
        return trial, subject, box_mass, True
    trial = load_trial(args.c3d, args.forces, args.box, args.max_gap)
    if args.static is not None:
        static = load_trial(args.static, args.static_forces, None, args.max_gap)
        options = SubjectOptions(mass=args.subject_mass)
    else:
        static, options = trial, SubjectOptions(mass=args.subject_mass, static_frames=10)
    return trial, build_subject(static, options), args.box_mass, False


def run(args) -> int:
    """Run ``pinprbm lift``; return the exit status."""
    from ..export import FORMATS, write_loads
    from ..lift import LiftOptions, run_lift

    if args.out.suffix.lower() not in FORMATS:
        raise InvalidInputError(f"--out {args.out} must end in .csv or .sto")
    if args.plot is not None:
        _matplotlib()  # fail before the run, not after it
    start = time.perf_counter()
    trial, subject, box_mass, bundled = _inputs(args)
    if not trial.plates:
        raise InvalidInputError(f"{trial.source} has no force plates; give --forces")
    two_plates = len(trial.plates) >= 2
    options = LiftOptions(
        cutoff=args.cutoff,
        feet_plates=(trial.plates[1 if two_plates else 0].name,),
        box_plate=trial.plates[0].name if two_plates and box_mass is not None else None,
        box_mass=box_mass,
    )
    exo = None if args.no_exo else make_exoskeleton(args, subject)
    result = run_lift(trial, subject, options, exoskeleton=exo, progress=_progress())
    write_loads(result, args.out)
    if args.plot is not None:
        _plot(result, args.plot, bundled)
    wall = time.perf_counter() - start
    k = int(np.argmax(result.l5s1_extension))
    exo_text = (
        "with the exoskeleton"
        if result.exoskeleton
        else (
            "without the exoskeleton"
        )
    )
    print(f"pinprbm lift: {trial.source}, {trial.n_frames} frames at {trial.rate:g} Hz, {exo_text}")
    print(
        f"  subject {subject.mass:.1f} kg, box {box_mass or 0:g} kg, cut-off {args.cutoff:g} Hz; "
        f"{trial.gaps.summary()}"
    )
    print(
        f"  marker residual: mean {1e3 * np.nanmean(result.marker_mean):.1f} mm, "
        f"max {1e3 * np.nanmax(result.marker_max):.1f} mm; IK converged "
        f"{int(result.converged.sum())}/{result.converged.size} frames"
    )
    print(
        f"  peak L5/S1 extension moment {result.l5s1_extension[k]:.1f} N m at "
        f"{result.time[k] - result.time[0]:.2f} s (bottom-up {np.max(result.l5s1_extension_bottom_up):.1f} N m)"
    )
    print(
        f"  max pelvis residual {np.max(np.linalg.norm(result.pelvis_residual[:, :3], axis=1)):.1f} N, "
        f"{np.max(np.linalg.norm(result.pelvis_residual[:, 3:], axis=1)):.1f} N m"
    )
    stages = ", ".join(f"{k.replace('_', ' ')} {v:.2f} s" for k, v in result.timings.items())
    print(f"  wall time {wall:.2f} s ({stages}); wrote {args.out}")
    return 0


def _matplotlib():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise InvalidInputError("--plot needs matplotlib: pip install 'pinprbm[plot]'") from None
    return plt


def _plot(result, path: Path, bundled: bool) -> None:
    from ..lifting_data import published_l5s1

    plt = _matplotlib()
    fig, ax = plt.subplots(figsize=(7, 4))
    t = result.time - result.time[0]
    ax.plot(t, result.l5s1_extension, label="pinprbm, top-down")
    ax.plot(t, result.l5s1_extension_bottom_up, "--", label="pinprbm, bottom-up")
    if bundled:
        for key, (tp, m) in published_l5s1().items():
            ax.plot(tp, m, ":", label=f"published, {key.replace('_', '-')}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("L5/S1 extension moment [N m]")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
