"""The paper's claims that the testbed reproduces, asserted from fresh short runs (issue 4).

One test per reproduced claim, run at the nominal scenario and at both ends of every parameter
of the stated robustness range (`passive_haptic_lab.reproduction.claims.ROBUSTNESS_RANGE`), and one per part
of a "partly" claim that holds (so a change that breaks it shows up here before it shows up in
docs/reproduction.md). The criteria are the report's own functions; the runs are made here.
Where the report's verdict rests on the noise seeds (`passive_haptic_lab.reproduction.claims.SEEDS`), the test
runs them too; elsewhere it relies on the measured fact, tested here, that the noise never
reaches the no-control and indirect plain-wall runs.
"""

import math

import numpy as np
import pytest

from passive_haptic.control import force_approximation
from passive_haptic_lab import reproduction as rp
from passive_haptic_lab.reproduction import claims as claims_pkg

VARIANTS = rp.robustness_variants()
IDS = [label for label, _ in VARIANTS]
SHORT_S = 2.0  # long enough for several chatter cycles, a quarter of the reproduction's cost


@pytest.fixture(scope="module")
def ctx():
    # Seed 0 only: the claims the report-consistency test re-runs (3, 7, 11) read no-control
    # and indirect runs, which the noise never reaches (tested below over every seed); tests
    # that need every seed ask for them.
    return rp.Context(seeds=rp.SEEDS[:1])


@pytest.fixture(scope="module")
def short_ctx():
    return rp.Context(duration_s=SHORT_S)


def test_seed_count_holds_only_for_every_seed():
    assert rp.SeedCount(6, 6).holds and bool(rp.SeedCount(6, 6))
    assert not rp.SeedCount(5, 6).holds and not rp.SeedCount(0, 6)
    assert not rp.SeedCount(0, 0).holds
    assert str(rp.SeedCount(4, 6)) == "4 of 6"
    assert rp.SeedCount(6, 6, identical=True).phrase() == "6 of 6 seeds (identical runs)"
    assert rp.verdict_from(rp.SeedCount(6, 6).holds, True) == rp.REPRODUCED
    assert rp.verdict_from(bool(rp.SeedCount(5, 6)), bool(rp.SeedCount(6, 6))) == rp.PARTLY


def test_context_counts_seeds_and_shares_the_shipped_seed_run():
    c = rp.Context(duration_s=0.5, seeds=(0, 1, 2))
    base = c.summary("plain_wall_50hz", "direct")
    assert c.summary("plain_wall_50hz", "direct", {"seed": 0}) is base  # seed 0 is shipped
    assert c.run_count == 1
    count = c.seeds_for(lambda s: True, "plain_wall_50hz", "direct")
    assert (count.k, count.n) == (3, 3) and c.run_count == 3
    # The check sees each seed's own run: direct reads the F/T noise, so the runs differ.
    prints = {s["fingerprint"] for s in c.seed_summaries("plain_wall_50hz", "direct")}
    assert len(prints) == 3 and not count.identical
    never = c.seeds_for(lambda s: False, "plain_wall_50hz", "direct")
    assert (never.k, never.n) == (0, 3) and c.run_count == 3  # cached


@pytest.mark.slow
def test_noise_reaches_direct_but_not_none_or_indirect_on_the_plain_wall(short_ctx):
    # What lets the report-consistency test below use seed 0 alone for claims 3, 7 and 11.
    for c, varies in (("none", False), ("indirect", False), ("direct", True)):
        prints = {short_ctx.summary("plain_wall_50hz", c, {"seed": seed})["fingerprint"] for seed in rp.SEEDS}
        assert (len(prints) > 1) == varies, c


def test_robustness_range_has_two_distinct_ends_around_nominal():
    labels = [label for label, _ in VARIANTS]
    assert len(labels) == 1 + 2 * len(rp.ROBUSTNESS_RANGE)
    for key, (lo, hi) in rp.ROBUSTNESS_RANGE.items():
        assert lo < rp.NOMINAL[key] < hi, key


