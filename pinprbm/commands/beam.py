"""``pinprbm beam``: equilibrium of a cantilever PRBM under a dead tip force and moment."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from ._common import add_beam_arguments, beam_from_args, finite, print_json, stability_text

NAME = "beam"
HELP = "bend a cantilever PRBM (clamped at the origin along +x) by a tip force and moment"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    add_beam_arguments(parser)
    parser.add_argument(
        "--force", type=float, nargs=2, required=True, metavar=("FX", "FY"),
        help="tip force of fixed direction [N]",
    )
    parser.add_argument("--moment", type=float, default=0.0, help="tip moment about z [N m]")


def run(args: argparse.Namespace) -> int:
    """Solve and print the tip, the joint angles and the solver's figures."""
    from ..beams.cantilever import Cantilever
    from ..beams.shape_checks import shape_warnings

    force = finite("--force", args.force)
    moment = finite("--moment", [args.moment])[0]
    beam = beam_from_args(args)
    result = Cantilever(beam, args.segments, args.layout).solve(force, moment)
    eq = result.equilibrium
    payload = {
        "tip": result.tip.tolist(),
        "tip_angle_deg": math.degrees(result.tip_angle),
        "joint_angles_deg": np.degrees(result.joint_angles).tolist(),
        "iterations": eq.iterations,
        "residual": eq.residual,
        "stable": eq.stable,
        "marginal": eq.marginal,
        "min_eigenvalue": eq.min_eigenvalue,
        "free_motions": eq.free_motions,
        "ei": beam.ei,
        "load_index": math.hypot(*force) * beam.length**2 / beam.ei,
        "warnings": shape_warnings(beam.length, result.joint_angles, args.layout),
    }
    for warning in payload["warnings"]:
        print(f"pinprbm beam: warning: {warning}", file=sys.stderr)
    if args.json:
        print_json(payload)
        return 0
    print(f"beam: L = {beam.length:g} m, EI = {beam.ei:.4g} N m^2, {args.segments} pieces "
          f"({args.layout} layout), load index F L^2/EI = {payload['load_index']:.3g}")
    print(f"tip: x = {result.tip[0]:.6f} m, y = {result.tip[1]:.6f} m, "
          f"angle = {payload['tip_angle_deg']:.3f} deg")
    print("joint angles [deg]: " + " ".join(f"{a:.3f}" for a in payload["joint_angles_deg"]))
    print(f"{stability_text(eq)}, {eq.iterations} iterations, residual {eq.residual:.2e} N m")
    return 0
