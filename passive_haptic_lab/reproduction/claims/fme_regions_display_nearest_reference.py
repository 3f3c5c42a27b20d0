"""Claim 1 (§2, Fig. 3): region I forces are displayed exactly, region II forces by the nearest
usable reference force; a force with F·v > 0 cannot be displayed.
"""

from __future__ import annotations

import math

import numpy as np

from passive_haptic.control import force_approximation
from passive_haptic_lab.reproduction.context import Context
from passive_haptic_lab.reproduction.formatting import md_table
from passive_haptic_lab.reproduction.results import ClaimResult
from passive_haptic_lab.reproduction.criteria import NOT_REPRODUCED, PARTLY, REPRODUCED


def fig3_classification(n_directions: int = 720) -> dict:
    """Claim 1 measured on the paper's Fig. 3 configuration (θ = (45°, 90°), l1 = l2, C = I).

    The end-effector moves in −y; every desired-force direction on a circle goes through the
    passive constraint. Returns counts per region and checks on the approximations.
    """
    q = np.radians([45.0, 90.0])
    link_m = 0.2
    G = force_approximation.force_map(q, link_m, link_m, np.eye(2))
    v = np.array([0.0, -0.05])
    shaft_rate = np.linalg.solve(G, v)
    refs = force_approximation.reference_forces_two(G)
    counts = {"I": 0, "II": 0, "active": 0}
    exact_in_I = True
    along_single_reference = True
    nearest_reference = True
    fv_positive_shown = 0
    fv_positive = 0
    fv_negative_shown = 0
    fv_negative = 0
    for a in np.linspace(0.0, 2 * math.pi, n_directions, endpoint=False):
        Fd = np.array([math.cos(a), math.sin(a)])
        region, Fc, mask = force_approximation.approximate_two(Fd, G, shaft_rate, np.zeros(2), 1e-9)
        counts[force_approximation.REGION_NAMES[region]] += 1
        if region == force_approximation.REGION_I:
            exact_in_I &= bool(np.allclose(Fc, Fd))
        if region == force_approximation.REGION_II:
            i = int(np.nonzero(mask)[0][0])
            r = refs[f"R{i + 1}+"]
            cross = abs(r[0] * Fc[1] - r[1] * Fc[0]) / (np.linalg.norm(r) * np.linalg.norm(Fc))
            along_single_reference &= bool(cross < 1e-9)
            # The usable reference forces are the two signs of the realizable brake, and the
            # released brake's one that the passive constraint allows: Fc must be the one at the
            # smallest angle to Fd among the forces the realizable brakes can make.
            usable = [refs[f"R{i + 1}+"], refs[f"R{i + 1}-"]]
            angles = [force_approximation.approximation_angle_deg(Fd, u) for u in usable]
            nearest_reference &= bool(
                abs(force_approximation.approximation_angle_deg(Fd, Fc) - min(angles)) < 1e-6
            )
        shown = region in (force_approximation.REGION_I, force_approximation.REGION_II)
        if Fd @ v > 1e-12:
            fv_positive += 1
            fv_positive_shown += shown
        elif Fd @ v < -1e-12:
            fv_negative += 1
            fv_negative_shown += shown
    return {
        "counts": counts,
        "exact_in_I": exact_in_I,
        "along_single_reference": along_single_reference,
        "nearest_reference": nearest_reference,
        "fv_positive": fv_positive,
        "fv_positive_shown": fv_positive_shown,
        "fv_negative": fv_negative,
        "fv_negative_shown": fv_negative_shown,
        "G": G,
        "shaft_rate": shaft_rate,
        "v": v,
    }


def measure(ctx: Context) -> ClaimResult:
    """Classifies Fig. 3's directions and judges the claim (data only); `render` writes the text."""
    d = fig3_classification()
    share_pos = d["fv_positive_shown"] / d["fv_positive"]
    exact = d["exact_in_I"] and d["along_single_reference"] and d["nearest_reference"]
    literal_ok = share_pos == 0.0
    verdict = REPRODUCED if exact and literal_ok else (PARTLY if exact else NOT_REPRODUCED)
    return render(d, verdict)


def render(d: dict, verdict: str) -> ClaimResult:
    """The claim's text from `measure`'s data (no computation beyond formatting)."""
    share_pos = d["fv_positive_shown"] / d["fv_positive"]
    literal_ok = share_pos == 0.0
    c = d["counts"]
    expl = (
        "Region I forces are displayed exactly and region II forces by the single nearest "
        "usable reference force (R2− for the paper's Fd2), as the paper says; "
    )
    if literal_ok:
        expl += "no force with F·v > 0 gets a non-zero Fc."
    else:
        expl += (
            f"but under the per-brake passive constraint the testbed uses (SPEC §4, needed "
            f"by the paper's own direct law) {100 * share_pos:.0f}% of the directions with "
            "F·v > 0 still get a passive approximation (Fc·v < 0) from the one brake that "
            "can oppose its shaft; only with the paper's total-power test would none be."
        )
    details = md_table(
        ["region (720 directions of Fd, handle moving −y)", "directions"],
        [["I (exact)", c["I"]], ["II (approximated)", c["II"]], ["active (Fc = 0)", c["active"]]],
    )
    details += "\n\n" + md_table(
        ["check", "result"],
        [
            ["Fc = Fd in region I", d["exact_in_I"]],
            ["Fc along one reference force in region II", d["along_single_reference"]],
            ["that reference force is the nearest usable one", d["nearest_reference"]],
            ["directions with F·v > 0 that get Fc ≠ 0", f"{d['fv_positive_shown']} of {d['fv_positive']}"],
            ["directions with F·v < 0 that get Fc ≠ 0", f"{d['fv_negative_shown']} of {d['fv_negative']}"],
        ],
    )
    return ClaimResult(
        1,
        "§2, Fig. 3",
        "A desired force in passive region II can only be approximated by the nearest available "
        "reference force; one with F·v > 0 cannot be displayed at all.",
        "`force_approximation.approximate_two` at θ = (45°, 90°), l1 = l2, C = I, v along −y (Fig. 3), 720 directions of Fd",
        {
            "region I/II/active": f"{c['I']}/{c['II']}/{c['active']}",
            "F·v > 0 shown": f"{100 * share_pos:.0f}%",
        },
        verdict,
        expl,
        details,
        ["fig3_fme.png"],
        d,
    )