def test_rotated_wall_variant_turns_normal_and_direction_together():
    over = rp.plain_wall_overrides(wall_rotation_deg=2.0)
    n, d = np.array(over["wall.normal"]), np.array(over["operator.direction"])
    assert abs(n @ d) < 1e-12  # the slide stays along the turned wall
    assert math.degrees(math.atan2(n[0], -n[1])) == pytest.approx(2.0)
    scenario = rp.load_shipped("plain_wall_50hz").with_overrides(over)
    sx, sy = scenario.operator.start_m
    px, py = scenario.wall.point_m
    gap = (sx - px) * scenario.wall.normal[0] + (sy - py) * scenario.wall.normal[1]
    # The wall pivots about the surface point under the start: the gap becomes 10 mm · cos 2°.
    assert gap == pytest.approx(0.010 * math.cos(math.radians(2.0)))


# Claim 3 [§5.2]: no control, contact and non-contact alternate and brake 2 sticks.
@pytest.mark.parametrize("label,overrides", VARIANTS, ids=IDS)
def test_claim3_no_control_chatters_and_brake2_sticks(short_ctx, label, overrides):
    s = short_ctx.summary("plain_wall_50hz", "none", overrides)
    assert s["contact_count"] >= rp.CHATTER_MIN_CONTACTS, s["contact_count"]
    assert s["stick2"] >= rp.STICK2_MIN_CHATTER, s["stick_fraction"]


def test_claim3_also_at_20hz(short_ctx):
    s = short_ctx.summary("plain_wall_20hz", "none")
    assert rp.is_chatter(s), (s["contact_count"], s["stick_fraction"])


@pytest.mark.slow
def test_claim3_holds_for_every_seed(short_ctx):
    for name in ("plain_wall_50hz", "plain_wall_20hz"):
        count = short_ctx.seeds_for(rp.is_chatter, name, "none")
        assert count.holds, (name, str(count))


# Claim 7 [§5.2]: γ grows along +x from about 3° to about 33° (geometry calibrated to it).
def test_claim7_approximation_angle_matches_paper_at_nominal(ctx):
    s = ctx.summary("plain_wall_50hz", "none")
    assert abs(s["gamma_start_deg"] - 3.0) <= rp.GAMMA_TOLERANCE_DEG, s["gamma_start_deg"]
    assert abs(s["gamma_end_deg"] - 33.0) <= rp.GAMMA_TOLERANCE_DEG, s["gamma_end_deg"]


@pytest.mark.slow
@pytest.mark.parametrize("label,overrides", VARIANTS, ids=IDS)
def test_claim7_approximation_angle_grows_along_x(ctx, label, overrides):
    result = ctx.result("plain_wall_50hz", "none", overrides)
    x, gamma = rp.gamma_deg(result)
    assert len(x) > 100
    s = ctx.summary("plain_wall_50hz", "none", overrides)
    assert s["gamma_start_deg"] < rp.GAMMA_MAX_START_DEG
    assert s["gamma_end_deg"] - s["gamma_start_deg"] >= rp.GAMMA_MIN_GROWTH_DEG
    # Growth along x, not just two points: γ correlates strongly with x.
    assert np.corrcoef(x, gamma)[0, 1] > 0.9


# Claim 11 [§4.2]: the indirect method needs no F/T force magnitude.
def test_claim11_indirect_alpha_ignores_hand_force_magnitude():
    assert claims_pkg.indirect_needs_no_force_magnitude.indirect_alpha_ignores_hand_force_magnitude(
        samples=300, seed=1
    )


