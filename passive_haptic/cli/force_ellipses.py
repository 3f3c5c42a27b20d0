"""`passive-haptic fme --theta1-deg A --theta2-deg B [--coupling identity|tendon]
[--velocity VX VY] --plot FILE.png`: the paper's Fig. 2 (and Fig. 3 with a velocity).

`passive-haptic fme --model NAME [--at X Y] [--velocity VX VY] --plot FILE.png`: the passive
FMEs and all 2m reference forces of any shipped device (`coupled_tendon_arm`, `five_bar`,
`five_bar_pter`) with the handle at (X, Y) (`passive_haptic.cli.device_force_ellipses`).

Prints the reference forces R1±, R2± and, with --velocity, the available passive FME and the
region of each sample desired force (as `passive_haptic.control.force_approximation.approximate_two` computes it).
"""

from __future__ import annotations

import math
import pathlib

import numpy as np

from passive_haptic.errors import ScenarioError
from passive_haptic.output.files import check_target


def add_parser(sub) -> None:
    p = sub.add_parser(
        "fme",
        help="draw the passive FMEs at a pose (paper Figs. 2-3)",
        description="Draws the passive FMEs at a pose (Fig. 2) and, with "
        "--velocity, the force approximation of Fig. 3.",
    )
    p.add_argument("--theta1-deg", type=float, help="joint 1 angle, degrees (without --model)")
    p.add_argument(
        "--theta2-deg", type=float, help="joint 2 angle relative to link 1, degrees (without --model)"
    )
    p.add_argument(
        "--model",
        metavar="NAME",
        help="a shipped device (coupled_tendon_arm, five_bar, five_bar_pter): its "
        "passive FMEs and all 2m reference forces at the handle position --at",
    )
    p.add_argument(
        "--at",
        type=float,
        nargs=2,
        metavar=("X", "Y"),
        default=(0.1, 0.225),
        help="handle position with --model, m (default 0.1 0.225)",
    )
    p.add_argument(
        "--coupling",
        choices=("identity", "tendon"),
        default="identity",
        help="identity: brakes on the joints, l1 = l2 (the paper's figures); "
        "tendon: the device's coupled tendon drive (default model geometry)",
    )
    p.add_argument(
        "--velocity",
        type=float,
        nargs=2,
        metavar=("VX", "VY"),
        help="handle velocity in m/s: draws Fig. 3 (available FME, sample forces)",
    )
    p.add_argument("--plot", required=True, metavar="FILE.png", help="the figure")
    p.add_argument("--dpi", type=int, default=100, help="figure resolution (default 100)")
    p.set_defaults(func=main)


def main(args) -> int:
    plot = pathlib.Path(args.plot)
    check_target(plot, suffix=".png", option="--plot")
    if args.model is not None:
        from passive_haptic.cli.device_force_ellipses import main_model  # matplotlib only when it runs

        return main_model(args, plot)
    for name in ("theta1_deg", "theta2_deg"):
        if getattr(args, name) is None:
            raise ScenarioError(f"--{name.replace('_', '-')} is required (or give --model NAME)")
    for name in ("theta1_deg", "theta2_deg"):
        if not math.isfinite(getattr(args, name)):
            raise ScenarioError(f"--{name.replace('_', '-')} must be a finite number")
    if args.velocity is not None and not all(math.isfinite(v) for v in args.velocity):
        raise ScenarioError("--velocity must be two finite numbers (m/s)")
    if args.dpi < 10 or args.dpi > 1000:
        raise ScenarioError(f"--dpi must be within 10..1000, got {args.dpi}")
    from passive_haptic.control import force_approximation
    from passive_haptic.output.figures import (
        paper_force_ellipses as fme_plot,
    )  # matplotlib only when the command runs
    from passive_haptic.output.figures import compare as plots  # matplotlib only when the command runs

    case = fme_plot.make_case(args.theta1_deg, args.theta2_deg, args.coupling)
    if abs(np.linalg.det(case.G)) < 1e-12:
        raise ScenarioError(
            f"θ = ({args.theta1_deg:g}°, {args.theta2_deg:g}°) is singular "
            "(the arm is stretched or folded): no reference forces exist"
        )
    if args.velocity is not None and not any(args.velocity):
        raise ScenarioError(
            "--velocity 0 0: the handle must move for Fig. 3 (both brakes would be in stick mode)"
        )
    fig, samples = fme_plot.figure(case, args.velocity)
    print(
        f"θ = ({args.theta1_deg:g}°, {args.theta2_deg:g}°), {args.coupling} coupling, "
        f"l1 = {case.link1_m:g} m, l2 = {case.link2_m:g} m"
    )
    for name, r in force_approximation.reference_forces_two(case.G).items():
        r = np.where(np.abs(r) < 1e-12 * np.abs(r).max(), 0.0, r)  # print 0, not 7e-16
        print(f"  {name} = ({r[0]:+.4g}, {r[1]:+.4g}) N per N·m")
    if args.velocity is not None:
        rates = fme_plot.shaft_rates(case, args.velocity)
        print(
            f"  shaft rates ({rates[0]:+.4g}, {rates[1]:+.4g}) rad/s: passive FME "
            f"{fme_plot.available_quadrant(rates) + 1} available"
        )
        for s in samples:
            print(
                f"  {s.label} = ({s.desired_N[0]:+.4g}, {s.desired_N[1]:+.4g}) N: {s.region_name}"
                + (
                    f", Fc = ({s.control_N[0]:+.4g}, {s.control_N[1]:+.4g}) N"
                    if s.region == force_approximation.REGION_II
                    else ""
                )
            )
    plots.save_figure(fig, plot, dpi=args.dpi)
    print(f"figure: {plot}")
    return 0
