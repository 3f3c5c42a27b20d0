"""`passive-haptic reproduce [--out docs/reproduction] [--claims 3,4]`: the paper, claim by claim.

Runs every claim of `passive_haptic.studies.reproduction.claims` and its sensitivity studies, then writes
`<out>.md` (the report) and `<out>/*.png` (its figures). Nothing is written under the final
names until everything has run: the figures go to a temporary folder next to `<out>` that then
replaces it, and the report is written atomically. Progress goes to stderr; the report itself
holds no timings, so regenerating it on an unchanged tree gives the same text.
"""

from __future__ import annotations

import contextlib
import os
import pathlib
import shutil
import sys
import tempfile
import time

from passive_haptic import __version__

from passive_haptic.control import fme

from passive_haptic.analysis import metrics
from passive_haptic.studies.reproduction import claims as rp
from passive_haptic.errors import ScenarioError
from passive_haptic.output.files import atomic_path


def _parse_claims(text: str | None) -> list[int]:
    every = [c.__name__ for c in rp.CLAIMS]
    if not text:
        return list(range(1, len(every) + 1))
    try:
        numbers = sorted({int(part) for part in text.split(",") if part.strip()})
    except ValueError:
        raise ScenarioError(f"--claims: expected claim numbers like 3,4, got '{text}'") from None
    bad = [n for n in numbers if not 1 <= n <= len(every)]
    if bad or not numbers:
        raise ScenarioError(f"--claims: claims are numbered 1..{len(every)}, got '{text}'")
    return numbers


def main(args) -> int:
    out = pathlib.Path(args.out)
    report_path = out.with_suffix(".md") if out.suffix != ".md" else out
    fig_dir = report_path.with_suffix("")
    parent = report_path.parent if str(report_path.parent) else pathlib.Path(".")
    if not parent.is_dir():
        raise ScenarioError(f"--out: folder {parent} does not exist")
    numbers = _parse_claims(args.claims)
    started = time.perf_counter()

    def progress(message: str) -> None:
        print(f"[{time.perf_counter() - started:6.1f} s] {message}", file=sys.stderr, flush=True)

    ctx = rp.Context(progress=None)
    partial = len(numbers) < len(rp.CLAIMS)
    try:
        results, studies = _run(ctx, numbers, partial, progress)
    except KeyboardInterrupt:
        progress(f"interrupted: nothing written ({report_path} and {fig_dir}/ unchanged)")
        raise
    tmp_dir = pathlib.Path(tempfile.mkdtemp(prefix=f".{fig_dir.name}.", dir=parent))
    try:
        progress("figures")
        draw_all(ctx, results, studies, tmp_dir, progress)
        progress(f"report ({ctx.run_count} runs, {ctx.sim_time_s:.0f} s simulated)")
        text = render(results, studies, fig_dir.name, partial=partial,
                      run_count=ctx.run_count, sim_time_s=ctx.sim_time_s)
        _replace_dir(tmp_dir, fig_dir)
        with atomic_path(report_path) as tmp:
            tmp.write_text(text, encoding="utf-8")
    finally:
        if tmp_dir.exists():
            shutil.rmtree(tmp_dir, ignore_errors=True)
    counts = {v: sum(r.verdict == v for r in results)
              for v in (rp.REPRODUCED, rp.PARTLY, rp.NOT_REPRODUCED)}
    progress(f"wrote {report_path} and {fig_dir}/: " +
             ", ".join(f"{n} {v}" for v, n in counts.items()))
    return 0


def _run(ctx, numbers, partial, progress):
    """Runs the claims (and, for a full report, the sensitivity studies)."""
    results = []
    for i, number in enumerate(numbers):
        progress(f"claim {number} ({i + 1}/{len(numbers)}), {ctx.run_count} runs so far")
        results.append(rp.CLAIMS[number - 1](ctx))
    if partial:
        return results, None
    progress("sensitivity studies")
    studies = {
        "update_rate": rp.update_rate_study(ctx),
        "brake_tau": rp.brake_time_constant_study(ctx),
        "contact_speed": rp.contact_speed_study(ctx),
        "K": rp.indirect_gain_study(ctx),
        "velocity_noise": rp.velocity_noise_study(ctx),
        "ft_noise": rp.ft_noise_study(ctx),
        "alpha_readings": rp.alpha_readings_study(ctx),
        "defaults": rp.default_findings(ctx),
        "unstick": rp.unstick_study(ctx),
        "direct_reading": rp.direct_reading_study(ctx),
        "seed_dependence": rp.seed_dependence(ctx),
        "velocity_error": rp.normal_velocity_estimate_error(
            ctx.result("plain_wall_50hz", "direct", rp.QUIET_FT)),
    }
    return results, studies