def test_claim11_direct_alpha_does_read_the_magnitude():
    # The check above can fail: the same harness on the direct law (which uses |Fh|) must.
    from types import SimpleNamespace

    from passive_haptic.control.controllers import ControlState
    from passive_haptic.control.controllers.direct import Direct
    from passive_haptic.config.schema import CONTROLLER

    params = SimpleNamespace(**{k.name: k.default for k in CONTROLLER})
    a, b = Direct(params, 1e-3, 0.02), Direct(params, 1e-3, 0.02)
    sa, sb = ControlState(1e-3), ControlState(1e-3)
    for st, scale in ((sa, 1.0), (sb, 3.0)):
        st.in_wall = True
        st.fd_x, st.fd_y, st.fc_x, st.fc_y = 0.0, -1e4, 2e3, -1e4
        st.fh_x, st.fh_y = 0.1 * scale, 1.0 * scale
        st.v_x, st.v_y = 0.03, 0.0
    for _ in range(200):
        alpha_a, alpha_b = a.alpha(sa), b.alpha(sb)
    assert alpha_a != alpha_b


@pytest.mark.slow
def test_claim11_indirect_run_unchanged_by_ft_noise(short_ctx):
    quiet = short_ctx.result("plain_wall_50hz", "indirect", {"device.ft_noise_N": 0.0})
    noisy = short_ctx.result("plain_wall_50hz", "indirect", {"device.ft_noise_N": 0.05})
    assert np.array_equal(quiet.recording["alpha"], noisy.recording["alpha"])
    assert np.array_equal(quiet.recording["handle_pos_m"], noisy.recording["handle_pos_m"])
    # ... for every seed (the whole recording but the sensor readings):
    same = short_ctx.over_seeds(
        claims_pkg.indirect_needs_no_force_magnitude._same_run,
        [
            ("plain_wall_50hz", "indirect", {"device.ft_noise_N": 0.05}),
            ("plain_wall_50hz", "indirect", {"device.ft_noise_N": 0.0}),
        ],
    )
    assert same.holds, str(same)
    # ...while the direct run, which reads |Fh|, does change with the same noise.
    dq = short_ctx.result("plain_wall_50hz", "direct", {"device.ft_noise_N": 0.0})
    dn = short_ctx.result("plain_wall_50hz", "direct", {"device.ft_noise_N": 0.05})
    assert not np.array_equal(dq.recording["alpha"], dn.recording["alpha"])


# Parts of "partly" claims that hold: guarded so the report's verdicts stay honest.
def test_claim1_fig3_region_i_exact_and_region_ii_along_one_reference():
    # Derived from the power balance, not from fig3_classification's own flags: F·v = τ·θ̇
    # with τ = Gᵀ F and θ̇ = G⁻¹ v, and a brake is passive when its torque opposes its shaft.
    d = claims_pkg.fme_regions_display_nearest_reference.fig3_classification(360)
    assert d["counts"]["I"] > 0 and d["counts"]["II"] > 0 and d["counts"]["active"] > 0
    G, v, rate = d["G"], d["v"], d["shaft_rate"]
    assert np.allclose(G @ rate, v)
    seen = set()
    for a in np.linspace(0, 2 * np.pi, 360, endpoint=False):
        Fd = np.array([np.cos(a), np.sin(a)])
        region, Fc, _ = force_approximation.approximate_two(Fd, G, rate, np.zeros(2), 1e-9)
        seen.add(region)
        tau_d, tau_c = G.T @ Fd, G.T @ Fc
        assert Fc @ v <= 1e-12  # every displayed force is passive, whatever Fd·v is
        if region == force_approximation.REGION_I:  # both brakes can make Fd passively: shown exactly
            assert np.all(tau_d * rate < 0) and np.allclose(Fc, Fd)
        elif region == force_approximation.REGION_II:  # one brake alone, opposing its shaft, toward Fd
            assert not np.all(tau_d * rate < 0)
            engaged = np.flatnonzero(np.abs(tau_c) > 1e-9 * np.abs(tau_c).max())
            assert len(engaged) == 1 and tau_c[engaged[0]] * rate[engaged[0]] < 0
            assert Fc @ Fd > 0  # the nearer of that brake's two reference forces
        else:
            assert np.allclose(Fc, 0.0)
    assert seen == {
        force_approximation.REGION_I,
        force_approximation.REGION_II,
        force_approximation.REGION_ACTIVE,
    }


