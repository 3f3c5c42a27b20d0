"""The report's "Open questions of SPEC §5" and "Defaults worth a second look" sections, from the
studies' data (no runs): the α rate-limit readings, how brake 2 unsticks, direct's `ours` and
`literal` readings (per VE rate, from "Mechanisms, measured"'s episodes), and the defaults table.
"""

from __future__ import annotations

from passive_haptic.config import schema
from passive_haptic_lab.reproduction.criteria import MIN_TRAVEL_RATIO, VELOCITY_NOISES
from passive_haptic_lab.reproduction.formatting import md_table


def schema_default(section: str, name: str):
    """The schema's default of key `name` in `section` ("" for the top level)."""
    keys = schema.SECTIONS[section]
    return next(k.default for k in keys if k.name == name)


def _jam_sentence(studies) -> str:
    s = studies["velocity_noise"]["summary"]
    jam = [v for v in VELOCITY_NOISES if s[v]["indirect"]["travel_ratio"] < MIN_TRAVEL_RATIO]
    if not jam:
        return "Velocity noise up to the largest level tried does not change that (claim 12)."
    below = [v for v in VELOCITY_NOISES if v < jam[0]]
    return (
        f"Velocity noise up to {below[-1]:g} rad/s does not change that; from {jam[0]:g} "
        "rad/s the handle jams (claim 12)."
    )


def open_question_lines(studies) -> list[str]:
    """The "Open questions of SPEC §5": α rate-limit readings, how brake 2 unsticks, ours/literal."""
    t = md_table
    lines = [
        "## Open questions of SPEC §5, answered by measurement",
        "",
        "### The α rate-limit readings",
        "",
        '"The maximum difference of α within the control period of brake is 0.01": per '
        "1 ms control tick or per brake response time (`alpha_rate_limit_period`), "
        "symmetric or on increases only (`alpha_rate_limit_mode`), and whether the "
        '"else 1" branch goes through the limit (`alpha_reset`). All eight readings, '
        "both controllers, both VE rates (defaults otherwise):",
        "",
    ]
    lines += [
        t(
            [
                "period",
                "mode",
                "else-1 reset",
                "VE",
                "controller",
                "contacts",
                "brake 2 stuck",
                "passivity min [J]",
                "passivity final [J]",
                "smooth",
            ],
            studies["alpha_readings"],
        ),
        "",
    ]
    lines += [
        "### Indirect: how brake 2 unsticks",
        "",
        'An earlier version said "in pure stick v = 0, so Eq. 24 gives α = 1 and nothing '
        'unsticks the brake"; the handle is in fact almost never still in the wall (see '
        '"Mechanisms, measured" for the shares and the real mechanism). How brake 2 does '
        "unstick, counted over its stuck-to-slip transitions in the `plain_wall_50hz` runs:",
        "",
        t(
            [
                "controller",
                "transitions",
                "with the command at 0",
                "after the handle left the wall (held Fd = 0)",
            ],
            [[c, u["count"], u["released"], u["outside"]] for c, u in studies["unstick"].items()],
        ),
        "",
        _unstick_sentence(studies["unstick"]) + f" {_jam_sentence(studies)}",
        "",
        "### Direct: `ours` vs `literal`",
        "",
        "The literal reading applies Eq. 14 only when Fd·v > 0 (α = 1 otherwise, Fd·v = 0 "
        "included); ours also while stuck or moving inward slower than "
        f"`inward_threshold_m_per_s` ({1e3 * schema_default('controller', 'inward_threshold_m_per_s'):g} "
        "mm/s by default). `plain_wall_50hz`, direct:",
        "",
        t(
            [
                "direct_reading",
                "variant",
                "contacts",
                "brake 2 stuck",
                "passivity min [J]",
                "median α in contact",
                "smooth",
            ],
            studies["direct_reading"],
        ),
        "",
        _literal_sentence(studies.get("mechanisms")),
        "",
    ]
    return lines