def _replace_dir(new: pathlib.Path, target: pathlib.Path) -> None:
    """Puts folder `new` at `target`, replacing what was there (the old one removed after)."""
    old = None
    if target.exists():
        old = target.with_name(f".{target.name}.old.{os.getpid()}")
        os.replace(target, old)
    os.replace(new, target)
    if old is not None:
        with contextlib.suppress(OSError):
            shutil.rmtree(old)


# --------------------------------------------------------------------------------------------
# The report


def _md_escape(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def render(results, studies, fig_folder: str, partial: bool = False, run_count: int = 0,
           sim_time_s: float = 0.0) -> str:
    """The markdown report."""
    lines = [
        "# Reproduction of the paper, claim by claim",
        "",
        "Generated by `passive-haptic reproduce --out docs/reproduction` "
        f"(passive_haptic {__version__}); **do not edit by hand**: change the code or the "
        "scenarios and regenerate. The paper: \"Passivity Control of a Passive Haptic Device "
        "based on Passive FME Analysis\" (ICCAS 2003). Each claim is a function in "
        "`passive_haptic/reproduce.py` that runs what it needs and states its criterion in code; "
        "the tests in `tests/test_claims.py` assert the reproduced ones from fresh short runs.",
        "",
    ]
    if partial:
        lines += ["**Partial report: only the claims named with `--claims` were run, and no "
                  "sensitivity study.**", ""]
    seeds = ", ".join(str(x) for x in rp.SEEDS)
    lines += [
        f"This report took {run_count} simulation runs ({sim_time_s:.0f} s of simulated time).",
        "",
        "## How to read it",
        "",
        "- Verdicts: **reproduced** (holds at the defaults and over the stated robustness range), "
        "**partly** (some of it holds, or only under a stated reading or parameter), "
        "**not reproduced** (the measurement contradicts it). A claim that does not reproduce "
        "is a result: the explanation says where the difference comes from.",
        f"- Noise seeds: every check a verdict of claims 2–4 and 6–12 rests on is "
        f"repeated for the {len(rp.SEEDS)} noise seeds {seeds} (the scenario's top-level "
        "`seed`, which draws the F/T and velocity noise) and reported as \"holds for k of N "
        "seeds\". **A check counts toward a verdict only if it holds for all N seeds**: one "
        "that holds for some seeds only is reported, but counts as not holding, so "
        "*reproduced* and *partly* rest only on what holds across seeds. Tables show the "
        "figures of seed 0 and, in their last column, k of N; \"(identical runs)\" marks "
        "checks whose runs were the same for every seed (all recorded signals but the sensor "
        "readings compared), i.e. the noise never reached them. Claim 1 (the FME geometry) and "
        "claim 5 (no-control runs; the nominal one is the same for every seed, see below) are "
        "not repeated, nor are the sensitivity studies and the open-question tables (seed 0).",
        "- Defaults (SPEC §5 readings) unless a row says otherwise: brake response 20 ms read as "
        "a 10–90% rise time (τ = 9.1 ms); α rate limit 0.01 per 1 ms control tick, symmetric, "
        "and Eq. 24's / Eq. 14's \"else 1\" through the rate limit (`alpha_rate_limit_period = "
        "control_tick`, `alpha_rate_limit_mode = symmetric`, `alpha_reset = rate_limited`); "
        "direct's Eq. 14 applied unless moving inward (`direct_reading = ours`); indirect "
        "K = 1 W·J; F/T noise 0.05 N (std per axis); velocity noise 0; stick threshold "
        "0.05 rad/s. Every other reading is measured below.",
        f"- Contacts are entries into the wall with a {metrics.CONTACT_HYSTERESIS_M * 1e6:.0f} µm "
        "hysteresis band; \"brake 2 stuck\" is the share of in-contact time with "
        "|θ̇B2| ≤ the stick threshold while its torque exceeds "
        f"{metrics.STUCK_TORQUE_N_M:g} N·m; passivity is the common observer of SPEC §5 "
        "(≥ 0 passive), computed alike for every controller.",
        "- Nothing was tuned to favour a controller: every scenario is a shipped file "
        "(`scenarios/`) with the overrides written in each table.",
        "",
    ]
    if studies is not None:
        lines += ["### Which runs the noise reaches", "",
                  f"Distinct runs over the {len(rp.SEEDS)} seeds (1 = the same run for every "
                  "seed, sensor readings aside). Every controller's passive constraint reads the "
                  "signs of the F/T reading (stick mode); direct's α also reads its magnitude "
                  "(claim 11).",
                  "", rp._table(["scenario", "controller", "variant", "distinct runs"],
                                studies["seed_dependence"]), ""]
    lines += [
        "### Robustness range",
        "",
        "A claim about the plain-wall run counts as reproduced only if it holds at both ends of "
        "each of these, varied one at a time from the nominal `plain_wall_50hz` scenario (runs "
        f"long enough to cover {rp.PATH_LENGTH_M * 1e3:.0f} mm of wall):",
        "",
        "| parameter | nominal | low end | high end |",
        "|---|---|---|---|",
    ]
    for key, (lo, hi) in rp.ROBUSTNESS_RANGE.items():
        unit = rp.ROBUSTNESS_UNITS[key]
        lines.append(f"| {key} | {rp.NOMINAL[key]:g} {unit} | {lo:g} {unit} | {hi:g} {unit} |")
    lines += [
        "",
        "The wall turns about the surface point under the handle's start, and the slide "
        "direction turns with it. Beyond the range, ±3° rows are shown for information: at "
        "−2.5° and beyond the wall normal lines up with R2− at the start (γ = 0) and the "
        "uncontrolled handle jams there.",
        "",
        "## Summary",
        "",
        "| # | paper | claim (in short) | setup | measured | verdict | why |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in results:
        measured = "; ".join(f"{k}: {v}" for k, v in r.figures.items())
        lines.append(f"| [{r.number}](#claim-{r.number}) | {r.section} | {_md_escape(r.paper)} | "
                     f"{_md_escape(r.setup)} | {_md_escape(measured)} | **{r.verdict}** | "
                     f"{_md_escape(r.explanation)} |")
    lines.append("")
    for r in results:
        lines += [f"## Claim {r.number}", "", f"<a id=\"claim-{r.number}\"></a>", "",
                  f"**Paper ({r.section}):** {r.paper}", "",
                  f"**Setup:** {r.setup}", "",
                  f"**Verdict: {r.verdict}.** {r.explanation}", ""]
        if r.details:
            lines += [r.details, ""]
        for image in r.images:
            lines += [f"![{image}]({fig_folder}/{image})", ""]
    if studies is not None:
        lines += _studies_section(studies, fig_folder)
    return "\n".join(lines).rstrip() + "\n"


def _jam_sentence(studies) -> str:
    s = studies["velocity_noise"]["summary"]
    jam = [v for v in rp.VELOCITY_NOISES if s[v]["indirect"]["travel_ratio"] < rp.MIN_TRAVEL_RATIO]
    if not jam:
        return "Velocity noise up to the largest level tried does not change that (claim 12)."
    below = [v for v in rp.VELOCITY_NOISES if v < jam[0]]
    return (f"Velocity noise up to {below[-1]:g} rad/s does not change that; from {jam[0]:g} "
            "rad/s the handle jams (claim 12).")


def _studies_section(studies, fig_folder: str) -> list[str]:
    t = rp._table
    lines = ["## Sensitivity studies", ""]
    ur = studies["update_rate"]["summary"]
    lines += ["### Virtual-environment update rate", "",
              "`plain_wall_50hz` with `wall.update_rate_hz` = 20, 50, 100, 1000 (defaults "
              "otherwise).", ""]
    rows = []
    for rate in rp.UPDATE_RATES_HZ:
        for c in ("none",) + rp.PROPOSED:
            s = ur[rate][c]
            rows.append([rate, c, s["contact_count"], s["stick2"], s["passivity_min_J"],
                         s["steady_penetration_m"] * 1e3, rp.is_smooth(s)])
    rates = studies["brake_tau"]["rates"]
    c_lo, c_hi = (ur[r]["none"]["contact_count"] for r in (rp.UPDATE_RATES_HZ[0],
                                                            rp.UPDATE_RATES_HZ[-1]))
    trend = "more" if c_hi > c_lo else ("fewer" if c_hi < c_lo else "as many")
    lines += [f"Without control a faster VE gives {trend} contacts ({c_lo} at "
              f"{rp.UPDATE_RATES_HZ[0]} Hz, {c_hi} at {rp.UPDATE_RATES_HZ[-1]} Hz): the chatter "
              "comes from force approximation and brake 2 sticking (claim 3), which a faster "
              "update does not remove; what the faster update does reduce is the observer's "
              "deficit and the first-contact penetration.", ""]
    lines += [t(["VE rate [Hz]", "controller", "contacts", "brake 2 stuck", "passivity min [J]",
                 "steady penetration [mm]", "smooth"], rows), "",
              "First-contact penetration (no control; the proposed controllers use α = 1 until "
              "then), averaged over the VE sampling phase as in claim 5: " +
              ", ".join(f"{r} Hz {1e3 * p:.2f} mm" for r, p in rates.items()) + ".", "",
              f"![update_rate.png]({fig_folder}/update_rate.png)", ""]
    lines += ["### Brake response: time constant 5–40 ms, and the three readings of \"20 ms\"",
              "", "See [claim 5](#claim-5) for the tables.", "",
              f"![brake_time_constant.png]({fig_folder}/brake_time_constant.png)", ""]
    K = studies["K"]
    lines += ["### Indirect gain K", "",
              "`plain_wall_50hz`, indirect, `controller.K` swept (the paper gives no value), "
              "with Eq. 24's \"else 1\" rate-limited (default) and immediate.", ""]
    rows = []
    for reset, series in K.items():
        for k, s in zip(rp.K_VALUES, series):
            rows.append([reset, f"{k:g}", s["contact_count"], s["stick2"], s["passivity_min_J"],
                         s["passivity_final_J"], s["alpha_mean"], rp.is_smooth(s)])
    lines += [t(["alpha_reset", "K [W·J]", "contacts", "brake 2 stuck", "passivity min [J]",
                 "passivity final [J]", "α mean", "smooth"], rows), "",
              f"![indirect_gain.png]({fig_folder}/indirect_gain.png)", ""]
    lines += ["### Velocity noise", "", "See [claim 12](#claim-12) for the table.", "",
              f"![velocity_noise.png]({fig_folder}/velocity_noise.png)", ""]
    ft = studies["ft_noise"]["summary"]
    lines += ["### F/T sensor noise", "",
              "`plain_wall_50hz`, `device.ft_noise_N` swept (std per axis).", ""]
    rows = [[f"{v:g}", c, ft[v][c]["contact_count"], ft[v][c]["stick2"],
             ft[v][c]["passivity_min_J"], rp.is_smooth(ft[v][c])]
            for v in rp.FT_NOISES for c in rp.PROPOSED]
    lines += [t(["F/T noise [N]", "controller", "contacts", "brake 2 stuck", "passivity min [J]",
                 "smooth"], rows), "", f"![ft_noise.png]({fig_folder}/ft_noise.png)", ""]
    lines += ["## Open questions of SPEC §5, answered by measurement", "",
              "### The α rate-limit readings", "",
              "\"The maximum difference of α within the control period of brake is 0.01\": per "
              "1 ms control tick or per brake response time (`alpha_rate_limit_period`), "
              "symmetric or on increases only (`alpha_rate_limit_mode`), and whether the "
              "\"else 1\" branch goes through the limit (`alpha_reset`). All eight readings, "
              "both controllers, both VE rates (defaults otherwise):", ""]
    lines += [t(["period", "mode", "else-1 reset", "VE", "controller", "contacts",
                 "brake 2 stuck", "passivity min [J]", "passivity final [J]", "smooth"],
                studies["alpha_readings"]), ""]
    lines += [
        "### Indirect at v = 0", "",
        "In pure stick the estimated velocity is (up to encoder quantization) zero, so "
        "v·fc1 = 0 and Eq. 24 gives α = 1: the brake is commanded to the full (saturated) "
        "torque and stays stuck. Nothing in the law unsticks it. How brake 2 does unstick, "
        "counted over its stuck-to-slip transitions in the `plain_wall_50hz` runs:", "",
        t(["controller", "transitions", "with the command at 0", "after the handle left the "
           "wall (held Fd = 0)"],
          [[c, u["count"], u["released"], u["outside"]] for c, u in studies["unstick"].items()]),
        "",
        "With brake 2 stuck the handle moves off the wall at γ; the next VE sample (δ = 0) "
        "sets the command to 0 and the brake slips once its lagged torque has decayed: the "
        "uncontrolled run's mechanism, which is why indirect chatters like no control "
        f"(claims 3, 4). {_jam_sentence(studies)}", "",
        "### Direct: `ours` vs `literal`", "",
        "The literal reading applies Eq. 14 only when Fd·v > 0 (α = 1 otherwise, Fd·v = 0 "
        "included); ours also while stuck or moving inward slower than "
        "`inward_threshold_m_per_s` (2 mm/s by default). `plain_wall_50hz`, direct:", "",
        t(["direct_reading", "variant", "contacts", "brake 2 stuck", "passivity min [J]",
           "median α in contact", "smooth"], studies["direct_reading"]), "",
        "With the literal reading a stuck brake 2 sees v ≈ 0, so Fd·v ≤ 0 and α = 1: the "
        "brake stays saturated until the handle has left the wall, as without control.", "",
        "## Defaults worth a second look (measured both ways; no default was changed)", "",
        "`plain_wall_50hz`, one key changed per row (first value: the shipped default). "
        "The lead decides; what the rows show: the direct controller's outcome hinges on the "
        "F/T noise and on our reading's `inward_threshold_m_per_s`, whose 2 mm/s default is "
        "of the order of the velocity estimate's own error along the normal (std "
        f"{1e3 * studies['velocity_error']['std_m_per_s']:.2f} mm/s, 99th percentile "
        f"{1e3 * studies['velocity_error']['p99_m_per_s']:.2f} mm/s in the noiseless direct "
        "run's steady contact, from encoder quantization and the filter); the hand impedance "
        "changes every controller's first-contact "
        "penetration and contact count; \"brake 2 stuck\" is measured with the stick "
        "threshold, so it moves with it (brake 2's slow slip along the start of the path is "
        "below 0.05 rad/s).", ""]
    lines += [t(["key", "value", "controller", "contacts", "brake 2 stuck", "passivity min [J]",
                 "first-contact penetration [mm]"], studies["defaults"]), ""]
    return lines


# --------------------------------------------------------------------------------------------
# Figures (matplotlib, headless)


def draw_all(ctx, results, studies, folder: pathlib.Path, progress=None) -> list[str]:
    """Draws every figure the claims and studies refer to into `folder`; returns the names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    wanted = {image for r in results for image in r.images}
    if studies is not None:
        wanted |= {"update_rate.png", "brake_time_constant.png", "indirect_gain.png",
                   "velocity_noise.png", "ft_noise.png"}
    drawers = {
        "fig3_fme.png": _fig3, "pullout.png": _pullout, "plain_wall_paths.png": _paths,
        "plain_wall_signals.png": _signals, "ft_noise.png": _ft_noise,
        "brake_time_constant.png": _brake_tau, "contact_speed.png": _contact_speed,
        "approximation_angle.png": _gamma, "tangential_force.png": _tangential,
        "passivity.png": _passivity, "update_rate.png": _update_rate,
        "indirect_gain.png": _gain, "velocity_noise.png": _velocity_noise,
        "seed_drift.png": _seed_drift,
    }
    written = []
    for name in sorted(wanted):
        if progress is not None:
            progress(f"figure {name}")
        fig = drawers[name](ctx, studies, plt)
        try:
            fig.savefig(folder / name, dpi=90)
        finally:
            plt.close(fig)
        written.append(name)
    return written


def _fig3(ctx, studies, plt):
    import numpy as np

    d = rp.fig3_classification(360)
    G, v = d["G"], d["v"]
    fig, ax = plt.subplots(figsize=(6, 6))
    colors = {fme.REGION_I: "tab:green", fme.REGION_II: "tab:orange",
              fme.REGION_ACTIVE: "tab:red"}
    labels = {fme.REGION_I: "region I: exact", fme.REGION_II: "region II: approximated",
              fme.REGION_ACTIVE: "active: Fc = 0"}
    seen = set()
    scale = np.linalg.norm(np.linalg.inv(G).T, axis=0).max()
    for a in np.linspace(0, 2 * np.pi, 360, endpoint=False):
        Fd = np.array([np.cos(a), np.sin(a)]) * scale
        region, Fc, _ = fme.approximate(Fd, G, d["shaft_rate"], np.zeros(2), 1e-9)
        lab = labels[region] if region not in seen else None
        seen.add(region)
        ax.plot([0, Fd[0]], [0, Fd[1]], color=colors[region], lw=0.6, alpha=0.5, label=lab)
    t = np.linspace(0, 2 * np.pi, 200)
    ell = np.linalg.inv(G.T) @ np.vstack([np.cos(t), np.sin(t)])
    ax.plot(ell[0], ell[1], "k-", lw=1, label="FME ‖Gᵀ F‖ = 1")
    for name, r in fme.reference_forces(G).items():
        ax.annotate("", xy=r, xytext=(0, 0), arrowprops=dict(arrowstyle="->", lw=1.6))
        ax.text(*(r * 1.08), name, ha="center", va="center")
    vv = v / np.linalg.norm(v) * scale * 0.6
    ax.annotate("", xy=vv, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="blue", lw=2))
    ax.text(vv[0] + 0.05 * scale, vv[1], "v", color="blue")
    ax.set_aspect("equal")
    ax.set_title("Fig. 3 configuration (θ = 45°, 90°; l1 = l2; C = I), v along −y:\n"
                 "class of each desired-force direction under the per-brake passive constraint",
                 fontsize=9)
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(True, lw=0.3)
    return fig


def _pullout(ctx, studies, plt):
    import numpy as np

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for name, ax in zip(("pullout_50hz", "pullout_20hz"), axes):
        for c in rp.CONTROLLERS:
            r = ctx.result(name, c, {"operator.withdraw_speed_m_per_s": 0.05})
            rec, sc = r.recording, r.scenario
            t = rec["t_s"]
            n = np.asarray(sc.wall.normal)
            t0 = sc.operator.press_duration_s
            sel = (t > t0 - 0.05) & (t < t0 + 0.3)
            dashed = c == "indirect"
            ax.plot(t[sel], (rec["hand_force_N"] @ n)[sel], label=c, lw=2.5 if dashed else 1.2,
                    ls="--" if dashed else "-", zorder=2 if dashed else 3)
        ax.axvline(sc.operator.press_duration_s, color="0.5", ls=":")
        ax.set_title(f"{name}, withdraw 0.05 m/s (indirect dashed: it coincides with none)",
                     fontsize=9)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("hand force along the outward normal Fh·n [N]")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _paths(ctx, studies, plt):
    fig, ax = plt.subplots(figsize=(9, 4))
    runs = (("none", {}, "none"), ("direct", {}, "direct"), ("indirect", {}, "indirect"),
            ("direct", {"device.ft_noise_N": 0.0}, "direct, F/T noise 0"))
    for c, over, label in runs:
        r = ctx.result("plain_wall_50hz", c, over)
        pos = r.recording["handle_pos_m"]
        ax.plot(pos[:, 0], pos[:, 1] * 1e3, lw=0.9,
                label=f"{label} ({r.metrics['contact_count']} contacts)")
    ax.axhline(225.0, color="k", lw=2, label="wall surface")
    ax.set_ylim(218, 228)
    ax.invert_yaxis()
    ax.set_xlabel("handle x [m]")
    ax.set_ylabel("handle y [mm] (wall at 225, inside below the line)")
    ax.set_title("plain_wall_50hz: handle paths (y axis inverted: the wall is at the bottom)",
                 fontsize=9)
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    return fig


def _signals(ctx, studies, plt):
    from passive_haptic.output.figures import compare as plots

    results = {"none": ctx.result("plain_wall_50hz", "none"),
               "direct": ctx.result("plain_wall_50hz", "direct"),
               "indirect": ctx.result("plain_wall_50hz", "indirect"),
               "direct, F/T noise 0": ctx.result("plain_wall_50hz", "direct",
                                                 {"device.ft_noise_N": 0.0})}
    return plots.compare_figure(results, title="plain_wall_50hz (the paper's Fig. 8 layout)")


def _series(ax, x, ys: dict, xlabel, ylabel, logx=False):
    for label, y in ys.items():
        ax.plot(x, y, "o-", label=label, ms=4)
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)


def _ft_noise(ctx, studies, plt):
    s = rp.ft_noise_study(ctx)["summary"]
    x = [max(v, 1e-3) for v in rp.FT_NOISES]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    _series(axes[0], x, {c: [s[v][c]["contact_count"] for v in rp.FT_NOISES] for c in rp.PROPOSED},
            "F/T noise std [N] (0 drawn at 1e-3)", "contacts", logx=True)
    _series(axes[1], x, {c: [s[v][c]["stick2"] for v in rp.FT_NOISES] for c in rp.PROPOSED},
            "F/T noise std [N] (0 drawn at 1e-3)", "brake 2 stuck (share of contact)", logx=True)
    fig.suptitle("plain_wall_50hz: F/T sensor noise", fontsize=10)
    fig.tight_layout()
    return fig


def _brake_tau(ctx, studies, plt):
    tc = rp.brake_time_constant_study(ctx)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    taus = [t * 1e3 for t in rp.TIME_CONSTANTS_S]
    for (rate, tmax), pens in tc["curves"].items():
        ax.plot(taus, [p * 1e3 for p in pens], "o-", label=f"{rate} Hz VE, brake {tmax:g} N·m")
    for i, (reading, tau, pen) in enumerate(tc["readings"]):
        ax.plot(tau * 1e3, pen * 1e3, "k*", ms=10)
        ax.annotate(reading, (tau * 1e3, pen * 1e3), textcoords="offset points",
                    xytext=(4, 8 + 12 * i), fontsize=7)
    ax.set_xlabel("brake lag time constant τ [ms]")
    ax.set_ylabel("first-contact penetration [mm]")
    ax.set_title("First-contact penetration vs τ (no control, phase-averaged);\n"
                 "★ = the three readings of \"20 ms\" (50 Hz, 1 N·m)", fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _contact_speed(ctx, studies, plt):
    sp = rp.contact_speed_study(ctx)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(sp["speed_m_per_s"], [p * 1e3 for p in sp["penetration_m"]], "o-")
    for b, v, p in zip(sp["damping"], sp["speed_m_per_s"], sp["penetration_m"]):
        ax.annotate(f"B = {b:g}", (v, p * 1e3), textcoords="offset points", xytext=(4, -10),
                    fontsize=7)
    ax.set_xlabel("contact speed [m/s]")
    ax.set_ylabel("first-contact penetration [mm]")
    ax.set_title("First-contact penetration vs contact speed (no control, 50 Hz VE)", fontsize=9)
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    return fig


def _gamma(ctx, studies, plt):
    fig, ax = plt.subplots(figsize=(7, 4))
    for label, over in rp.robustness_variants():
        if label != "nominal" and "rotation" not in label:
            continue
        x, g = rp.gamma_deg(ctx.result("plain_wall_50hz", "none", over))
        ax.plot(x, g, ".", ms=1.5, label=label)
    ax.plot(rp.GAMMA_POINTS_X_M, rp.GAMMA_PAPER_DEG, "k*", ms=12, label="paper: 3°, 33°")
    ax.set_xlabel("handle x [m]")
    ax.set_ylabel("approximation angle γ [°]")
    ax.set_title("γ along the wall (no control, in-contact ticks)", fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8, markerscale=6)
    fig.tight_layout()
    return fig


def _tangential(ctx, studies, plt):
    fig, ax = plt.subplots(figsize=(7, 4))
    edges = rp.GAMMA_BIN_EDGES_DEG
    mids = [(a + b) / 2 for a, b in zip(edges[:-1], edges[1:])]
    for c, over, label in (("none", {}, "none"), ("direct", {}, "direct"),
                           ("indirect", {}, "indirect"),
                           ("direct", {"device.ft_noise_N": 0.0}, "direct, F/T noise 0")):
        s = ctx.summary("plain_wall_50hz", c, over)
        line, = ax.plot(mids, s["tangential_force_by_gamma_N"], "o-", label=label)
        ax.plot(mids, s["push_tan_gamma_by_gamma_N"], "x--", color=line.get_color(), lw=0.8,
                label=f"{label}: normal push × tan γ")
    ax.set_xlabel("approximation angle γ (bin centre) [°]")
    ax.set_ylabel("mean tangential hand force [N]")
    ax.set_title("Retarding force felt along the wall vs γ (plain_wall_50hz, steady contact)",
                 fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _passivity(ctx, studies, plt):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for name, ax in zip(("plain_wall_50hz", "plain_wall_20hz"), axes):
        for c, over, label in (("none", {}, "none"), ("direct", {}, "direct"),
                               ("indirect", {}, "indirect"),
                               ("direct", {"device.ft_noise_N": 0.0}, "direct, F/T noise 0")):
            rec = ctx.result(name, c, over).recording
            ax.plot(rec["t_s"], rec["passivity_J"], lw=1, label=label)
        ax.axhline(0, color="0.5", ls=":")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("t [s]")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("passivity observer W [J] (≥ 0 passive)")
    fig.tight_layout()
    return fig


def _update_rate(ctx, studies, plt):
    ur = rp.update_rate_study(ctx)["summary"]
    rates = list(rp.UPDATE_RATES_HZ)
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    cs = ("none",) + rp.PROPOSED
    _series(axes[0], rates, {c: [ur[r][c]["contact_count"] for r in rates] for c in cs},
            "VE update rate [Hz]", "contacts", logx=True)
    _series(axes[1], rates, {c: [ur[r][c]["passivity_min_J"] for r in rates] for c in cs},
            "VE update rate [Hz]", "passivity min [J]", logx=True)
    phase_avg = rp.brake_time_constant_study(ctx)["rates"]
    _series(axes[2], rates, {"none (phase-averaged)": [1e3 * phase_avg[r] for r in rates]},
            "VE update rate [Hz]", "first-contact penetration [mm]", logx=True)
    fig.suptitle("plain_wall_50hz with the VE update rate varied", fontsize=10)
    fig.tight_layout()
    return fig


def _gain(ctx, studies, plt):
    K = rp.indirect_gain_study(ctx)
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for key, ax, label in (("contact_count", axes[0], "contacts"),
                           ("passivity_min_J", axes[1], "passivity min [J]"),
                           ("alpha_mean", axes[2], "α mean (Fd ≠ 0)")):
        _series(ax, list(rp.K_VALUES), {f"alpha_reset = {reset}": [s[key] for s in series]
                                        for reset, series in K.items()},
                "indirect gain K [W·J]", label, logx=True)
    fig.suptitle("plain_wall_50hz, indirect: the gain K", fontsize=10)
    fig.tight_layout()
    return fig


def _velocity_noise(ctx, studies, plt):
    s = rp.velocity_noise_study(ctx)["summary"]
    x = [max(v, 1e-3) for v in rp.VELOCITY_NOISES]
    cs = ("none",) + rp.PROPOSED
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    _series(axes[0], x, {c: [s[v][c]["contact_count"] for v in rp.VELOCITY_NOISES] for c in cs},
            "velocity noise std [rad/s] (0 drawn at 1e-3)", "contacts", logx=True)
    _series(axes[1], x, {c: [s[v][c]["travel_ratio"] for v in rp.VELOCITY_NOISES] for c in cs},
            "velocity noise std [rad/s] (0 drawn at 1e-3)", "travel / hand travel", logx=True)
    _series(axes[2], x, {c: [s[v][c]["passivity_min_J"] for v in rp.VELOCITY_NOISES]
                         for c in cs},
            "velocity noise std [rad/s] (0 drawn at 1e-3)", "passivity min [J]", logx=True)
    fig.suptitle("plain_wall_50hz: brake-shaft velocity noise", fontsize=10)
    fig.tight_layout()
    return fig


def _seed_drift(ctx, studies, plt):
    """Claim 4: direct at the first DRIFT_RUNS reading, every seed: δ and the F/T-noise impulse."""
    import numpy as np

    label, name, over = rp.DRIFT_RUNS[0]
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for seed in ctx.seeds:
        r = ctx.result(name, "direct", rp.seeded(over, seed))
        rec = r.recording
        t = rec["t_s"]
        n = np.asarray(r.scenario.wall.normal)
        noise = (rec["hand_force_meas_N"] - rec["hand_force_N"]) @ n
        inside = np.nonzero(rec["penetration_m"] > 0.0)[0]
        start = int(np.argmax(t > t[inside[0]] + metrics.SETTLE_S)) if len(inside) else 0
        impulse = np.full(len(t), np.nan)
        impulse[start:] = np.cumsum(noise[start:]) * r.scenario.control_period_s
        smooth = rp.is_smooth(ctx.summary(name, "direct", rp.seeded(over, seed)))
        style = dict(lw=0.8, ls="-" if not smooth else "--",
                     label=f"seed {seed} ({r.metrics['contact_count']} contacts)")
        axes[0].plot(t, rec["penetration_m"] * 1e3, **style)
        axes[1].plot(t, impulse * 1e3, **style)
    axes[0].set_ylabel("penetration δ [mm]")
    axes[0].set_title(f"direct, {name}, {label}: solid = chatters, dashed = smooth", fontsize=9)
    axes[1].set_ylabel("running ∫ F/T noise·n dt [mN·s]\n(< 0: reading overstates the push)")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, lw=0.3)
        ax.axhline(0, color="0.5", ls=":")
    axes[0].legend(fontsize=7, ncol=3)
    fig.tight_layout()
    return fig