@pytest.mark.slow
def test_claim2_tdpc_retards_pullout_more_than_none_and_direct(ctx):
    over = {"operator.withdraw_speed_m_per_s": 0.05}
    s = {c: ctx.summary("pullout_50hz", c, over) for c in ("none", "tdpc", "direct")}
    imp = {c: s[c]["pullout_pull_impulse_N_s"] for c in s}
    assert imp["tdpc"] > 1.05 * imp["none"], imp
    assert imp["direct"] < 0.95 * imp["tdpc"], imp
    assert s["tdpc"]["pullout_flipped_ticks"] > 0  # the damper flips the desired force
    assert s["none"]["pullout_flipped_ticks"] == 0


@pytest.mark.slow
def test_claim4_direct_with_noiseless_ft_sensor_is_smooth_on_the_soft_row_only(ctx):
    # Measured on the third round's instrument: with the hard brake row (shipped) direct with a
    # noiseless F/T sensor chatters (7 contacts at seed 0, the same run for every seed); on
    # MuJoCo's default soft row, whose "stuck" brake slides like a damper, it was smooth (1
    # contact), which is what earlier reports found. The report's "What changed" section says so.
    quiet = {"device.ft_noise_N": 0.0}
    hard = ctx.summary("plain_wall_50hz", "direct", quiet)
    assert not rp.is_smooth(hard), (hard["contact_count"], hard["stick2"], hard["travel_ratio"])
    assert hard["contact_count"] > 2
    soft = ctx.summary("plain_wall_50hz", "direct", {**quiet, "device.brake_friction_row": "soft"})
    assert rp.is_smooth(soft), (soft["contact_count"], soft["stick2"], soft["travel_ratio"])
    # The soft row damped the handle along n: its normal speed in contact is far lower there.
    assert soft["chatter_rms_m_per_s"] < 0.2 * hard["chatter_rms_m_per_s"]
    # and the default F/T noise breaks it on either row.
    assert not rp.is_smooth(ctx.summary("plain_wall_50hz", "direct"))


@pytest.mark.slow
def test_claim4_direct_with_wider_inward_threshold_is_smooth_for_some_seeds_only(ctx):
    # The report's finding: smooth for some seeds (seeds 1 and 3 on the hard row), not for
    # every seed, so it does not count.
    summaries = [
        ctx.summary("plain_wall_50hz", "direct", rp.seeded(rp.WIDE_INWARD, seed)) for seed in rp.SEEDS
    ]
    smooth = [rp.is_smooth(s) for s in summaries]
    assert any(smooth) and not all(smooth), smooth
    # Where it stays smooth Eq. 14 leaves the handle only the F/T error along n (claim 4's
    # sentence); where it chatters the first exit is an outward drift after settling.
    for s, ok in zip(summaries, smooth):
        d = s["exit_drift"]
        if ok:
            assert d["resultant_noise_corr"] < -0.8, d
        else:
            assert d["exit_t_s"] > 0.5 and d["exit_speed_m_per_s"] > 0.0, d


@pytest.mark.slow
def test_claim4_indirect_not_smooth_at_defaults(ctx):
    # The report's "indirect chatters" finding: if this starts failing, the verdict must change.
    assert not rp.is_smooth(ctx.summary("plain_wall_50hz", "indirect"))


def test_claim8_tangential_force_grows_with_gamma_as_push_tan_gamma(ctx):
    for c, over in (("none", {}), ("direct", rp.QUIET_FT)):
        s = ctx.summary("plain_wall_50hz", c, over)
        measured, predicted = s["tangential_force_by_gamma_N"], s["push_tan_gamma_by_gamma_N"]
        assert all(b > a for a, b in zip(measured, measured[1:])), measured
        for m, p in zip(measured, predicted):
            assert m == pytest.approx(p, rel=0.15), (c, measured, predicted)


