"""``pinprbm optimize``: the device's design optimised on lifting trials, exact gradients."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..atomic import OutputSet, check_output_folder
from ._common import STRICT_STATUS

NAME = "optimize"
HELP = ("design optimisation: the device's spring rates, rest angles, strings, interfaces and "
        "mounts for the lowest back load")
REPORT = "report.json"
HISTORY = "history.csv"
PLOT = "optimize.png"


def add_arguments(parser) -> None:
    """Add the options of ``pinprbm optimize``."""
    parser.add_argument("problem", type=Path, metavar="PROBLEM",
                        help="the design problem, a .toml or .json file (docs/optimize.md)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help=f"folder of the results: design.urdf (for pinprbm lift "
                        f"--exoskeleton) and its fitting (one per trial for a device fitted "
                        f"to each trial's subject), {REPORT}, {HISTORY}")
    parser.add_argument("--plot", action="store_true",
                        help=f"also {PLOT}: the L5/S1 curves before and after, and the "
                        "objective per iteration (needs matplotlib)")
    parser.add_argument("--strict", action="store_true",
                        help=f"exit with status {STRICT_STATUS} if the optimiser did not "
                        "converge (the best design found is still written)")
    parser.add_argument("--no-gradient-check", action="store_true",
                        help="skip the check of the exact gradient against finite "
                        "differences at the first design (2 evaluations per parameter)")


def run(args) -> int:
    """Run ``pinprbm optimize``; return the exit status."""
    from ..design.optimize import BRANCH_TOLERANCE, optimize
    from ..design.problem import read_problem
    from ..design.report import (
        URDF_FILE,
        design_files,
        fitting_names,
        history_csv,
        plot,
        report,
        verify,
    )
    from ..validation import json_safe
    from ._outputs import figure_png, pyplot

    problem = read_problem(args.problem)
    names = [URDF_FILE, *dict.fromkeys(fitting_names(problem)), REPORT, HISTORY]
    names += [PLOT] * args.plot
    out = check_output_folder("--out", args.out, names, problem_files(args.problem, problem),
                              create=True)
    plt = pyplot() if args.plot else None  # a missing matplotlib said before the work

    def say(line: str) -> None:
        print(f"pinprbm optimize: {line}", file=sys.stderr, flush=True)

    result = optimize(problem, progress=say, gradient_check=not args.no_gradient_check)
    files = design_files(problem, result)
    say("verifying the design's URDF through the lift")
    verification = verify(problem, result, files)
    contents = {**files, REPORT: json.dumps(json_safe(report(problem, result, verification)),
                                            indent=2, allow_nan=False) + "\n",
                HISTORY: history_csv(result)}
    if plt is not None:
        contents[PLOT] = figure_png(plot(result, plt))
    created = not out.exists()
    out.mkdir(exist_ok=True)
    try:
        with OutputSet() as outputs:
            for name, content in contents.items():
                outputs.add(out / name, content)
            outputs.commit()
    except BaseException:
        if created and not any(out.iterdir()):
            out.rmdir()
        raise
    initial, final = result.objective["initial"], result.objective["final"]
    change = f" ({100 * (final / initial - 1.0):+.1f} %)" if initial else ""
    print(f"pinprbm optimize: {_ending(result, problem)}{problem.objective.kind} "
          f"{initial:.6g} -> {final:.6g}{change}, {result.evaluations} evaluations, "
          f"{result.seconds:.1f} s; "
          f"the lift with {out / 'design.urdf'} gives "
          f"{verification['objective_from_lift']:.6g}; written to {out}")
    if verification["relative_difference"] > BRANCH_TOLERANCE:
        print(f"pinprbm optimize: warning: the lift with {out / URDF_FILE} gives "
              f"{verification['objective_from_lift']:.6g}, not the optimiser's {final:.6g} "
              f"({100 * verification['relative_difference']:.2g} %): the written design is "
              "not the one judged", file=sys.stderr)
    fittings = fitting_names(problem)
    if len(set(fittings)) > 1:  # fitted to each trial's subject: a fitting per trial
        print("pinprbm optimize: each trial's fitting (the device fitted to its subject): "
              + "; ".join(f"{tag}: pinprbm lift --exoskeleton {out / URDF_FILE} --fitting "
                          f"{out / name}" for tag, name in zip(result.tags, fittings,
                                                                strict=True)))
    return STRICT_STATUS if args.strict and not result.converged else 0


def _ending(result, problem) -> str:
    """How the optimiser ended, when it did not converge."""
    if result.converged:
        return ""
    return (f"NOT CONVERGED (SLSQP: {result.message}, after {result.iterations} iterations; "
            f"[optimizer] max_iterations = {problem.max_iterations}): the best design found, ")


def problem_files(path: Path, problem) -> list[tuple[str, Path]]:
    """The files a problem's run reads, as ``(what, path)``.

    The problem file, its device's URDF and fitting (found beside the URDF too, as the run
    does) and its trials' files: no output may be one of them.
    """
    from ..exo.assembly import fitting_path

    files = [("PROBLEM", path)]
    if problem.exoskeleton is not None or problem.fitting is not None:
        files += [(f"{problem.source} exoskeleton", problem.exoskeleton),
                  (f"{problem.source} fitting", fitting_path(problem.exoskeleton,
                                                             problem.fitting))]
    files += [(f"{problem.source} trials[{i}] {key}", file)
              for i, trial in enumerate(problem.trials) if isinstance(trial, dict)
              for key, file in trial.items()]
    return files
