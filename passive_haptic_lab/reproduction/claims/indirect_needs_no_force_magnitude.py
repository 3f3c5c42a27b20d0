"""Claim 11 (§4.2): the indirect method needs no F/T force magnitude, only its signs."""

from __future__ import annotations

import numpy as np

from passive_haptic_lab.reproduction.context import Context
from passive_haptic_lab.reproduction.criteria import NOT_REPRODUCED, PARTLY, QUIET_FT, REPRODUCED
from passive_haptic_lab.reproduction.formatting import md_table
from passive_haptic_lab.reproduction.results import ClaimResult


def indirect_alpha_ignores_hand_force_magnitude(samples: int = 200, seed: int = 0) -> bool:
    """Claim 11, at the controller: Indirect.alpha() gives the same α whatever Fh's magnitude.

    Random states are fed twice to two fresh controllers, once with the F/T reading scaled by
    a random positive factor (same signs); the α sequences must be identical.
    """
    from types import SimpleNamespace

    from passive_haptic.control.controllers import ControlState
    from passive_haptic.control.controllers.indirect import Indirect
    from passive_haptic.config.schema import CONTROLLER

    params = SimpleNamespace(**{k.name: k.default for k in CONTROLLER})
    params.kind = "indirect"
    rng = np.random.default_rng(seed)
    a, b = Indirect(params, 1e-3, 0.02), Indirect(params, 1e-3, 0.02)
    sa, sb = ControlState(1e-3), ControlState(1e-3)
    for _ in range(samples):
        vals = rng.normal(size=8) * np.array([1e4, 1e4, 1e-2, 1e-2, 2.0, 2.0, 1e4, 1e4])
        scale = float(rng.uniform(0.01, 100.0))
        for st, fscale in ((sa, 1.0), (sb, scale)):
            st.fd_x, st.fd_y, st.v_x, st.v_y = vals[0], vals[1], vals[2], vals[3]
            st.fh_x, st.fh_y = vals[4] * fscale, vals[5] * fscale
            st.fc_x, st.fc_y = vals[6], vals[7]
            st.in_wall = True
        if a.alpha(sa) != b.alpha(sb):
            return False
    return True


FT_CLAIM11 = (0.0, 0.05, 0.2, 1.0)  # F/T noise levels of claim 11 [N]; the first two must match


def _same_run(a: dict, b: dict) -> bool:
    return a["fingerprint"] == b["fingerprint"]


def measure(ctx: Context) -> ClaimResult:
    """Runs and judges the claim (data only); `render` writes its text."""
    unit_ok = indirect_alpha_ignores_hand_force_magnitude()
    rows, same = [], []
    ref = ctx.result("plain_wall_50hz", "indirect", {"device.ft_noise_N": 0.0})
    alpha_ref = ref.recording["alpha"].copy()
    for noise in FT_CLAIM11:
        r = ctx.result("plain_wall_50hz", "indirect", {"device.ft_noise_N": noise})
        diff = float(np.max(np.abs(r.recording["alpha"] - alpha_ref)))
        s = ctx.summary("plain_wall_50hz", "indirect", {"device.ft_noise_N": noise})
        rd = ctx.summary("plain_wall_50hz", "direct", {"device.ft_noise_N": noise})
        seeds = ctx.over_seeds(
            _same_run,
            [
                ("plain_wall_50hz", "indirect", {"device.ft_noise_N": noise}),
                ("plain_wall_50hz", "indirect", QUIET_FT),
            ],
        )
        direct_seeds = ctx.over_seeds(
            _same_run,
            [
                ("plain_wall_50hz", "direct", {"device.ft_noise_N": noise}),
                ("plain_wall_50hz", "direct", QUIET_FT),
            ],
        )
        same.append(seeds)
        rows.append(
            [
                noise,
                s["contact_count"],
                s["passivity_min_J"],
                diff,
                str(seeds),
                rd["contact_count"],
                rd["passivity_min_J"],
                str(direct_seeds),
            ]
        )
    low = same[:2]
    verdict = REPRODUCED if unit_ok and all(low) else (PARTLY if unit_ok else NOT_REPRODUCED)
    return render({"unit_ok": unit_ok, "rows": rows, "same": same, "verdict": verdict})


def render(d: dict) -> ClaimResult:
    """The claim's text from `measure`'s data (no runs)."""
    unit_ok, same = d["unit_ok"], d["same"]
    low, high = same[:2], same[2:]
    expl = (
        "The indirect α law reads no F/T magnitude (scaling the reading leaves α "
        f"unchanged: {'yes' if unit_ok else 'no'}), and the whole indirect run is "
        f"unchanged by F/T noise up to 0.05 N ({'yes' if all(low) else 'no'}: "
        f"for {low[-1].k} of {low[-1].n} seeds); at larger noise ("
        + ", ".join(f"{v:g} N: unchanged for {h.k} of {h.n} seeds" for v, h in zip(FT_CLAIM11[2:], high))
        + ") only the "
        "stick-mode signs of the passive constraint can flip, while direct's run changes "
        "with any noise."
    )
    details = (
        'Seed 0, except the columns "unchanged for seeds": for how many noise seeds '
        "the run (all recorded signals but the sensor readings) is identical to the "
        "noiseless one.\n\n"
    )
    details += md_table(
        [
            "F/T noise [N]",
            "indirect contacts",
            "indirect passivity min [J]",
            "max |Δα| vs noiseless",
            "indirect unchanged for seeds",
            "direct contacts",
            "direct passivity min [J]",
            "direct unchanged for seeds",
        ],
        d["rows"],
    )
    return ClaimResult(
        11,
        "§4.2",
        "The indirect method needs no force magnitude from the F/T sensor, only the signs that "
        "pick the reference force.",
        "`Indirect.alpha` with scaled F/T readings; `plain_wall_50hz` indirect with F/T noise 0–1 N",
        {"α unchanged by Fh scaling": "yes" if unit_ok else "no"},
        d["verdict"],
        expl,
        details,
        ["ft_noise.png"],
        {"unit_ok": unit_ok, "same": [x.holds for x in same]},
    )