def _unstick_sentence(unstick: dict) -> str:
    """How brake 2 unsticks, from the transition counts (command at 0, handle out of the wall)."""
    like_none = [c for c, u in unstick.items() if u["count"] and u["released"] == u["count"] == u["outside"]]
    if "none" in like_none:
        return (
            "With brake 2 stuck the handle moves off the wall at γ; every one of no control's "
            f"{unstick['none']['count']} transitions comes after the handle has left the wall "
            "(held Fd = 0) with the command at 0: the next VE sample sets the command to 0 and "
            "the brake slips once its lagged torque has decayed. "
            + (
                "Indirect unsticks the same way every time, which is why it chatters like no "
                "control (claims 3, 4)."
                if "indirect" in like_none
                else "Indirect does not always: "
                f"{unstick['indirect']['outside']} of its {unstick['indirect']['count']} "
                "transitions come after the handle has left the wall."
            )
        )
    return (
        "Brake 2's stuck-to-slip transitions, by where they happen: "
        + "; ".join(
            f"{c}: {u['outside']} of {u['count']} after the handle left the wall, {u['released']} "
            "with the command at 0"
            for c, u in unstick.items()
        )
        + "."
    )


def _literal_sentence(mech: dict | None) -> str:
    """Whether the literal reading's stuck brake 2 unsticks in contact, per VE rate."""
    if not mech or "literal" not in mech:
        return ""
    parts, any_zero = [], False
    for name, rs in mech["literal"].items():
        ends = sum(r.get("ended_in_contact", r["unstick"]) for r in rs) / len(rs)
        episodes = sum(r.get("episodes", 0) for r in rs) / len(rs)
        any_zero |= ends == 0
        parts.append(f"{name}: {ends:.0f} of {episodes:.0f} stuck episodes end in contact")
    return (
        "With brake 2 stuck the handle moves outward (Fd·v > 0), so Eq. 14 applies under the "
        "literal reading too; whether the brake then unsticks while the handle is still in the "
        "wall depends on the rate (no F/T noise: "
        + "; ".join(parts)
        + '; "Mechanisms, measured"). '
        + (
            "Where it does not, the handle leaves the wall with brake 2 stuck, as without control."
            if any_zero
            else "Where it does, the handle then drifts out under zero normal force."
        )
    )


def defaults_lines(studies) -> list[str]:
    """The "Defaults worth a second look" table: one key changed per row."""
    t = md_table
    rows = studies["defaults"]

    def stuck(key: str, controller: str) -> str:
        vals = [r[4] for r in rows if r[0] == key and r[2] == controller]
        return " and ".join(f"{v:.2f}" for v in vals)

    lines = [
        "## Defaults worth a second look (measured both ways; no default was changed)",
        "",
        "`plain_wall_50hz`, one key changed per row (first value: the shipped default). "
        "The lead decides; what the rows show: the direct controller's outcome hinges on the "
        "F/T noise and on our reading's `inward_threshold_m_per_s`, whose 2 mm/s default is "
        "of the order of the velocity estimate's own error along the normal (std "
        f"{1e3 * studies['velocity_error']['std_m_per_s']:.2f} mm/s, 99th percentile "
        f"{1e3 * studies['velocity_error']['p99_m_per_s']:.2f} mm/s in the noiseless direct "
        "run's steady contact, from encoder quantization and the filter); the hand impedance "
        "changes every controller's first-contact "
        'penetration and contact count; "brake 2 stuck" is measured with the stick '
        "threshold, so it moves with it (direct: "
        f"{stuck('device.stick_threshold_rad_per_s', 'direct')} at the two thresholds).",
        "",
    ]
    lines += [
        t(
            [
                "key",
                "value",
                "controller",
                "contacts",
                "brake 2 stuck",
                "passivity min [J]",
                "first-contact penetration [mm]",
            ],
            rows,
        ),
        "",
    ]
    return lines
