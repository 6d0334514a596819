"""``pinprbm inverse``: the tip force (and moment) that puts a cantilever's tip at a target."""

from __future__ import annotations

import argparse
import math
import sys

from ..errors import InvalidInputError
from ._common import add_beam_arguments, beam_from_args, finite, print_json

NAME = "inverse"
HELP = "find the tip force that puts a cantilever PRBM's tip at an observed position (or pose)"
METHODS = ("exact", "p-controller")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    from ..beams.constraint_force import GAIN, RAMP, STEPS

    add_beam_arguments(parser)
    parser.add_argument(
        "--target", type=float, nargs=2, required=True, metavar=("X", "Y"),
        help="observed tip position [m] (clamp at the origin, beam along +x)",
    )
    parser.add_argument(
        "--target-angle", type=float, metavar="DEG",
        help="observed tip angle from +x [deg]: also find the tip moment (exact method only)",
    )
    parser.add_argument(
        "--method", choices=METHODS, default="exact",
        help="exact (held tip, multipliers) or p-controller (the study's Constraint Force)",
    )
    parser.add_argument("--gain", type=float, default=GAIN, help=f"k_e [N/m] ({GAIN:g})")
    parser.add_argument("--ramp", type=int, default=RAMP, help=f"n_ramp [steps] ({RAMP})")
    parser.add_argument("--steps", type=int, default=STEPS, help=f"controller steps ({STEPS})")


def run(args: argparse.Namespace) -> int:
    """Solve and print the force, the reached tip and the conditioning."""
    from ..beams.cantilever import Cantilever
    from ..beams.constraint_force import solve_constraint_force
    from ..beams.inverse import solve_tip_load, tip_load_at
    from ..beams.shape_checks import shape_warnings

    target = finite("--target", args.target)
    beam = beam_from_args(args)
    cantilever = Cantilever(beam, args.segments, args.layout)
    payload = {"method": args.method}
    if args.method == "exact":
        angle = None
        if args.target_angle is not None:
            angle = math.radians(finite("--target-angle", [args.target_angle])[0])
        load = solve_tip_load(cantilever, target, angle)
        payload["iterations"] = load.equilibrium.iterations
    else:
        if args.target_angle is not None:
            raise InvalidInputError(
                "--target-angle needs --method exact: the p-controller pulls the tip's position"
            )
        controller = solve_constraint_force(cantilever, target, args.gain, args.ramp, args.steps)
        load = tip_load_at(cantilever, controller.equilibrium, controller.force, target=target)
        payload.update(steps=args.steps, gain_n_per_m=args.gain, ramp=args.ramp)
    per_mm = load.force_change_per_mm
    payload.update(
        force=load.force.tolist(),
        moment=load.moment,
        tip=load.tip.tolist(),
        tip_angle_deg=math.degrees(load.tip_angle),
        tip_error_m=load.tip_error_m,
        condition_number=load.condition_number,
        force_change_per_mm_n={
            "largest": per_mm.largest, "tangent": per_mm.tangent, "normal": per_mm.normal
        },
        stable=load.equilibrium.stable,
        marginal=load.equilibrium.marginal,
        min_eigenvalue=load.equilibrium.min_eigenvalue,
        free_motions=load.equilibrium.free_motions,
        stable_under_dead_load=load.dead_load_min_eigenvalue > 0.0,
        ei=beam.ei,
        warnings=shape_warnings(beam.length, load.equilibrium.q, args.layout),
    )
    for warning in payload["warnings"]:
        print(f"pinprbm inverse: warning: {warning}", file=sys.stderr)
    if args.json:
        print_json(payload)
        return 0
    _print(payload, beam, args)
    return 0


def _print(payload: dict, beam, args: argparse.Namespace) -> None:
    fx, fy = payload["force"]
    print(f"beam: L = {beam.length:g} m, EI = {beam.ei:.4g} N m^2, {args.segments} pieces "
          f"({args.layout} layout); method: {payload['method']}")
    print(f"tip force: fx = {fx:.4f} N, fy = {fy:.4f} N (|F| = {math.hypot(fx, fy):.4f} N, "
          f"{math.degrees(math.atan2(fy, fx)):.2f} deg)")
    if payload["moment"] is not None:
        print(f"tip moment: {payload['moment']:.4f} N m")
    x, y = payload["tip"]
    print(f"tip reached: x = {x:.6f} m, y = {y:.6f} m, angle = {payload['tip_angle_deg']:.3f} "
          f"deg; {1e3 * payload['tip_error_m']:.3g} mm from the target")
    per_mm = payload["force_change_per_mm_n"]
    print(f"conditioning: condition number {payload['condition_number']:.4g}; force change per "
          f"1 mm of position error {per_mm['largest']:.4g} N (along the tip tangent "
          f"{per_mm['tangent']:.4g} N, across it {per_mm['normal']:.4g} N)")
    if payload["marginal"]:
        print("warning: the equilibrium is MARGINAL (its least eigenvalue is zero within "
              "round-off: neither stable nor unstable shown)")
    elif not payload["stable"]:
        print("warning: the equilibrium is UNSTABLE")
    elif not payload["stable_under_dead_load"]:
        print("note: as a dead load this force would not hold the shape (unstable); it holds "
              "only with the tip held or pulled by a spring")