@pytest.mark.slow
def test_claim5_slower_approach_reduces_first_contact_penetration():
    ctx = rp.Context()
    fast, v_fast = rp.first_contact_penetration(ctx, {"operator.damping_N_s_per_m": 20.0})
    slow, v_slow = rp.first_contact_penetration(ctx, {"operator.damping_N_s_per_m": 80.0})
    assert v_slow < 0.5 * v_fast
    assert slow < 0.5 * fast


def test_claim6_direct_alpha_near_zero_in_contact(ctx):
    s = ctx.summary("plain_wall_50hz", "direct", {"device.ft_noise_N": 0.0})
    assert s["alpha_median_contact"] < rp.ALPHA_NEAR_ZERO
    assert s["fd_median_contact_N"] > 1e3  # against desired forces of thousands of newtons


def test_claim9_no_control_passivity_goes_negative(short_ctx):
    for name in ("plain_wall_50hz", "plain_wall_20hz"):
        assert short_ctx.summary(name, "none")["passivity_min_J"] < 0.0


def test_pullout_window_metrics_on_a_run(ctx):
    result = ctx.result("pullout_50hz", "none")
    f = rp.pullout_figures(result)
    assert f["exit_time_s"] > 0
    assert f["peak_pull_N"] > 0 and f["pull_impulse_N_s"] > 0
    assert f["brake_work_J"] <= 0.0  # brakes only dissipate


@pytest.mark.slow
def test_reproduce_command_writes_report_and_figures_atomically(tmp_path):
    from passive_haptic import cli

    out = tmp_path / "repro"
    (tmp_path / "repro").mkdir()
    (tmp_path / "repro" / "stale.png").write_bytes(b"old")
    assert cli.main(["reproduce", "--out", str(out), "--claims", "1"]) == 0
    text = (tmp_path / "repro.md").read_text(encoding="utf-8")
    assert "## Claim 1" in text and "Partial report" in text
    assert (out / "fig3_fme.png").stat().st_size > 1000
    assert not (out / "stale.png").exists()  # the figure folder was replaced, not merged
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_reproduce_command_rejects_bad_claim_numbers(tmp_path, capsys):
    from passive_haptic import cli

    assert cli.main(["reproduce", "--out", str(tmp_path / "r"), "--claims", "0,99"]) == 2
    assert "claims are numbered" in capsys.readouterr().err
    assert not (tmp_path / "r.md").exists()


def test_reproduce_command_interrupted_writes_nothing(tmp_path, monkeypatch):
    from passive_haptic import cli

    def interrupted(ctx):
        raise KeyboardInterrupt

    monkeypatch.setattr(claims_pkg, "CLAIMS", (interrupted,) + claims_pkg.CLAIMS[1:])
    assert cli.main(["reproduce", "--out", str(tmp_path / "r"), "--claims", "1"]) == 130
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_committed_report_is_current_for_the_fast_claims(ctx):
    """docs/reproduction.md is the command's output: its verdicts must match fresh runs."""
    import re

    from tests.conftest import ROOT

    report = ROOT / "docs" / "reproduction.md"
    assert report.is_file(), "docs/reproduction.md is committed: regenerate it, do not skip"
    text = report.read_text(encoding="utf-8")
    for claim in (
        claims_pkg.fme_regions_display_nearest_reference.measure,
        claims_pkg.no_control_chatters.measure,
        claims_pkg.approximation_angle_grows.measure,
        claims_pkg.indirect_needs_no_force_magnitude.measure,
    ):
        result = claim(ctx)
        row = re.search(rf"^\| \[{result.number}\]\(#claim-{result.number}\) \|.*$", text, re.MULTILINE)
        assert row, f"claim {result.number} missing from the report"
        assert f"**{result.verdict}**" in row.group(0), (
            f"claim {result.number}: fresh verdict '{result.verdict}' differs from the report; "
            "regenerate it with `passive-haptic reproduce --out docs/reproduction`"
        )
