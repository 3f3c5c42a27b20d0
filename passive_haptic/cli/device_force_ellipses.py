"""`passive-haptic fme --model NAME [--at X Y] [--velocity VX VY] --plot FILE.png`: the passive
FMEs of any shipped device at a handle position, all 2m reference forces
(`passive_haptic.output.figures.device_force_ellipses`)."""

from __future__ import annotations

import math

import numpy as np

from passive_haptic.errors import ScenarioError


def main_model(args, plot) -> int:
    """Prints the reference forces (and, with --velocity, each brake's allowed sign), draws."""
    if not all(math.isfinite(v) for v in args.at):
        raise ScenarioError("--at must be two finite numbers (m)")
    if args.velocity is not None and not all(math.isfinite(v) for v in args.velocity):
        raise ScenarioError("--velocity must be two finite numbers (m/s)")
    if args.dpi < 10 or args.dpi > 1000:
        raise ScenarioError(f"--dpi must be within 10..1000, got {args.dpi}")
    from passive_haptic.output.figures import compare as plots
    from passive_haptic.output.figures import device_force_ellipses

    if args.model not in device_force_ellipses.MODELS:
        raise ScenarioError(
            f"--model: unknown device '{args.model}' (known: {', '.join(device_force_ellipses.MODELS)})"
        )
    try:
        pose = device_force_ellipses.device_pose(args.model, args.at)
    except ValueError as err:
        raise ScenarioError(f"--at: {err}") from None
    if abs(np.linalg.det(pose.J)) < 1e-12:
        raise ScenarioError(f"--at {args.at[0]:g} {args.at[1]:g}: singular pose")
    print(
        f"{args.model}: handle at ({pose.handle_m[0]:g}, {pose.handle_m[1]:g}) m, "
        f"{len(pose.R)} brakes, C = {pose.C.tolist()}"
    )
    for i, r in enumerate(pose.R):
        print(f"  R{i + 1}± = ±({r[0]:+.4g}, {r[1]:+.4g}) N per N·m")
    if args.velocity is not None:
        rates = device_force_ellipses.shaft_rates(pose, args.velocity)
        print(
            "  shaft rates ("
            + ", ".join(f"{w:+.4g}" for w in rates)
            + ") rad/s: allowed "
            + ", ".join(f"R{i + 1}{'−' if w > 0 else '+' if w < 0 else '0'}" for i, w in enumerate(rates))
        )
    fig = device_force_ellipses.figure(pose, args.velocity)
    plots.save_figure(fig, plot, dpi=args.dpi)
    print(f"figure: {plot}")
    return 0
