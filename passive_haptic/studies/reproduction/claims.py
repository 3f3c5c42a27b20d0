"""The paper's claims, one small function each, measured in the testbed (issue 4).

Each claim function takes a `Context` (which runs and caches scenarios) and returns a
`ClaimResult`: the measured figures, a verdict (`reproduced`, `partly`, `not reproduced`) and a
one-sentence explanation. `studies` holds the sensitivity studies the claims call for (update
rate, brake time constant, indirect gain K, velocity noise, the α rate-limit readings, the F/T
noise) and `robustness` the stated operating range, tested at both ends. Every check that rests
on a noisy run is repeated over the noise seeds `SEEDS` and counts only if it holds for all of
them (`SeedCount`). The command
`passive-haptic reproduce --out docs/reproduction` runs all of it and writes the report
(`passive_haptic.studies.reproduction.report`); `tests/test_claims.py` asserts every reproduced claim from
fresh short runs with the measurement helpers below.

Every number in the report comes from a run made here; no verdict is written by hand: each claim
function states its criterion in code, next to the measurement.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import pathlib
from typing import Any, Callable

import numpy as np

from passive_haptic import resources

from passive_haptic.control import fme

from passive_haptic.analysis import metrics
from passive_haptic.sim.runner import RunResult, run_scenario
from passive_haptic.scenario import Scenario, load

SCENARIO_DIR = resources.scenarios_dir()
REPRODUCED, PARTLY, NOT_REPRODUCED = "reproduced", "partly", "not reproduced"
PROPOSED = ("direct", "indirect")
CONTROLLERS = ("none", "tdpc", "direct", "indirect")

# The plain-wall path: x from 0.055 m over PATH_LENGTH_M (the paper's Fig. 8 runs to x ≈ 0.17 m).
PATH_LENGTH_M = 0.115
# Where the paper quotes its approximation angles (§5.2): "3° around x = 0.06 m and 33° around
# x = 0.17 m". The band is ±X_BAND_M around each.
GAMMA_POINTS_X_M = (0.06, 0.17)
GAMMA_PAPER_DEG = (3.0, 33.0)
X_BAND_M = 0.005
GAMMA_TOLERANCE_DEG = 3.0  # our criterion for "about"
FIRST_CONTACT_WINDOW_S = 0.2  # the first contact's penetration is the max over this window
SMOOTH_MAX_REENTRIES = 1  # "a smooth path after the first contact": at most this many re-entries
STICK2_MAX_SMOOTH = 0.2  # "brake 2 does not stick": stuck at most this share of contact time
CHATTER_MIN_CONTACTS = 5  # "contact and non-contact alternate": at least this many entries
STICK2_MIN_CHATTER = 0.3  # "brake 2 sticks": at least this share of contact time
ALPHA_NEAR_ZERO = 1e-2  # "α nearly zero": median α in steady contact below this
MIN_TRAVEL_RATIO = 0.8  # the handle covers at least this share of the hand's reference travel
GAMMA_MAX_START_DEG = 8.0
GAMMA_MIN_GROWTH_DEG = 20.0
IMPROVEMENT_CONTACT_RATIO = 0.5  # claim 10: at most half the contacts of no control

# The noise seeds (top-level scenario key `seed`: F/T and velocity noise) every check that rests
# on a noisy run is repeated over. A check counts as holding only if it holds for all of them.
SEEDS = tuple(range(6))

# The stated robustness range (operator speed, push depth, max hand force, wall orientation),
# each varied alone from the nominal plain_wall_50hz scenario, both ends tested.
NOMINAL = {"speed_m_per_s": 0.03, "depth_m": 0.005, "max_force_N": 3.0, "wall_rotation_deg": 0.0}
ROBUSTNESS_RANGE = {
    "speed_m_per_s": (0.02, 0.04),
    "depth_m": (0.003, 0.008),
    "max_force_N": (2.0, 4.0),
    "wall_rotation_deg": (-2.0, 2.0),
}
# Reported beside the range, not counted: at a wall turned by −2.5° or more the wall normal lines
# up with R2− at the start (γ = 0) and the uncontrolled handle jams there (see claim 3).
BEYOND_RANGE = {"wall_rotation_deg": (-3.0, 3.0)}
ROBUSTNESS_UNITS = {"speed_m_per_s": "m/s", "depth_m": "m", "max_force_N": "N",
                    "wall_rotation_deg": "°"}


# --------------------------------------------------------------------------------------------
# Results


@dataclasses.dataclass
class ClaimResult:
    """The outcome of one claim.

    Attributes:
      number: the claim's number in issue 4.
      section: where the paper makes it.
      paper: the paper's words, in short.
      setup: the scenario(s) and command that measure it.
      figures: measured figures, name → formatted value (shown in the summary table).
      verdict: REPRODUCED, PARTLY or NOT_REPRODUCED.
      explanation: one sentence: why this verdict, and where a difference comes from.
      details: extra markdown (tables) for the claim's section of the report.
      images: figure file names (in the report's figure folder) the claim refers to.
      values: raw measured numbers, for tests and figures.
    """

    number: int
    section: str
    paper: str
    setup: str
    figures: dict
    verdict: str
    explanation: str
    details: str = ""
    images: list = dataclasses.field(default_factory=list)
    values: dict = dataclasses.field(default_factory=dict)


@dataclasses.dataclass(frozen=True)
class SeedCount:
    """How many of the noise seeds a check holds for.

    Attributes:
      k: seeds it holds for.
      n: seeds tried.
      identical: every run the check reads gave the same recording for every seed, sensor
        readings aside (the noise never reached the motion or the commands; `fingerprint`).
    """

    k: int
    n: int
    identical: bool = False

    @property
    def holds(self) -> bool:
        """The report's rule: a check holds only if it holds for every seed tried."""
        return self.n > 0 and self.k == self.n

    def __bool__(self) -> bool:
        return self.holds

    def __str__(self) -> str:
        return f"{self.k} of {self.n}" + (" (identical runs)" if self.identical else "")

    def phrase(self) -> str:
        """For prose: "4 of 6 seeds", "6 of 6 seeds (identical runs)"."""
        return f"{self.k} of {self.n} seeds" + (" (identical runs)" if self.identical else "")


# --------------------------------------------------------------------------------------------
# Running scenarios


def load_shipped(name: str) -> Scenario:
    """A shipped scenario by name (`scenarios/<name>.toml`)."""
    return load(SCENARIO_DIR / f"{name}.toml")


def rotate(vec, degrees: float) -> list[float]:
    """`vec` rotated counter-clockwise by `degrees` (for wall-orientation variants)."""
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    return [c * vec[0] - s * vec[1], s * vec[0] + c * vec[1]]


def plain_wall_overrides(speed_m_per_s: float | None = None, depth_m: float | None = None,
                         max_force_N: float | None = None, wall_rotation_deg: float = 0.0,
                         base: Scenario | None = None) -> dict:
    """Overrides of the plain-wall scenario for one point of the robustness range.

    The run lasts long enough to cover PATH_LENGTH_M at the given speed; a rotated wall pivots
    about the surface point under the handle's start, and the slide direction turns with it.
    """
    base = base or load_shipped("plain_wall_50hz")
    out: dict[str, Any] = {}
    if speed_m_per_s is not None:
        out["operator.speed_m_per_s"] = speed_m_per_s
        out["duration_s"] = max(base.duration_s, round(PATH_LENGTH_M / speed_m_per_s + 0.2, 2))
    if depth_m is not None:
        out["operator.depth_m"] = depth_m
    if max_force_N is not None:
        out["operator.max_force_N"] = max_force_N
    if wall_rotation_deg:
        sx, sy = base.operator.start_m
        nx, ny = base.wall.normal
        px, py = base.wall.point_m
        gap = (sx - px) * nx + (sy - py) * ny
        out["wall.point_m"] = [sx - gap * nx, sy - gap * ny]
        out["wall.normal"] = rotate(base.wall.normal, wall_rotation_deg)
        out["operator.direction"] = rotate(base.operator.direction, wall_rotation_deg)
    return out


def robustness_variants(beyond: bool = False) -> list[tuple[str, dict]]:
    """(label, overrides) for each end of each robustness parameter, plus the nominal run.

    Args:
      beyond: also the BEYOND_RANGE points (labelled "(beyond range)").
    """
    variants = [("nominal", {})]
    for key, ends in ROBUSTNESS_RANGE.items():
        for end in ends:
            label = f"{key} = {end:g} {ROBUSTNESS_UNITS[key]}"
            variants.append((label, plain_wall_overrides(**{key: end})))
    if beyond:
        for key, ends in BEYOND_RANGE.items():
            for end in ends:
                label = f"{key} = {end:g} {ROBUSTNESS_UNITS[key]} (beyond range)"
                variants.append((label, plain_wall_overrides(**{key: end})))
    return variants


class Context:
    """Runs scenarios once each and keeps what the claims need.

    Args:
      duration_s: if set, every plain-wall run is shortened to this (tests use short runs).
      progress: called with a message before each new run (stderr progress).
      keep: how many full results (with recordings) to keep; summaries are always kept.
      seeds: the noise seeds the claims repeat their noisy checks over (default SEEDS).
    """

    def __init__(self, duration_s: float | None = None,
                 progress: Callable[[str], None] | None = None, keep: int = 24,
                 seeds: tuple[int, ...] = SEEDS):
        if not seeds:
            raise ValueError("Context: at least one noise seed is needed")
        self.duration_s = duration_s
        self.progress = progress
        self.keep = keep
        self.seeds = tuple(seeds)
        self._shipped_seed: dict = {}
        self._results: dict = {}
        self._summaries: dict = {}
        self.run_count = 0
        self.sim_time_s = 0.0
        self.wall_time_s = 0.0

    def _key(self, name, controller, overrides):
        overrides = self._normal(name, overrides)
        return (name, controller, tuple(sorted((k, repr(v)) for k, v in overrides.items())))

    def _normal(self, name: str, overrides: dict | None) -> dict:
        """`overrides` without a `seed` equal to the shipped scenario's (the same run)."""
        overrides = dict(overrides or {})
        if "seed" in overrides:
            if name not in self._shipped_seed:
                self._shipped_seed[name] = load_shipped(name).seed
            if overrides["seed"] == self._shipped_seed[name]:
                del overrides["seed"]
        return overrides

    def scenario(self, name: str, overrides: dict | None = None) -> Scenario:
        overrides = self._normal(name, overrides)
        if self.duration_s is not None and name.startswith("plain_wall"):
            overrides.setdefault("duration_s", self.duration_s)
            overrides["duration_s"] = min(overrides["duration_s"], self.duration_s)
        scenario = load_shipped(name)
        return scenario.with_overrides(overrides) if overrides else scenario

    def result(self, name: str, controller: str, overrides: dict | None = None) -> RunResult:
        """The full result of one run (recording included), run now or taken from the cache."""
        overrides = self._normal(name, overrides)
        key = self._key(name, controller, overrides)
        if key in self._results:
            return self._results[key]
        scenario = self.scenario(name, overrides)
        if self.progress is not None:
            what = ", ".join(f"{k}={v}" for k, v in overrides.items()) or "defaults"
            self.progress(f"run {self.run_count + 1}: {name} {controller} ({what})")
        result = run_scenario(scenario, controller=controller)
        if not result.completed:  # Ctrl-C inside the run: stop the whole reproduction
            raise KeyboardInterrupt
        self.run_count += 1
        self.sim_time_s += result.metrics["sim_time_s"]
        self.wall_time_s += result.metrics["wall_time_s"]
        if len(self._results) >= self.keep:
            self._results.pop(next(iter(self._results)))
        self._results[key] = result
        summary = summarize(result)
        summary["fingerprint"] = fingerprint(result)
        self._summaries[key] = summary
        return result

    def summary(self, name: str, controller: str, overrides: dict | None = None) -> dict:
        """Metrics plus the derived figures of `summarize`, for one run (cached)."""
        key = self._key(name, controller, overrides or {})
        if key not in self._summaries:
            self.result(name, controller, overrides)
        return self._summaries[key]

    def seed_summaries(self, name: str, controller: str,
                       overrides: dict | None = None) -> list[dict]:
        """`summary` of the run for each of `self.seeds` (the seed overrides the scenario's)."""
        return [self.summary(name, controller, seeded(overrides, seed)) for seed in self.seeds]

    def over_seeds(self, check: Callable[..., bool], runs: list[tuple[str, str, dict]]
                   ) -> SeedCount:
        """For how many seeds `check(*summaries)` holds, `runs` = (scenario, controller,
        overrides) made once per seed (the summaries passed in that order)."""
        per_seed = [[self.summary(n, c, seeded(o, seed)) for n, c, o in runs]
                    for seed in self.seeds]
        k = sum(bool(check(*summaries)) for summaries in per_seed)
        identical = all(len({summaries[i]["fingerprint"] for summaries in per_seed}) == 1
                        for i in range(len(runs)))
        return SeedCount(k, len(self.seeds), identical)

    def seeds_for(self, check: Callable[[dict], bool], name: str, controller: str,
                  overrides: dict | None = None) -> SeedCount:
        """`over_seeds` for a check on one run."""
        return self.over_seeds(check, [(name, controller, dict(overrides or {}))])


# Sensor readings: the only recorded signals the noise reaches directly (left out of fingerprints).
READINGS = ("hand_force_meas_N", "handle_pos_meas_m", "handle_vel_est_m_per_s",
            "shaft_rate_est_rad_per_s")


def fingerprint(result: RunResult) -> str:
    """A hash of the recording without the sensor readings: two runs with the same fingerprint
    moved, commanded and measured the same (the noise did not reach them)."""
    rec = result.recording
    h = hashlib.sha1()
    for name in rec.names():
        if name not in READINGS:
            h.update(np.ascontiguousarray(rec[name]).tobytes())
    return h.hexdigest()


def seeded(overrides: dict | None, seed: int) -> dict:
    """`overrides` with the noise seed set."""
    return {**(overrides or {}), "seed": seed}


# --------------------------------------------------------------------------------------------
# Measurements computed from a run's recording


def first_contact(result: RunResult) -> dict:
    """The first contact: its time, the inward speed at entry and its peak penetration."""
    rec = result.recording
    pen = rec["penetration_m"]
    inside = np.nonzero(pen > 0.0)[0]
    if not len(inside):
        return {"t_s": math.nan, "speed_m_per_s": math.nan, "penetration_m": 0.0}
    k = int(inside[0])
    t = rec["t_s"]
    n = np.asarray(result.scenario.wall.normal)
    speed = float(-(rec["handle_vel_m_per_s"][k] @ n))
    window = (t >= t[k]) & (t <= t[k] + FIRST_CONTACT_WINDOW_S)
    return {"t_s": float(t[k]), "speed_m_per_s": speed, "penetration_m": float(pen[window].max())}


def steady_contact_mask(result: RunResult) -> np.ndarray:
    """Ticks in contact (δ > 0) later than metrics.SETTLE_S after the first contact."""
    rec = result.recording
    pen = rec["penetration_m"]
    t = rec["t_s"]
    inside = np.nonzero(pen > 0.0)[0]
    if not len(inside):
        return np.zeros(len(pen), dtype=bool)
    return (pen > 0.0) & (t > t[inside[0]] + metrics.SETTLE_S)


def gamma_deg(result: RunResult) -> tuple[np.ndarray, np.ndarray]:
    """(x_m, γ_deg) over in-contact ticks with Fd and Fc both non-zero."""
    rec = result.recording
    fd, fc = rec["desired_force_N"], rec["control_force_N"]
    ok = (rec["penetration_m"] > 0.0) & np.any(fd != 0.0, axis=1) & np.any(fc != 0.0, axis=1)
    return rec["handle_pos_m"][ok, 0], fme.approximation_angle_deg(fd[ok], fc[ok])


def gamma_at(result: RunResult, x_m: float, band_m: float = X_BAND_M) -> float:
    """Median approximation angle over in-contact ticks with |x − x_m| ≤ band_m (nan if none)."""
    x, g = gamma_deg(result)
    sel = np.abs(x - x_m) <= band_m
    return float(np.median(g[sel])) if sel.any() else math.nan


GAMMA_BIN_EDGES_DEG = (0.0, 10.0, 20.0, 40.0)


def tangential_force_by_gamma(result: RunResult, edges_deg=GAMMA_BIN_EDGES_DEG,
                              predicted: bool = False) -> list:
    """Mean tangential hand force (along the travel, N) in steady contact per γ bin.

    γ is the angle between Fd and Fc on the tick, i.e. the geometric approximation angle at the
    handle's position. With `predicted`, the mean of (hand's normal push) · tan γ instead: the
    tangential force of a brake force along Fc whose normal part just balances the hand's push
    (what a stuck brake's reaction, or direct's α Fc with Frn = 0, gives alike).
    """
    rec = result.recording
    tangent = metrics._travel_tangent(result.scenario)
    n = np.asarray(result.scenario.wall.normal)
    fh = rec["hand_force_N"]
    fd, fc = rec["desired_force_N"], rec["control_force_N"]
    mask = steady_contact_mask(result) & np.any(fd != 0.0, axis=1) & np.any(fc != 0.0, axis=1)
    gam = np.full(len(fh), np.nan)
    gam[mask] = fme.approximation_angle_deg(fd[mask], fc[mask])
    value = (-(fh @ n)) * np.tan(np.radians(gam)) if predicted else fh @ tangent
    out = []
    for lo, hi in zip(edges_deg[:-1], edges_deg[1:]):
        sel = mask & (gam >= lo) & (gam < hi)
        out.append(float(value[sel].mean()) if sel.sum() > 20 else math.nan)
    return out


def alpha_in_contact(result: RunResult) -> float:
    """Median α over steady in-contact ticks (nan if none)."""
    sel = steady_contact_mask(result)
    return float(np.median(result.recording["alpha"][sel])) if sel.any() else math.nan


def desired_force_in_contact(result: RunResult) -> float:
    """Median |Fd| over steady in-contact ticks with Fd ≠ 0."""
    fd = np.linalg.norm(result.recording["desired_force_N"], axis=1)
    sel = steady_contact_mask(result) & (fd > 0)
    return float(np.median(fd[sel])) if sel.any() else math.nan


def passivity_trend(result: RunResult) -> dict:
    """The common observer W at the end of the first contact's settling, at mid-run and at the end.

    `growth_J` = W(end) − W(settled); `spread_J` = max − min of W after settling.
    """
    rec = result.recording
    W, t = rec["passivity_J"], rec["t_s"]
    fc = first_contact(result)
    if math.isnan(fc["t_s"]):
        return {"settled_J": math.nan, "final_J": float(W[-1]), "growth_J": math.nan,
                "spread_J": math.nan}
    late = t >= fc["t_s"] + metrics.SETTLE_S
    if not late.any():
        late = t >= fc["t_s"]
    Wl = W[late]
    return {"settled_J": float(Wl[0]), "final_J": float(W[-1]), "growth_J": float(W[-1] - Wl[0]),
            "spread_J": float(Wl.max() - Wl.min())}


def pullout_figures(result: RunResult) -> dict:
    """The force felt while withdrawing from the wall (claim 2), from the recording.

    The withdrawal window runs from the end of the press (`press_duration_s`) until the handle
    is out of the wall and the held virtual-environment sample is zero. In that window:
      peak_pull_N        the largest hand force along the outward normal n (the pull needed);
      pull_impulse_N_s   ∫ max(0, Fh·n) dt (the effort of pulling out);
      brake_work_J       the brakes' physical work (≤ 0; its magnitude: energy taken from the hand);
      flipped_ticks      ticks where the controller's desired force points into the wall
                         (TDPC's damper flipping the sign, paper §3) while Fd ≠ 0;
      engaged_ticks      ticks with a brake commanded while the handle moves outward
                         faster than 1 mm/s (a brake engaged against the operator);
      exit_time_s        the window's length.
    """
    rec = result.recording
    sc = result.scenario
    n = np.asarray(sc.wall.normal)
    t = rec["t_s"]
    fh_n = rec["hand_force_N"] @ n
    v_n = rec["handle_vel_m_per_s"] @ n
    fd = rec["desired_force_N"]
    held = np.any(fd != 0.0, axis=1)
    pen = rec["penetration_m"]
    after = t >= sc.operator.press_duration_s
    if not after.any():
        raise ValueError("the run ends before the withdrawal starts")
    start = int(np.nonzero(after)[0][0])
    out = np.nonzero(after & ~held & (pen <= 0.0))[0]
    end = int(out[0]) if len(out) else len(t) - 1
    win = slice(start, end + 1)
    dt = sc.control_period_s
    flipped = (rec["controller_desired_force_N"][win] @ n < 0.0) & held[win]
    engaged = (rec["brake_command_N_m"][win].max(axis=1) > 1e-3) & (v_n[win] > 1e-3)
    energy = rec["brake_energy_J"]
    return {"peak_pull_N": float(fh_n[win].max()),
            "pull_impulse_N_s": float(np.clip(fh_n[win], 0.0, None).sum() * dt),
            "brake_work_J": float(energy[end] - energy[start]),
            "flipped_ticks": int(flipped.sum()), "engaged_ticks": int(engaged.sum()),
            "exit_time_s": float(t[end] - t[start])}


def unstick_events(result: RunResult, brake: int = 1) -> dict:
    """Brake `brake`'s stuck-to-slip transitions and what the controller did at each.

    Returns {"count", "released": command 0 at the transition, "outside": the held VE sample
    was zero (the handle had left the wall)}. Stuck as in `passive_haptic.analysis.metrics`.
    """
    rec, sc = result.recording, result.scenario
    rate = np.abs(rec["shaft_rate_rad_per_s"][:, brake])
    stuck = ((rate <= sc.device.stick_threshold_rad_per_s)
             & (rec["brake_torque_N_m"][:, brake] > metrics.STUCK_TORQUE_N_M))
    ends = np.nonzero(stuck[:-1] & ~stuck[1:])[0]
    held = np.any(rec["desired_force_N"] != 0.0, axis=1)
    return {"count": int(len(ends)),
            "released": int((rec["brake_command_N_m"][ends, brake] == 0.0).sum()),
            "outside": int((~held[ends]).sum())}


def normal_velocity_estimate_error(result: RunResult) -> dict:
    """Std and 99th percentile of |v_est − v_true| along the wall normal over steady contact
    (m/s): how much encoder quantization and filtering blur the controllers' velocity."""
    rec = result.recording
    n = np.asarray(result.scenario.wall.normal)
    err = (rec["handle_vel_est_m_per_s"] - rec["handle_vel_m_per_s"]) @ n
    sel = steady_contact_mask(result)
    if not sel.any():
        return {"std_m_per_s": math.nan, "p99_m_per_s": math.nan}
    return {"std_m_per_s": float(err[sel].std()),
            "p99_m_per_s": float(np.percentile(np.abs(err[sel]), 99))}


EXIT_LOOKBACK_S = 1.0  # exit_drift: α's rate-limited steps are counted over this before the exit


def exit_drift(result: RunResult) -> dict:
    """What precedes the first exit from the wall after the first contact has settled (claim 4).

    The window runs from the first contact + metrics.SETTLE_S to the first tick with δ ≤ 0 (the
    exit) or to the end of the run. With n the outward wall normal and e = (F/T reading − true
    hand force)·n the F/T noise along n:
      exit_t_s             time of the exit (nan if the handle stays in);
      noise_impulse_min_N_s  the most negative running ∫ e dt over the window (negative: the
                           reading overstates the hand's inward push);
      noise_max_N          the largest |e| of one sample in the window;
      resultant_noise_corr correlation of the commanded normal resultant (Fh + α Fc)·n with e;
      alpha_steps          ticks in the EXIT_LOOKBACK_S before the exit where α rose by the
                           full rate-limit step (0 without an exit);
      step_penetration_max_m  the largest δ at those steps (nan without steps);
      alpha_median         median α over the window;
      start_penetration_m  δ at the window's start;
      exit_speed_m_per_s   mean outward speed over the 100 ms before the exit (nan without).
    """
    rec, sc = result.recording, result.scenario
    n = np.asarray(sc.wall.normal)
    t, pen, alpha = rec["t_s"], rec["penetration_m"], rec["alpha"]
    inside = np.nonzero(pen > 0.0)[0]
    nan = math.nan
    if not len(inside):
        return {"exit_t_s": nan, "noise_impulse_min_N_s": nan, "noise_max_N": nan,
                "resultant_noise_corr": nan, "alpha_steps": 0, "step_penetration_max_m": nan,
                "alpha_median": nan,
                "start_penetration_m": nan, "exit_speed_m_per_s": nan}
    settled = t > t[inside[0]] + metrics.SETTLE_S
    start = int(np.argmax(settled)) if settled.any() else len(t) - 1
    out = np.nonzero(settled & (pen <= 0.0))[0]
    end = int(out[0]) if len(out) else len(t) - 1
    win = slice(start, end + 1)
    e = (rec["hand_force_meas_N"] - rec["hand_force_N"]) @ n
    resultant = (rec["hand_force_N"] + rec["command_force_N"]) @ n
    impulse = np.cumsum(e[win]) * sc.control_period_s
    corr = (float(np.corrcoef(resultant[win], e[win])[0, 1])
            if end - start > 2 and e[win].std() > 0 else nan)
    steps, speed, step_pen = 0, nan, nan
    if len(out):
        step = sc.controller.alpha_rate_limit
        look = (t > t[end] - EXIT_LOOKBACK_S) & (t <= t[end])
        rise = np.diff(alpha, prepend=alpha[0])
        at_step = look & (rise >= step * (1 - 1e-9))
        steps = int(at_step.sum())
        if steps:
            step_pen = float(pen[at_step].max())
        last = (t > t[end] - 0.1) & (t <= t[end])
        speed = float((rec["handle_vel_m_per_s"][last] @ n).mean())
    return {"exit_t_s": float(t[end]) if len(out) else nan,
            "noise_impulse_min_N_s": float(impulse.min()),
            "noise_max_N": float(np.abs(e[win]).max()),
            "resultant_noise_corr": corr, "alpha_steps": steps,
            "step_penetration_max_m": step_pen,
            "alpha_median": float(np.median(alpha[win])),
            "start_penetration_m": float(pen[start]), "exit_speed_m_per_s": speed}


def summarize(result: RunResult) -> dict:
    """A run's metrics plus the derived figures the claims use (no recording kept)."""
    out = dict(result.metrics)
    out["stick2"] = result.metrics["stick_fraction"][1]
    out["reentries"] = max(0, result.metrics["contact_count"] - 1)
    op = result.scenario.operator
    if op.kind == "slide" and op.speed_m_per_s > 0:
        expected = op.speed_m_per_s * result.metrics["sim_time_s"]
        out["travel_ratio"] = result.metrics["tangential_distance_m"] / expected
    if result.scenario.operator.kind == "pullout":
        out.update({f"pullout_{k}": v for k, v in pullout_figures(result).items()})
        return out
    fc = first_contact(result)
    out["first_contact_penetration_m"] = fc["penetration_m"]
    out["contact_speed_m_per_s"] = fc["speed_m_per_s"]
    out["alpha_median_contact"] = alpha_in_contact(result)
    out["fd_median_contact_N"] = desired_force_in_contact(result)
    out["gamma_start_deg"] = gamma_at(result, GAMMA_POINTS_X_M[0])
    out["gamma_end_deg"] = gamma_at(result, GAMMA_POINTS_X_M[1])
    out["tangential_force_by_gamma_N"] = tangential_force_by_gamma(result)
    out["push_tan_gamma_by_gamma_N"] = tangential_force_by_gamma(result, predicted=True)
    out.update({f"passivity_{k}": v for k, v in passivity_trend(result).items()})
    out["exit_drift"] = exit_drift(result)
    return out


def is_smooth(s: dict) -> bool:
    """Claim 4's criterion: few re-entries after the first contact, brake 2 rarely stuck, and
    the handle keeps up with the hand (a jammed handle also has few contacts)."""
    return (s["reentries"] <= SMOOTH_MAX_REENTRIES and s["stick2"] <= STICK2_MAX_SMOOTH
            and s["travel_ratio"] >= MIN_TRAVEL_RATIO)


def is_chatter(s: dict) -> bool:
    """Claim 3's criterion: repeated contact/non-contact and brake 2 stuck much of the time."""
    return s["contact_count"] >= CHATTER_MIN_CONTACTS and s["stick2"] >= STICK2_MIN_CHATTER


def gamma_grows(s: dict) -> bool:
    """Claim 7 over the robustness range: γ grows along +x by at least GAMMA_MIN_GROWTH_DEG from
    under GAMMA_MAX_START_DEG (the exact 3° and 33° belong to the paper's wall only: turning the
    wall turns γ with it)."""
    return (s["gamma_start_deg"] < GAMMA_MAX_START_DEG
            and s["gamma_end_deg"] - s["gamma_start_deg"] >= GAMMA_MIN_GROWTH_DEG)


def gamma_matches(s: dict) -> bool:
    """Claim 7's criterion: γ within GAMMA_TOLERANCE_DEG of the paper's 3° and 33°."""
    return (abs(s["gamma_start_deg"] - GAMMA_PAPER_DEG[0]) <= GAMMA_TOLERANCE_DEG
            and abs(s["gamma_end_deg"] - GAMMA_PAPER_DEG[1]) <= GAMMA_TOLERANCE_DEG)


# --------------------------------------------------------------------------------------------
# Formatting helpers


def _g(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{value:.{digits}g}"


def _table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_g(c) if not isinstance(c, str) else c for c in row) + " |"
              for row in rows]
    return "\n".join(lines)


def _count(checks) -> int:
    """How many of `checks` (bools or SeedCounts) hold."""
    return sum(bool(c) for c in checks)


def _verdict(all_hold: bool, some_hold: bool) -> str:
    return REPRODUCED if all_hold else (PARTLY if some_hold else NOT_REPRODUCED)


# --------------------------------------------------------------------------------------------
# The claims


def fig3_classification(n_directions: int = 720) -> dict:
    """Claim 1 measured on the paper's Fig. 3 configuration (θ = (45°, 90°), l1 = l2, C = I).

    The end-effector moves in −y; every desired-force direction on a circle goes through the
    passive constraint. Returns counts per region and checks on the approximations.
    """
    q = np.radians([45.0, 90.0])
    l = 0.2
    G = fme.force_map(q, l, l, np.eye(2))
    v = np.array([0.0, -0.05])
    shaft_rate = np.linalg.solve(G, v)
    refs = fme.reference_forces(G)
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
        region, Fc, mask = fme.approximate(Fd, G, shaft_rate, np.zeros(2), 1e-9)
        counts[fme.REGION_NAMES[region]] += 1
        if region == fme.REGION_I:
            exact_in_I &= bool(np.allclose(Fc, Fd))
        if region == fme.REGION_II:
            i = int(np.nonzero(mask)[0][0])
            r = refs[f"R{i + 1}+"]
            cross = abs(r[0] * Fc[1] - r[1] * Fc[0]) / (np.linalg.norm(r) * np.linalg.norm(Fc))
            along_single_reference &= bool(cross < 1e-9)
            # The usable reference forces are the two signs of the realizable brake, and the
            # released brake's one that the passive constraint allows: Fc must be the one at the
            # smallest angle to Fd among the forces the realizable brakes can make.
            usable = [refs[f"R{i + 1}+"], refs[f"R{i + 1}-"]]
            angles = [fme.approximation_angle_deg(Fd, u) for u in usable]
            nearest_reference &= bool(
                abs(fme.approximation_angle_deg(Fd, Fc) - min(angles)) < 1e-6)
        shown = region in (fme.REGION_I, fme.REGION_II)
        if Fd @ v > 1e-12:
            fv_positive += 1
            fv_positive_shown += shown
        elif Fd @ v < -1e-12:
            fv_negative += 1
            fv_negative_shown += shown
    return {"counts": counts, "exact_in_I": exact_in_I,
            "along_single_reference": along_single_reference,
            "nearest_reference": nearest_reference,
            "fv_positive": fv_positive, "fv_positive_shown": fv_positive_shown,
            "fv_negative": fv_negative, "fv_negative_shown": fv_negative_shown,
            "G": G, "shaft_rate": shaft_rate, "v": v}


def claim_1(ctx: Context) -> ClaimResult:
    d = fig3_classification()
    share_pos = d["fv_positive_shown"] / d["fv_positive"]
    exact = d["exact_in_I"] and d["along_single_reference"] and d["nearest_reference"]
    literal_ok = share_pos == 0.0
    verdict = REPRODUCED if exact and literal_ok else (PARTLY if exact else NOT_REPRODUCED)
    c = d["counts"]
    expl = ("Region I forces are displayed exactly and region II forces by the single nearest "
            "usable reference force (R2− for the paper's Fd2), as the paper says; ")
    if literal_ok:
        expl += "no force with F·v > 0 gets a non-zero Fc."
    else:
        expl += (f"but under the per-brake passive constraint the testbed uses (SPEC §4, needed "
                 f"by the paper's own direct law) {100 * share_pos:.0f}% of the directions with "
                 "F·v > 0 still get a passive approximation (Fc·v < 0) from the one brake that "
                 "can oppose its shaft; only with the paper's total-power test would none be.")
    details = _table(
        ["region (720 directions of Fd, handle moving −y)", "directions"],
        [["I (exact)", c["I"]], ["II (approximated)", c["II"]], ["active (Fc = 0)", c["active"]]])
    details += "\n\n" + _table(
        ["check", "result"],
        [["Fc = Fd in region I", d["exact_in_I"]],
         ["Fc along one reference force in region II", d["along_single_reference"]],
         ["that reference force is the nearest usable one", d["nearest_reference"]],
         ["directions with F·v > 0 that get Fc ≠ 0", f"{d['fv_positive_shown']} of "
                                                     f"{d['fv_positive']}"],
         ["directions with F·v < 0 that get Fc ≠ 0", f"{d['fv_negative_shown']} of "
                                                     f"{d['fv_negative']}"]])
    return ClaimResult(
        1, "§2, Fig. 3",
        "A desired force in passive region II can only be approximated by the nearest available "
        "reference force; one with F·v > 0 cannot be displayed at all.",
        "`fme.approximate` at θ = (45°, 90°), l1 = l2, C = I, v along −y (Fig. 3), 720 "
        "directions of Fd",
        {"region I/II/active": f"{c['I']}/{c['II']}/{c['active']}",
         "F·v > 0 shown": f"{100 * share_pos:.0f}%"},
        verdict, expl, details, ["fig3_fme.png"], d)


def _tdpc_retards(s_tdpc: dict, s_none: dict) -> bool:
    return s_tdpc["pullout_pull_impulse_N_s"] > 1.05 * s_none["pullout_pull_impulse_N_s"]


def _less_than_tdpc(s_ctrl: dict, s_tdpc: dict) -> bool:
    return s_ctrl["pullout_pull_impulse_N_s"] < 0.95 * s_tdpc["pullout_pull_impulse_N_s"]


def claim_2(ctx: Context) -> ClaimResult:
    rows, values, seed_rows = [], {}, []
    holds_tdpc, holds_proposed = [], {c: [] for c in PROPOSED}
    for name in ("pullout_50hz", "pullout_20hz"):
        for speed in (0.02, 0.05, 0.1):
            over = {"operator.withdraw_speed_m_per_s": speed}
            s = {c: ctx.summary(name, c, over) for c in CONTROLLERS}
            values[(name, speed)] = s
            tdpc = ctx.over_seeds(_tdpc_retards, [(name, "tdpc", over), (name, "none", over)])
            holds_tdpc.append(tdpc)
            counts = [tdpc]
            for c in PROPOSED:
                counts.append(ctx.over_seeds(_less_than_tdpc,
                                             [(name, c, over), (name, "tdpc", over)]))
                holds_proposed[c].append(counts[-1])
            seed_rows.append([name, f"{speed:g}"] + [str(x) for x in counts])
            for c in CONTROLLERS:
                rows.append([name, f"{speed:g}", c, s[c]["pullout_peak_pull_N"],
                             s[c]["pullout_pull_impulse_N_s"],
                             -s[c]["pullout_brake_work_J"] * 1e3, s[c]["pullout_flipped_ticks"],
                             s[c]["pullout_engaged_ticks"]])
    tdpc_ok = all(holds_tdpc)
    direct_ok = all(holds_proposed["direct"])
    indirect_ok = all(holds_proposed["indirect"])
    nominal = values[("pullout_50hz", 0.05)]
    verdict = _verdict(tdpc_ok and direct_ok and indirect_ok,
                       any(holds_tdpc) and (direct_ok or indirect_ok))
    n_seeds = len(ctx.seeds)
    expl = (f"TDPC needs more pulling effort than no control in {_count(holds_tdpc)} of "
            f"{len(holds_tdpc)} cases for all {n_seeds} seeds (its damper flips the desired "
            f"force into the wall, {nominal['tdpc']['pullout_flipped_ticks']} ticks at 50 Hz, "
            f"0.05 m/s, seed 0); direct needs less than TDPC in "
            f"{_count(holds_proposed['direct'])} of {len(holds_tdpc)}, indirect in "
            f"{_count(holds_proposed['indirect'])}: indirect holds α = 1 while the handle is "
            "still (v = 0, Eq. 24's else branch), so after pressing it releases exactly like no "
            "control, through the brake's lag.")
    details = ("Withdrawal window: from the end of the press until the handle is out and the "
               "held VE sample is zero. Pull impulse = ∫ max(0, Fh·n) dt (the effort of "
               "pulling out), brake work = energy the brakes took. Seed 0:\n\n")
    details += _table(["scenario", "withdraw speed [m/s]", "controller", "peak pull [N]",
                       "pull impulse [N·s]", "brake work [mJ]", "flipped-Fd ticks",
                       "brake-engaged outward ticks"], rows)
    details += (f"\n\nFor how many of the {n_seeds} noise seeds each comparison of pull "
                "impulses holds (a case counts only if it holds for all):\n\n")
    details += _table(["scenario", "withdraw speed [m/s]", "tdpc > 1.05 × none",
                       "direct < 0.95 × tdpc", "indirect < 0.95 × tdpc"], seed_rows)
    return ClaimResult(
        2, "§3",
        "The earlier TDPC on a brake device produces a retarding force when the operator pulls "
        "out of the wall; the paper's controllers do not.",
        "`scenarios/pullout_50hz.toml`, `scenarios/pullout_20hz.toml`, withdraw speed 0.02, "
        "0.05, 0.1 m/s, all four controllers",
        {"pull impulse none/tdpc/direct/indirect [mN·s] (50 Hz, 0.05 m/s)":
             "/".join(f"{1e3 * nominal[c]['pullout_pull_impulse_N_s']:.1f}" for c in CONTROLLERS)},
        verdict, expl, details, ["pullout.png"], {"cases": values, "tdpc_ok": tdpc_ok,
                                                  "direct_ok": direct_ok,
                                                  "indirect_ok": indirect_ok})


def _robust_rows(ctx: Context, controller: str, check: Callable[[dict], bool],
                 columns: list[tuple[str, Callable[[dict], Any]]]):
    """Rows over the robustness range: seed-0 figures, then for how many seeds `check` holds
    (`holds` lists those SeedCounts, the beyond-range rows left out)."""
    rows, holds = [], []
    for label, over in robustness_variants(beyond=True):
        s = ctx.summary("plain_wall_50hz", controller, over)
        ok = ctx.seeds_for(check, "plain_wall_50hz", controller, over)
        if "beyond" not in label:
            holds.append(ok)
        rows.append([label] + [f(s) for _, f in columns] + [str(ok)])
    header = ["variant"] + [name for name, _ in columns] + ["holds for seeds"]
    return header, rows, holds


def claim_3(ctx: Context) -> ClaimResult:
    cols = [("contacts", lambda s: s["contact_count"]), ("brake 2 stuck", lambda s: s["stick2"])]
    header, rows, holds = _robust_rows(ctx, "none", is_chatter, cols)
    s20 = ctx.summary("plain_wall_20hz", "none")
    ok20 = ctx.seeds_for(is_chatter, "plain_wall_20hz", "none")
    rows.append(["20 Hz VE (plain_wall_20hz)", s20["contact_count"], s20["stick2"], str(ok20)])
    holds.append(ok20)
    nominal = ctx.summary("plain_wall_50hz", "none")
    verdict = _verdict(all(holds), bool(holds[0]))
    expl = (f"Without control the handle re-enters the wall {nominal['contact_count']} times "
            f"and brake 2 is stuck {100 * nominal['stick2']:.0f}% of the contact time: after "
            "each contact brake 2 saturates and sticks, with brake 2 stuck the handle can only "
            "move perpendicular to link 1, i.e. it leaves the wall at the approximation angle γ "
            f"(criterion: ≥ {CHATTER_MIN_CONTACTS} contacts and brake 2 stuck ≥ "
            f"{100 * STICK2_MIN_CHATTER:.0f}%; holds for all {len(ctx.seeds)} seeds in "
            f"{_count(holds)} of {len(holds)} variants; figures of seed 0).")
    return ClaimResult(
        3, "§5.2",
        "Plain wall, no control: contact and non-contact alternate (points A–D), and brake 2 "
        "sticks during the pull-back.",
        "`passive-haptic run scenarios/plain_wall_50hz.toml --controller none`, and the "
        "robustness range",
        {"contacts": str(nominal["contact_count"]),
         "brake 2 stuck": f"{100 * nominal['stick2']:.0f}%"},
        verdict, expl, "Figures of seed 0; the last column: for how many noise seeds the "
        "criterion holds.\n\n" + _table(header, rows),
        ["plain_wall_paths.png", "plain_wall_signals.png"], {"holds": holds})


# Readings and parameters that claim 4's investigation varies (label, controller overrides).
CLAIM4_VARIANTS = (
    ("defaults (F/T noise 0.05 N)", {}),
    ("F/T noise 0", {"device.ft_noise_N": 0.0}),
    ("F/T noise 0.01 N", {"device.ft_noise_N": 0.01}),
    ("F/T noise 0.02 N", {"device.ft_noise_N": 0.02}),
    ("F/T noise 0.2 N", {"device.ft_noise_N": 0.2}),
    ("alpha_reset = immediate", {"controller.alpha_reset": "immediate"}),
    ("alpha_rate_limit_mode = increase_only",
     {"controller.alpha_rate_limit_mode": "increase_only"}),
    ("alpha_rate_limit_period = brake_response",
     {"controller.alpha_rate_limit_period": "brake_response"}),
    ("increase_only + brake_response", {"controller.alpha_rate_limit_mode": "increase_only",
                                        "controller.alpha_rate_limit_period": "brake_response"}),
    ("direct inward threshold 5 mm/s", {"controller.inward_threshold_m_per_s": 0.005}),
    ("direct inward threshold 10 mm/s", {"controller.inward_threshold_m_per_s": 0.01}),
    ("direct inward threshold 5 mm/s, F/T noise 0.2 N",
     {"controller.inward_threshold_m_per_s": 0.005, "device.ft_noise_N": 0.2}),
    ("direct_reading = literal", {"controller.direct_reading": "literal"}),
    ("direct_reading = literal, F/T noise 0", {"controller.direct_reading": "literal",
                                               "device.ft_noise_N": 0.0}),
    ("stick threshold 0.01 rad/s", {"device.stick_threshold_rad_per_s": 0.01}),
    ("stick threshold 0.2 rad/s", {"device.stick_threshold_rad_per_s": 0.2}),
    ("stick threshold 0.01 rad/s, F/T noise 0", {"device.stick_threshold_rad_per_s": 0.01,
                                                  "device.ft_noise_N": 0.0}),
    ("indirect K = 1e-4", {"controller.K": 1e-4}),
    ("indirect K = 1e-4, alpha_reset = immediate", {"controller.K": 1e-4,
                                                    "controller.alpha_reset": "immediate"}),
)


QUIET_FT = {"device.ft_noise_N": 0.0}
WIDE_INWARD = {"controller.inward_threshold_m_per_s": 0.005}


# Direct's inward-threshold readings measured seed by seed (claim 4): (label, scenario, overrides).
SEED_TABLE_RUNS = (
    ("50 Hz, inward threshold 2 mm/s (default)", "plain_wall_50hz", {}),
    ("50 Hz, inward threshold 5 mm/s", "plain_wall_50hz", WIDE_INWARD),
    ("50 Hz, inward threshold 10 mm/s", "plain_wall_50hz",
     {"controller.inward_threshold_m_per_s": 0.01}),
    ("20 Hz, inward threshold 5 mm/s", "plain_wall_20hz", WIDE_INWARD),
)
# The rows of SEED_TABLE_RUNS whose chattering seeds `exit_drift` examines.
DRIFT_RUNS = SEED_TABLE_RUNS[1:3]


def _drift_text(ctx: Context) -> tuple[str, str]:
    """(table, sentence): what precedes the first exit, per seed, under DRIFT_RUNS (claim 4)."""
    rows, chat, stay = [], [], []
    chat_seeds = set()
    for label, name, over in DRIFT_RUNS:
        for seed in ctx.seeds:
            s = ctx.summary(name, "direct", seeded(over, seed))
            d = s["exit_drift"]
            smooth = is_smooth(s)
            (stay if smooth else chat).append(d)
            if not smooth:
                chat_seeds.add(seed)
            rows.append([label, seed, s["contact_count"], smooth, d["exit_t_s"],
                         d["start_penetration_m"] * 1e3, d["exit_speed_m_per_s"] * 1e3,
                         d["noise_impulse_min_N_s"] * 1e3, d["noise_max_N"], d["alpha_steps"],
                         d["alpha_median"], d["resultant_noise_corr"]])
    table = _table(["reading", "seed", "contacts", "smooth", "first exit [s]",
                    "δ at settling [mm]", "outward speed before exit [mm/s]",
                    "min running F/T-noise impulse [mN·s]", "largest F/T-noise sample [N]",
                    f"full α steps in the {EXIT_LOOKBACK_S:g} s before exit", "median α",
                    "corr((Fh + αFc)·n, noise·n)"], rows)
    exits = [d for d in chat if not math.isnan(d["exit_t_s"])]
    if not exits or not stay:
        return table, ("Every seed behaves alike under these readings, so there is no "
                       "difference between seeds to explain." if not exits else
                       "No seed stays smooth under these readings.")
    corr = [d["resultant_noise_corr"] for d in chat + stay]
    imp_c = [1e3 * d["noise_impulse_min_N_s"] for d in exits]
    imp_s = [1e3 * d["noise_impulse_min_N_s"] for d in stay]
    max_c = max(d["noise_max_N"] for d in exits)
    max_s = [d["noise_max_N"] for d in stay]
    steps = [d["alpha_steps"] for d in exits]
    step_pen = max((d["step_penetration_max_m"] for d in exits if d["alpha_steps"]),
                   default=math.nan)
    pen0 = [1e3 * d["start_penetration_m"] for d in exits]
    speed = [1e3 * d["exit_speed_m_per_s"] for d in exits]
    separated = max(imp_c) < min(imp_s)
    sentence = (
        f"What differs in the seeds where direct still chatters at 5–10 mm/s (seed"
        f"{'s' if len(chat_seeds) > 1 else ''} "
        f"{', '.join(str(x) for x in sorted(chat_seeds))}; figure seed_drift.png), measured on the signals: the commanded "
        f"normal resultant (Fh + αFc)·n is minus the F/T noise along n (correlation "
        f"{min(corr):.2f} to {max(corr):.2f} in every seed): Eq. 14 cancels the measured hand "
        "force, so the command leaves the handle nothing along n but the sensor's error, and "
        "the handle drifts with it. The first exit is then a slow outward drift, not one event: δ "
        f"falls from {min(pen0):.2f}–{max(pen0):.2f} mm to 0 at {min(speed):.1f}–"
        f"{max(speed):.1f} mm/s outward, while the running F/T-noise impulse (the reading "
        f"overstating the hand's push) reaches {min(imp_c):.1f} to {max(imp_c):.1f} mN·s, "
        + (f"against no lower than {min(imp_s):.1f} mN·s in the seeds that stay in; "
           if separated else
           f"overlapping the {min(imp_s):.1f} to {max(imp_s):.1f} mN·s of the seeds that stay in; ")
        + f"no single F/T excursion triggers it (largest sample {max_c:.2f} N, "
        + ("no larger than" if max_c <= max(max_s) else "larger than")
        + f" the {min(max_s):.2f}–{max(max_s):.2f} N of the seeds that stay in), and α "
        + (f"takes no full rate-limit step in the {EXIT_LOOKBACK_S:g} s before the exit"
           if max(steps) == 0 else
           f"takes {min(steps)}–{max(steps)} full rate-limit steps in the {EXIT_LOOKBACK_S:g} s "
           f"before the exit, all at δ ≤ {1e3 * step_pen:.3f} mm, i.e. when the handle is "
           "already at the surface")
        + ".")
    return table, sentence


def claim_4(ctx: Context) -> ClaimResult:
    rows, smooth = [], {c: {} for c in PROPOSED}
    for label, over in CLAIM4_VARIANTS:
        if label.startswith("direct"):
            controllers = ("direct",)
        elif "K =" in label:
            controllers = ("indirect",)
        else:
            controllers = PROPOSED
        for c in controllers:
            s = ctx.summary("plain_wall_50hz", c, over)
            ok = ctx.seeds_for(is_smooth, "plain_wall_50hz", c, over)
            smooth[c][label] = ok
            rows.append([label, c, s["contact_count"], s["stick2"], s["passivity_min_J"],
                         s["alpha_median_contact"], s["steady_penetration_m"] * 1e3,
                         is_smooth(s), str(ok)])
    # Robustness of the two readings under which direct is smooth at the nominal point.
    rob, rob_tables = {}, []
    for name, extra in (("noiseless F/T sensor (`device.ft_noise_N = 0`)", QUIET_FT),
                        ("inward threshold 5 mm/s (`controller.inward_threshold_m_per_s = "
                         "0.005`), default F/T noise", WIDE_INWARD)):
        rob_rows, ok = [], []
        for label, over in robustness_variants():
            s = ctx.summary("plain_wall_50hz", "direct", {**over, **extra})
            count = ctx.seeds_for(is_smooth, "plain_wall_50hz", "direct", {**over, **extra})
            ok.append(count)
            rob_rows.append([label, s["contact_count"], s["stick2"], s["passivity_min_J"],
                             s["steady_penetration_m"] * 1e3, is_smooth(s), str(count)])
        rob[name] = ok
        rob_tables.append(f"Direct with a {name}, over the robustness range (figures of seed "
                          "0):\n\n" + _table(
                              ["variant", "contacts", "brake 2 stuck", "passivity min [J]",
                               "steady penetration [mm]", "smooth (seed 0)",
                               "smooth for seeds"], rob_rows))
    seed_rows = []
    for label, name, over in SEED_TABLE_RUNS:
        cells = []
        for s in ctx.seed_summaries(name, "direct", over):
            cells.append(f"{s['contact_count']}/{s['stick2']:.2f}/{s['passivity_min_J']:.1f}")
        seed_rows.append([label] + cells
                         + [str(ctx.seeds_for(is_smooth, name, "direct", over))])
    drift_table, drift_sentence = _drift_text(ctx)
    d, i = smooth["direct"], smooth["indirect"]
    default = CLAIM4_VARIANTS[0][0]
    verdict = _verdict(d[default].holds and i[default].holds,
                       any(v.holds for v in d.values()) or any(v.holds for v in i.values()))
    nd = ctx.summary("plain_wall_50hz", "direct")
    nq = ctx.summary("plain_wall_50hz", "direct", QUIET_FT)
    nw = ctx.summary("plain_wall_50hz", "direct", WIDE_INWARD)
    ni = ctx.summary("plain_wall_50hz", "indirect")
    rq, rw = (_count(v) for v in rob.values())
    n_rob = len(next(iter(rob.values())))
    wide = d["direct inward threshold 5 mm/s"]
    wider = d["direct inward threshold 10 mm/s"]
    holding = [label for label, v in d.items() if v.holds]
    expl = (f"At the defaults neither proposed controller is smooth (direct "
            f"{nd['contact_count']} contacts, brake 2 stuck {100 * nd['stick2']:.0f}%, smooth "
            f"for {d[default].phrase()}; indirect {ni['contact_count']}, "
            f"{100 * ni['stick2']:.0f}%, {i[default].phrase()}). Direct is smooth "
            f"({nq['contact_count']} contact, brake 2 stuck {100 * nq['stick2']:.0f}%) with a "
            f"noiseless F/T sensor ({d['F/T noise 0'].phrase()}; {rq} of {n_rob} robustness "
            "variants for all seeds)"
            + (", the only reading varied here that holds across seeds" if holding ==
               ["F/T noise 0"] else "")
            + f". With our reading's inward threshold raised from 2 to 5 mm/s it is smooth at "
            f"seed 0 ({nw['contact_count']} contact, steady penetration "
            f"{1e3 * nw['steady_penetration_m']:.1f} mm) but only for {wide.phrase()} "
            f"(10 mm/s: {wider.k} of {wider.n}; over the robustness range {rw} of {n_rob} "
            "variants are smooth for all seeds), so it does not count. "
            "Eq. 14 makes the normal resultant zero, so the handle has no normal stiffness and "
            "drifts under F/T noise; at the default 2 mm/s an inward drift that the velocity "
            "estimate sees above the threshold triggers one +0.01 step of α (about 100 times "
            "the α in use), brake 2 saturates, kicks the handle out and sticks. "
            f"{drift_sentence} Indirect stays at α = 1 whenever v·fc1 ≥ 0 (inward or still) and "
            "chatters like no control in every reading and K tried.")
    details = (f"Criterion (smooth): at most {SMOOTH_MAX_REENTRIES} re-entry after the first "
               f"contact, brake 2 stuck at most {100 * STICK2_MAX_SMOOTH:.0f}% of the contact "
               f"time, and the handle covering at least {100 * MIN_TRAVEL_RATIO:.0f}% of the "
               "hand's travel (not jammed). Scenario `plain_wall_50hz`, one parameter or "
               "reading changed per row; figures of seed 0, the last column for how many "
               "noise seeds the criterion holds.\n\n")
    details += _table(["variant", "controller", "contacts", "brake 2 stuck", "passivity min [J]",
                       "median α in contact", "steady penetration [mm]", "smooth (seed 0)",
                       "smooth for seeds"], rows)
    details += "\n\n" + "\n\n".join(rob_tables)
    details += ("\n\nDirect seed by seed: contacts / brake 2 stuck / passivity min [J] for each "
                "noise seed.\n\n")
    details += _table(["reading"] + [f"seed {seed}" for seed in ctx.seeds]
                      + ["smooth for seeds"], seed_rows)
    details += ("\n\nWhat precedes the first exit from the wall after the first contact has "
                f"settled ({metrics.SETTLE_S:g} s), direct, per seed (`exit_drift`: noise = F/T "
                "reading − true hand force along the outward normal n; the running impulse is "
                "∫ noise dt from settling to the exit, or to the end of the run if the handle "
                "stays in; negative = the reading overstates the hand's push):\n\n")
    details += drift_table
    return ClaimResult(
        4, "§5.2",
        "Direct and indirect control: a smooth path after the first contact, and brake 2 does "
        "not stick.",
        "`plain_wall_50hz` with `--controller direct` / `indirect`, readings of SPEC §5 and "
        f"sensor noise varied, seeds {ctx.seeds[0]}–{ctx.seeds[-1]}",
        {"contacts direct/indirect": f"{nd['contact_count']}/{ni['contact_count']}",
         "direct, noiseless F/T": f"{nq['contact_count']} contact, stuck "
                                  f"{100 * nq['stick2']:.0f}%, smooth for "
                                  f"{d['F/T noise 0'].phrase()}",
         "direct, inward threshold 5 mm/s": f"{nw['contact_count']} contact, stuck "
                                            f"{100 * nw['stick2']:.0f}% at seed 0; smooth for "
                                            f"{wide.phrase()}"},
        verdict, expl, details, ["plain_wall_paths.png", "plain_wall_signals.png",
                                 "ft_noise.png", "seed_drift.png"],
        {"smooth": smooth, "robust": rob})


def claim_5(ctx: Context) -> ClaimResult:
    tc = brake_time_constant_study(ctx)
    sp = contact_speed_study(ctx)
    curves = tc["curves"]
    default_curves = [k for k in curves if k[1] == DEFAULT_BRAKE_MAX_N_M]
    faster_brake = all(all(b > a for a, b in zip(curves[k], curves[k][1:]))
                       for k in default_curves)
    order = np.argsort(sp["speed_m_per_s"])
    pen_sorted = np.asarray(sp["penetration_m"])[order]
    slower_approach = bool(np.all(np.diff(pen_sorted) > 0))
    pen50 = curves[(50, DEFAULT_BRAKE_MAX_N_M)]
    brake_span = pen50[-1] - pen50[0]
    rates = tc["rates"]
    rate_span = max(rates.values()) - min(rates.values())
    brake_dominates = brake_span > rate_span
    verdict = _verdict(faster_brake and slower_approach and brake_dominates,
                       faster_brake or slower_approach)
    weak = curves[(50, WEAK_BRAKE_MAX_N_M)]
    expl = (f"A faster brake and a slower approach both reduce the first-contact penetration "
            f"(no control, averaged over the VE sampling phase: {1e3 * pen50[-1]:.2f} mm at "
            f"τ = {TIME_CONSTANTS_S[-1] * 1e3:.0f} ms → {1e3 * pen50[0]:.2f} mm at "
            f"{TIME_CONSTANTS_S[0] * 1e3:.0f} ms; {1e3 * pen_sorted[-1]:.2f} mm at "
            f"{sp['speed_m_per_s'][order[-1]]:.3f} m/s → {1e3 * pen_sorted[0]:.2f} mm at "
            f"{sp['speed_m_per_s'][order[0]]:.3f} m/s), but the brake's response is not what "
            f"makes it deep here: τ changes it by {1e3 * brake_span:.2f} mm while the VE rate "
            f"changes it by {1e3 * rate_span:.2f} mm (20→1000 Hz), because the modelled brake "
            f"(1 N·m, ×4 reduction) is far stronger than the 3 N hand; with a "
            f"{WEAK_BRAKE_MAX_N_M:g} N·m brake τ matters ({1e3 * weak[0]:.2f} → "
            f"{1e3 * weak[-1]:.2f} mm over 5–40 ms).")
    header = ["τ [ms]"] + [f"{r} Hz VE, {m:g} N·m [mm]" for r, m in curves]
    rows = [[f"{t * 1e3:g}"] + [curves[k][i] * 1e3 for k in curves]
            for i, t in enumerate(TIME_CONSTANTS_S)]
    details = (f"First-contact penetration: max δ within {FIRST_CONTACT_WINDOW_S * 1e3:.0f} ms "
               f"of the first contact, no control (direct and indirect use α = 1 until then), "
               f"averaged over {len(PHASE_OFFSETS_M)} start positions "
               f"{1e3 * PHASE_OFFSETS_M[0]:g}–{1e3 * PHASE_OFFSETS_M[-1]:g} mm apart so the "
               "phase of the VE sampling at the crossing averages out (at 50 Hz one start "
               "position alone moves it by ±0.4 mm). The brake lag's time constant τ is set "
               "directly (`brake_response_reading = time_constant`).\n\n")
    details += _table(header, rows)
    details += ("\n\nThe three readings of the paper's \"response time about 20 ms\" "
                "(50 Hz VE, 1 N·m):\n\n")
    details += _table(["reading", "τ [ms]", "first-contact penetration [mm]"],
                      [[r, t * 1e3, p * 1e3] for r, t, p in tc["readings"]])
    details += "\n\nvs the VE update rate (default brake):\n\n"
    details += _table(["VE rate [Hz]", "first-contact penetration [mm]"],
                      [[r, p * 1e3] for r, p in rates.items()])
    details += ("\n\nvs the contact speed (50 Hz VE, default brake; a slower approach by a "
                "more damped hand, `operator.damping_N_s_per_m`):\n\n")
    details += _table(["hand damping [N·s/m]", "contact speed [m/s]",
                       "first-contact penetration [mm]"],
                      [[b, v, p * 1e3] for b, v, p in zip(sp["damping"], sp["speed_m_per_s"],
                                                          sp["penetration_m"])])
    return ClaimResult(
        5, "§5.2",
        "The first contact penetrates deeply because of the brake's response time; a faster "
        "brake or a slower approach reduces it.",
        "`plain_wall_50hz` (no control), brake time constant 5–40 ms at 50 and 1000 Hz VE, "
        "hand damping 10–80 N·s/m (contact speed), VE rate 20–1000 Hz",
        {"penetration τ = 5 → 40 ms [mm]": f"{1e3 * pen50[0]:.2f} → {1e3 * pen50[-1]:.2f}",
         "penetration 1000 → 20 Hz VE [mm]": f"{1e3 * rates[1000]:.2f} → {1e3 * rates[20]:.2f}"},
        verdict, expl, details, ["brake_time_constant.png", "contact_speed.png"],
        {"faster_brake": faster_brake, "slower_approach": slower_approach,
         "brake_dominates": brake_dominates})


def claim_6(ctx: Context) -> ClaimResult:
    rows, ok = [], {}
    for c in PROPOSED:
        for label, over in (("defaults", {}), ("F/T noise 0", {"device.ft_noise_N": 0.0})):
            s = ctx.summary("plain_wall_50hz", c, over)
            near = ctx.seeds_for(lambda x: x["alpha_median_contact"] < ALPHA_NEAR_ZERO,
                                 "plain_wall_50hz", c, over)
            ok[(c, label)] = near
            rows.append([c, label, s["alpha_median_contact"], s["alpha_mean"],
                         s["fd_median_contact_N"], str(near)])
    fd_default = ctx.summary("plain_wall_50hz", "direct")["fd_median_contact_N"]
    direct_ok = ok[("direct", "defaults")].holds and ok[("direct", "F/T noise 0")].holds
    indirect_ok = ok[("indirect", "defaults")].holds
    verdict = _verdict(direct_ok and indirect_ok, direct_ok or indirect_ok)
    sd = ctx.summary("plain_wall_50hz", "direct")
    si = ctx.summary("plain_wall_50hz", "indirect")
    expl = (f"Direct's α in steady contact has median {sd['alpha_median_contact']:.2g} against "
            f"|Fd| ≈ {fd_default:.2g} N and hand forces ≤ 3 N, as the paper says (below "
            f"{ALPHA_NEAR_ZERO:g} for {ok[('direct', 'defaults')].phrase()}); indirect's "
            f"median is {si['alpha_median_contact']:.2g} with K = 1 W·J: Eq. 24 gives α = 1 "
            "whenever the handle is still or moving in, and its value otherwise scales with K, "
            "which the paper does not give (see the K study).")
    details = _table(["controller", "variant", "median α in steady contact", "α mean (Fd ≠ 0)",
                      "median |Fd| [N]", f"median α < {ALPHA_NEAR_ZERO:g} for seeds"], rows)
    return ClaimResult(
        6, "§5.2",
        "α stays near zero during contact (desired forces of order 1e4 N against hand forces "
        "under 3 N).",
        "`plain_wall_50hz` with `--controller direct` / `indirect`",
        {"median α direct/indirect": f"{sd['alpha_median_contact']:.2g}/"
                                     f"{si['alpha_median_contact']:.2g}",
         "median |Fd| [N]": f"{fd_default:.3g}"},
        verdict, expl, details, ["plain_wall_signals.png", "indirect_gain.png"],
        {k: v.holds for k, v in ok.items()})


def claim_7(ctx: Context) -> ClaimResult:
    cols = [("γ near x = 0.06 m [°]", lambda s: s["gamma_start_deg"]),
            ("γ near x = 0.17 m [°]", lambda s: s["gamma_end_deg"]),
            ("γ min..max [°]", lambda s: f"{s['approx_angle_deg_min']:.1f}.."
                                         f"{s['approx_angle_deg_max']:.1f}"),
            ("within ±3° of 3° / 33°", gamma_matches)]
    header, rows, holds = _robust_rows(ctx, "none", gamma_grows, cols)
    header[-1] = "grows ≥ 20° from < 8°, for seeds"
    s = ctx.summary("plain_wall_50hz", "none")
    match = ctx.seeds_for(gamma_matches, "plain_wall_50hz", "none")
    verdict = _verdict(match.holds and all(holds), match.holds or any(holds))
    expl = (f"γ grows along +x from {s['gamma_start_deg']:.1f}° near x = 0.06 m to "
            f"{s['gamma_end_deg']:.1f}° near x = 0.17 m (paper: 3° and 33°; criterion ±"
            f"{GAMMA_TOLERANCE_DEG:g}°, met for {match.phrase()}) and grows over the whole "
            f"robustness range ({_count(holds)} of {len(holds)} variants for all seeds), but by "
            "construction: the geometry (link lengths, base offset, coupled C) was calibrated to these numbers (SPEC §2), so this "
            "confirms the calibration, not the paper independently.")
    return ClaimResult(
        7, "§5.2",
        "The approximation angle grows along +x, from about 3° to about 33°.",
        "`passive-haptic run scenarios/plain_wall_50hz.toml --controller none`, γ median over "
        f"contact ticks within ±{X_BAND_M * 1e3:g} mm of each x",
        {"γ at 0.06 / 0.17 m": f"{s['gamma_start_deg']:.1f}° / {s['gamma_end_deg']:.1f}°"},
        verdict, expl, _table(header, rows), ["approximation_angle.png"],
        {"holds": holds, "matches": match.holds})


def tangential_grows(s: dict) -> bool:
    """Claim 8, first part: the mean tangential hand force rises from γ bin to γ bin."""
    finite = [x for x in s["tangential_force_by_gamma_N"] if not math.isnan(x)]
    return len(finite) >= 2 and all(b > a for a, b in zip(finite, finite[1:]))


def tangential_less(s: dict, s_none: dict) -> bool:
    """Claim 8, second part: smaller than without control in every γ bin both runs fill."""
    pairs = [(a, b) for a, b in zip(s["tangential_force_by_gamma_N"],
                                    s_none["tangential_force_by_gamma_N"])
             if not (math.isnan(a) or math.isnan(b))]
    return bool(pairs) and all(a < b for a, b in pairs)


def claim_8(ctx: Context) -> ClaimResult:
    rows, grows, less = [], {}, {}
    variants = (("defaults", {}), ("F/T noise 0", QUIET_FT))
    for label, over in variants:
        for c in ("none",) + PROPOSED:
            s = ctx.summary("plain_wall_50hz", c, over)
            f = s["tangential_force_by_gamma_N"]
            grows[(c, label)] = ctx.seeds_for(tangential_grows, "plain_wall_50hz", c, over)
            if c != "none":
                less[(c, label)] = ctx.over_seeds(tangential_less, [
                    ("plain_wall_50hz", c, over), ("plain_wall_50hz", "none", over)])
            rows.append([label, c] + [f"{a:.3g} ({b:.3g})" for a, b in
                                      zip(f, s["push_tan_gamma_by_gamma_N"])]
                        + [str(grows[(c, label)]), str(less.get((c, label), "—"))])
    grow_ok = grows[("none", "defaults")].holds
    less_ok = list(less.values())
    verdict = _verdict(grow_ok and all(less_ok), grow_ok or any(less_ok))
    s_none = ctx.summary("plain_wall_50hz", "none")
    f_none, p_none = s_none["tangential_force_by_gamma_N"], s_none["push_tan_gamma_by_gamma_N"]
    f_dq = ctx.summary("plain_wall_50hz", "direct", QUIET_FT)["tangential_force_by_gamma_N"]
    by_bin = " / ".join(_g(x) for x in f_none)
    expl = (f"The tangential hand force grows with γ (no control {by_bin}"
            f" N over the γ bins 0–10°, 10–20°, 20–40°; "
            f"{grows[('none', 'defaults')].phrase()}), but it is not smaller under the "
            f"proposed controllers (direct, noiseless F/T: {' / '.join(_g(x) for x in f_dq)} N; "
            f"smaller for all seeds in {_count(less_ok)} of {len(less_ok)} cases): it follows the "
            f"hand's normal push × tan γ ({' / '.join(_g(x) for x in p_none)} N) for every controller, because "
            "a brake force is a reaction — a stuck brake 2 pushes back only as hard as the hand "
            "pushes, not with the commanded |Fc| — so the paper's |Fc| sin γ > |α Fc| sin γ "
            "comparison does not apply to the force actually felt.")
    details = ("Mean tangential hand force along +x in steady contact, binned by the "
               "approximation angle γ of the tick; in brackets the mean of the hand's normal "
               "push × tan γ over the same ticks [N] (seed 0); the last two columns: for how "
               "many noise seeds each part holds:\n\n")
    details += _table(["variant", "controller", "γ 0–10°", "γ 10–20°", "γ 20–40°",
                       "grows with γ", "less than none"], rows)
    return ClaimResult(
        8, "§5.2, §6",
        "The retarding tangential hand force grows with the approximation angle, and is smaller "
        "under the proposed controllers than without control.",
        "`plain_wall_50hz`, hand force along +x binned by γ, all controllers",
        {"Fh,t by γ bin, none [N]": " / ".join(_g(x, 2) for x in f_none)},
        verdict, expl, details, ["tangential_force.png"],
        {"grows": {k: v.holds for k, v in grows.items()},
         "less": {k: v.holds for k, v in less.items()}})


# (label, overrides, controllers) for claims 9 and 10: the defaults and the two readings under
# which direct is smooth (claim 4); the inward threshold is a key of direct only.
PASSIVITY_VARIANTS = (
    ("defaults", {}, ("none",) + PROPOSED),
    ("F/T noise 0", QUIET_FT, ("none",) + PROPOSED),
    ("inward threshold 5 mm/s", WIDE_INWARD, ("direct",)),
)


def claim_9(ctx: Context) -> ClaimResult:
    rows = []
    checks, nonneg = {}, {}
    for name in ("plain_wall_50hz", "plain_wall_20hz"):
        for label, over, controllers in PASSIVITY_VARIANTS:
            for c in controllers:
                s = ctx.summary(name, c, over)
                ok = ctx.seeds_for(lambda x: x["passivity_min_J"] >= 0, name, c, over)
                rows.append([name, label, c, s["passivity_min_J"], s["passivity_final_J"],
                             s["passivity_growth_J"], s["passivity_spread_J"], str(ok)])
                checks[(name, label, c)] = s
                nonneg[(name, label, c)] = ok
    none_neg = all(v.k == 0 for k, v in nonneg.items() if k[2] == "none")
    direct_nonneg = {k: v for k, v in nonneg.items() if k[2] == "direct"}
    indirect_nonneg = {k: v for k, v in nonneg.items() if k[2] == "indirect"}
    direct_grows = {k: v["passivity_growth_J"] > 0 for k, v in checks.items() if k[2] == "direct"}
    parts = [none_neg, all(direct_nonneg.values()), all(indirect_nonneg.values())]
    verdict = _verdict(all(parts), any(parts))
    sd = checks[("plain_wall_50hz", "defaults", "direct")]
    sq = checks[("plain_wall_50hz", "F/T noise 0", "direct")]
    si = checks[("plain_wall_50hz", "defaults", "indirect")]
    sn = checks[("plain_wall_50hz", "defaults", "none")]
    nonneg_labels = {k[1] for k, v in direct_nonneg.items() if v and k[0] == "plain_wall_50hz"}
    wide = [direct_nonneg[(r, "inward threshold 5 mm/s", "direct")]
            for r in ("plain_wall_50hz", "plain_wall_20hz")]
    grows_text = ("and grows after the first contact" if sq["passivity_growth_J"] > 0.01 else
                  "but does not grow after the first contact (growth "
                  f"{sq['passivity_growth_J']:.2g} J: with the normal resultant zero the handle "
                  "hardly moves along n, so nothing enters the observer)")
    n_seeds = len(ctx.seeds)
    expl = (f"Without control the observer goes negative (min {sn['passivity_min_J']:.3g} J at "
            f"50 Hz; negative for {'all' if none_neg else 'not all'} {n_seeds} seeds at both "
            f"rates), as the paper says; direct stays ≥ 0 for all seeds only with "
            f"{' or with '.join(sorted(nonneg_labels)) or 'no variant tried'} "
            f"(min {sq['passivity_min_J']:.3g} J) {grows_text}; with the inward threshold at "
            f"5 mm/s it stays ≥ 0 for {wide[0].phrase()} at 50 Hz and {wide[1].phrase()} at "
            f"20 Hz, and with the default 0.05 N noise it goes to {sd['passivity_min_J']:.3g} J "
            f"(≥ 0 for {direct_nonneg[('plain_wall_50hz', 'defaults', 'direct')].phrase()}); "
            f"indirect goes negative (min {si['passivity_min_J']:.3g} J): the chatter its "
            "α = 1 branch leaves in place is what drives the observer negative.")
    details = ("The common observer W (SPEC §5: ≥ 0 passive), computed alike for every "
               "controller. Growth = W(end) − W(first contact + "
               f"{metrics.SETTLE_S:g} s); spread = max − min of W after that. Figures of "
               "seed 0; the last column: for how many noise seeds W never goes negative.\n\n")
    details += _table(["scenario", "variant", "controller", "min [J]", "final [J]",
                       "growth [J]", "spread [J]", "min ≥ 0 for seeds"], rows)
    return ClaimResult(
        9, "§5.2, §6",
        "Passivity: negative at times without control; never negative with direct or indirect; "
        "growing over time with direct; held near a constant with indirect.",
        "`plain_wall_50hz`, `plain_wall_20hz`, all controllers, F/T noise 0.05 N and 0, "
        f"seeds {ctx.seeds[0]}–{ctx.seeds[-1]}",
        {"min W none/direct/indirect [J]": f"{sn['passivity_min_J']:.3g}/"
                                           f"{sd['passivity_min_J']:.3g}/"
                                           f"{si['passivity_min_J']:.3g}"},
        verdict, expl, details, ["passivity.png"],
        {"none_negative": none_neg,
         "direct_nonnegative": {k: v.holds for k, v in direct_nonneg.items()},
         "indirect_nonnegative": {k: v.holds for k, v in indirect_nonneg.items()},
         "direct_grows": direct_grows})


def improvement(s_ctrl: dict, s_none: dict) -> bool:
    """Claim 10's criterion: at most half the contacts of no control, the handle not jammed, and a
    higher passivity minimum."""
    return (s_ctrl["contact_count"] <= IMPROVEMENT_CONTACT_RATIO * s_none["contact_count"]
            and s_ctrl["travel_ratio"] >= MIN_TRAVEL_RATIO
            and s_ctrl["passivity_min_J"] > s_none["passivity_min_J"])


def _rates_text(flags) -> str:
    return " and ".join(r for r, ok in zip(("50 Hz", "20 Hz"), flags) if ok) or "neither rate"


def claim_10(ctx: Context) -> ClaimResult:
    rows, better = [], {}
    for rate_name in ("plain_wall_50hz", "plain_wall_20hz"):
        for label, over, controllers in PASSIVITY_VARIANTS:
            sn = ctx.summary(rate_name, "none", over)
            for c in (c for c in controllers if c != "none"):
                s = ctx.summary(rate_name, c, over)
                ok = ctx.over_seeds(improvement, [(rate_name, c, over), (rate_name, "none", over)])
                better[(rate_name, label, c)] = ok
                rows.append([rate_name, label, c, f"{s['contact_count']} vs {sn['contact_count']}",
                             f"{s['passivity_min_J']:.3g} vs {sn['passivity_min_J']:.3g}",
                             improvement(s, sn), str(ok)])
    defaults = [v for k, v in better.items() if k[1] == "defaults"]
    verdict = _verdict(all(defaults), any(better.values()))
    rates = ("plain_wall_50hz", "plain_wall_20hz")
    direct_quiet = [better[(r, "F/T noise 0", "direct")] for r in rates]
    indirect_quiet = [better[(r, "F/T noise 0", "indirect")] for r in rates]
    direct_wide = [better[(r, "inward threshold 5 mm/s", "direct")] for r in rates]
    indirect_any = [any(v for k, v in better.items() if k[0] == r and k[2] == "indirect")
                    for r in rates]
    expl = (f"Criterion: at most half the contacts of no control and a higher passivity minimum, "
            f"for every seed. At the defaults it holds in {_count(defaults)} of {len(defaults)} "
            "controller × rate cases (the smaller passivity deficit of direct and indirect mostly "
            "comes with as many contacts); direct with a noiseless F/T sensor improves at "
            f"{_rates_text(direct_quiet)} (seed-independent: "
            f"{direct_quiet[0].phrase()} at 50 Hz); with the inward threshold at 5 mm/s it "
            f"improves for {direct_wide[0].phrase()} at 50 Hz and {direct_wide[1].phrase()} at "
            f"20 Hz, so it counts at {_rates_text(direct_wide)} only; indirect improves at "
            f"{_rates_text(indirect_any)} in any variant (noiseless F/T: "
            f"{_rates_text(indirect_quiet)}); see the update-rate study for 20–1000 Hz.")
    details = ("Figures of seed 0; the last column: for how many noise seeds the criterion "
               "holds.\n\n")
    details += _table(["scenario", "variant", "controller", "contacts (vs none)",
                       "passivity min [J] (vs none)", "improves (seed 0)", "improves for seeds"],
                      rows)
    return ClaimResult(
        10, "§6",
        "The improvement holds for both virtual-environment update rates (50 Hz and 20 Hz).",
        "`plain_wall_50hz`, `plain_wall_20hz`; update-rate study 20, 50, 100, 1000 Hz; seeds "
        f"{ctx.seeds[0]}–{ctx.seeds[-1]}",
        {"improves at defaults for all seeds": f"{_count(defaults)}/{len(defaults)}"},
        verdict, expl, details, ["update_rate.png"], {k: v.holds for k, v in better.items()})


def indirect_alpha_ignores_hand_force_magnitude(samples: int = 200, seed: int = 0) -> bool:
    """Claim 11, at the controller: Indirect.alpha() gives the same α whatever Fh's magnitude.

    Random states are fed twice to two fresh controllers, once with the F/T reading scaled by
    a random positive factor (same signs); the α sequences must be identical.
    """
    from types import SimpleNamespace

    from passive_haptic.control.controllers import ControlState
    from passive_haptic.control.controllers.indirect import Indirect
    from passive_haptic.scenario.schema import CONTROLLER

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


def claim_11(ctx: Context) -> ClaimResult:
    unit_ok = indirect_alpha_ignores_hand_force_magnitude()
    rows, same = [], []
    ref = ctx.result("plain_wall_50hz", "indirect", {"device.ft_noise_N": 0.0})
    alpha_ref = ref.recording["alpha"].copy()
    for noise in FT_CLAIM11:
        r = ctx.result("plain_wall_50hz", "indirect", {"device.ft_noise_N": noise})
        diff = float(np.max(np.abs(r.recording["alpha"] - alpha_ref)))
        s = ctx.summary("plain_wall_50hz", "indirect", {"device.ft_noise_N": noise})
        rd = ctx.summary("plain_wall_50hz", "direct", {"device.ft_noise_N": noise})
        seeds = ctx.over_seeds(_same_run, [("plain_wall_50hz", "indirect",
                                             {"device.ft_noise_N": noise}),
                                            ("plain_wall_50hz", "indirect", QUIET_FT)])
        direct_seeds = ctx.over_seeds(_same_run, [("plain_wall_50hz", "direct",
                                                   {"device.ft_noise_N": noise}),
                                                  ("plain_wall_50hz", "direct", QUIET_FT)])
        same.append(seeds)
        rows.append([noise, s["contact_count"], s["passivity_min_J"], diff, str(seeds),
                     rd["contact_count"], rd["passivity_min_J"], str(direct_seeds)])
    low = same[:2]
    verdict = (REPRODUCED if unit_ok and all(low) else (PARTLY if unit_ok else NOT_REPRODUCED))
    high = same[2:]
    expl = ("The indirect α law reads no F/T magnitude (scaling the reading leaves α "
            f"unchanged: {'yes' if unit_ok else 'no'}), and the whole indirect run is "
            f"unchanged by F/T noise up to 0.05 N ({'yes' if all(low) else 'no'}: "
            f"for {low[-1].k} of {low[-1].n} seeds); at larger noise ("
            + ", ".join(f"{v:g} N: unchanged for {h.k} of {h.n} seeds"
                        for v, h in zip(FT_CLAIM11[2:], high))
            + ") only the "
            "stick-mode signs of the passive constraint can flip, while direct's run changes "
            "with any noise.")
    details = ("Seed 0, except the columns \"unchanged for seeds\": for how many noise seeds "
               "the run (all recorded signals but the sensor readings) is identical to the "
               "noiseless one.\n\n")
    details += _table(["F/T noise [N]", "indirect contacts", "indirect passivity min [J]",
                       "max |Δα| vs noiseless", "indirect unchanged for seeds",
                       "direct contacts", "direct passivity min [J]",
                       "direct unchanged for seeds"], rows)
    return ClaimResult(
        11, "§4.2",
        "The indirect method needs no force magnitude from the F/T sensor, only the signs that "
        "pick the reference force.",
        "`Indirect.alpha` with scaled F/T readings; `plain_wall_50hz` indirect with F/T noise "
        "0–1 N",
        {"α unchanged by Fh scaling": "yes" if unit_ok else "no"},
        verdict, expl, details, ["ft_noise.png"],
        {"unit_ok": unit_ok, "same": [x.holds for x in same]})


def _velocity_degrades(base: dict, worst: dict) -> bool:
    """Claim 12: the indirect run at the largest velocity noise is worse than without noise."""
    return (worst["travel_ratio"] < MIN_TRAVEL_RATIO <= base["travel_ratio"]
            or worst["passivity_min_J"] < base["passivity_min_J"]
            or worst["contact_count"] > base["contact_count"])


def _jam_noise(series: list[dict]) -> float | None:
    """The smallest velocity noise of VELOCITY_NOISES at which the handle jams (None: never)."""
    return min((v for v, s in zip(VELOCITY_NOISES, series)
                if s["travel_ratio"] < MIN_TRAVEL_RATIO), default=None)


def claim_12(ctx: Context) -> ClaimResult:
    study = velocity_noise_study(ctx)
    s = study["summary"]
    v0, vmax = VELOCITY_NOISES[0], VELOCITY_NOISES[-1]
    base, worst = s[v0]["indirect"], s[vmax]["indirect"]
    key = "device.velocity_noise_rad_per_s"
    runs = ([("plain_wall_50hz", "indirect", {key: v}) for v in VELOCITY_NOISES]
            + [("plain_wall_50hz", "none", {key: v}) for v in VELOCITY_NOISES])
    m = len(VELOCITY_NOISES)
    high = [i for i, v in enumerate(VELOCITY_NOISES) if v >= 0.2]

    def degrades_of(*ss):
        return _velocity_degrades(ss[0], ss[m - 1])

    def same_of(*ss):
        return all(ss[i]["travel_ratio"] == ss[m + i]["travel_ratio"] for i in high)

    degrades = ctx.over_seeds(degrades_of, runs)
    same_as_none = ctx.over_seeds(same_of, runs)
    specific = ctx.over_seeds(lambda *ss: degrades_of(*ss) and not same_of(*ss), runs)
    verdict = REPRODUCED if specific else (PARTLY if degrades else NOT_REPRODUCED)
    jam = _jam_noise([s[v]["indirect"] for v in VELOCITY_NOISES])
    seed_rows = []
    jams = []
    for seed in ctx.seeds:
        ind = [ctx.summary(n, c, seeded(o, seed)) for n, c, o in runs[:m]]
        non = [ctx.summary(n, c, seeded(o, seed)) for n, c, o in runs[m:]]
        jams.append(_jam_noise(ind))
        seed_rows.append([seed, _g(jams[-1]) if jams[-1] is not None else "none",
                          _g(_jam_noise(non)) if _jam_noise(non) is not None else "none",
                          100 * ind[-1]["travel_ratio"], degrades_of(*ind, *non),
                          same_of(*ind, *non)])
    found = [j for j in jams if j is not None]
    jam_text = (f"{min(found):g}–{max(found):g}" if found and min(found) != max(found)
                else (f"{found[0]:g}" if found else ""))
    expl = (f"Velocity noise does degrade the indirect run ({degrades.phrase()}), but not "
            f"through its α law: from {jam_text} rad/s on (over the seeds) the noisy shaft "
            "rates make the passive constraint pick region I now and then, brake 1 engages too "
            f"and the handle jams (it covers {100 * worst['travel_ratio']:.0f}% of the hand's "
            f"travel at {vmax:g} rad/s, against {100 * base['travel_ratio']:.0f}% without noise, "
            f"seed 0), and no control jams identically (same travel as no control from 0.2 "
            f"rad/s for {same_as_none.phrase()}); below that the indirect run is as chattering "
            "as without noise (its few contacts and W ≥ 0 at high noise are the jam, not "
            "smoothness)."
            if found else
            "Velocity noise up to the largest level tried does not stop the handle, and the "
            "indirect run changes no more than no control's.")
    rows = [[f"{v:g}"] + [s[v][c][m_] for c in ("none", "direct", "indirect")
                          for m_ in ("contact_count", "travel_ratio", "passivity_min_J")]
            for v in VELOCITY_NOISES]
    details = ("Travel = handle displacement along the wall / the hand reference's travel "
               "(< 0.8: jammed). Seed 0:\n\n")
    details += _table(["velocity noise [rad/s]", "none contacts", "none travel",
                       "none W min [J]", "direct contacts", "direct travel", "direct W min [J]",
                       "indirect contacts", "indirect travel", "indirect W min [J]"], rows)
    details += "\n\nSeed by seed (the velocity noise is drawn from the seed):\n\n"
    details += _table(["seed", "indirect jams from [rad/s]", "none jams from [rad/s]",
                       f"indirect travel at {vmax:g} rad/s [%]", "indirect degraded",
                       "indirect travel = none's from 0.2 rad/s"], seed_rows)
    return ClaimResult(
        12, "§6",
        "Velocity noise degrades the indirect method.",
        "`plain_wall_50hz`, `device.velocity_noise_rad_per_s` 0–1 rad/s, seeds "
        f"{ctx.seeds[0]}–{ctx.seeds[-1]}",
        {"indirect travel, noise 0 → max": f"{100 * base['travel_ratio']:.0f}% → "
                                           f"{100 * worst['travel_ratio']:.0f}%",
         "degraded for": degrades.phrase()},
        verdict, expl, details, ["velocity_noise.png"],
        {"degrades": degrades.holds, "same_as_none": same_as_none.holds, "jam_noise": jam,
         "jam_noise_by_seed": jams})


CLAIMS: tuple[Callable[[Context], ClaimResult], ...] = (
    claim_1, claim_2, claim_3, claim_4, claim_5, claim_6, claim_7, claim_8, claim_9, claim_10,
    claim_11, claim_12)


# --------------------------------------------------------------------------------------------
# Sensitivity studies (each cached on the context; figures drawn from their data)

UPDATE_RATES_HZ = (20, 50, 100, 1000)
TIME_CONSTANTS_S = (0.005, 0.010, 0.020, 0.030, 0.040)
HAND_DAMPINGS = (10.0, 20.0, 40.0, 80.0)
PHASE_OFFSETS_M = tuple(0.0004 * i for i in range(8))  # 8 starts, 0.4 mm apart
FIRST_CONTACT_RUN_S = 0.6
DEFAULT_BRAKE_MAX_N_M = 1.0
WEAK_BRAKE_MAX_N_M = 0.1
K_VALUES = (1e-6, 1e-4, 1e-2, 1.0, 1e2, 1e4)
VELOCITY_NOISES = (0.0, 0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0)
FT_NOISES = (0.0, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2)


def _cached(ctx: Context, name: str, build: Callable[[], dict]) -> dict:
    store = ctx.__dict__.setdefault("_studies", {})
    if name not in store:
        store[name] = build()
    return store[name]


def update_rate_study(ctx: Context) -> dict:
    def build():
        return {"summary": {r: {c: ctx.summary("plain_wall_50hz", c, {"wall.update_rate_hz": r})
                                for c in ("none",) + PROPOSED} for r in UPDATE_RATES_HZ}}
    return _cached(ctx, "update_rate", build)


def first_contact_penetration(ctx: Context, overrides: dict | None = None,
                              controller: str = "none") -> tuple[float, float]:
    """(penetration, contact speed) of the first contact, averaged over PHASE_OFFSETS_M.

    Each run starts the handle a little further from the wall, so the crossing falls at a
    different phase of the VE's sampling period; short runs (FIRST_CONTACT_RUN_S).
    """
    base = load_shipped("plain_wall_50hz")
    sx, sy = base.operator.start_m
    nx, ny = base.wall.normal
    pens, speeds = [], []
    for offset in PHASE_OFFSETS_M:
        over = {**(overrides or {}), "duration_s": FIRST_CONTACT_RUN_S,
                "operator.start_m": [sx + offset * nx, sy + offset * ny]}
        s = ctx.summary("plain_wall_50hz", controller, over)
        pens.append(s["first_contact_penetration_m"])
        speeds.append(s["contact_speed_m_per_s"])
    return float(np.mean(pens)), float(np.mean(speeds))


def brake_time_constant_study(ctx: Context) -> dict:
    def build():
        curves = {}
        for rate, tmax in ((50, DEFAULT_BRAKE_MAX_N_M), (1000, DEFAULT_BRAKE_MAX_N_M),
                           (50, WEAK_BRAKE_MAX_N_M)):
            curves[(rate, tmax)] = [
                first_contact_penetration(ctx, {
                    "device.brake_response_time_s": tau,
                    "device.brake_response_reading": "time_constant",
                    "device.brake_max_torque_N_m": tmax, "wall.update_rate_hz": rate})[0]
                for tau in TIME_CONSTANTS_S]
        from passive_haptic.device import brakes as brake

        readings = []
        for reading in ("settling_2pct", "rise_10_90", "time_constant"):
            pen = first_contact_penetration(ctx, {"device.brake_response_reading": reading})[0]
            readings.append((reading, brake.time_constant_s(0.020, reading), pen))
        rates = {r: first_contact_penetration(ctx, {"wall.update_rate_hz": r})[0]
                 for r in UPDATE_RATES_HZ}
        return {"curves": curves, "readings": readings, "rates": rates}
    return _cached(ctx, "brake_tau", build)


def contact_speed_study(ctx: Context) -> dict:
    def build():
        speeds, pens = [], []
        for damping in HAND_DAMPINGS:
            pen, speed = first_contact_penetration(ctx, {"operator.damping_N_s_per_m": damping})
            speeds.append(speed)
            pens.append(pen)
        return {"damping": list(HAND_DAMPINGS), "speed_m_per_s": speeds, "penetration_m": pens}
    return _cached(ctx, "contact_speed", build)


def indirect_gain_study(ctx: Context) -> dict:
    def build():
        out = {}
        for reset in ("rate_limited", "immediate"):
            out[reset] = [ctx.summary("plain_wall_50hz", "indirect",
                                      {"controller.K": K, "controller.alpha_reset": reset})
                          for K in K_VALUES]
        return out
    return _cached(ctx, "K", build)


def velocity_noise_study(ctx: Context) -> dict:
    def build():
        return {"summary": {v: {c: ctx.summary("plain_wall_50hz", c,
                                               {"device.velocity_noise_rad_per_s": v})
                                for c in ("none",) + PROPOSED} for v in VELOCITY_NOISES}}
    return _cached(ctx, "velocity_noise", build)


def ft_noise_study(ctx: Context) -> dict:
    def build():
        return {"summary": {v: {c: ctx.summary("plain_wall_50hz", c, {"device.ft_noise_N": v})
                                for c in PROPOSED} for v in FT_NOISES}}
    return _cached(ctx, "ft_noise", build)


ALPHA_READINGS = tuple(
    (period, mode, reset)
    for period in ("control_tick", "brake_response")
    for mode in ("symmetric", "increase_only")
    for reset in ("rate_limited", "immediate"))


def alpha_readings_study(ctx: Context) -> list:
    """The 8 readings of the α rate limit (SPEC §5), for direct and indirect, 50 Hz and 20 Hz."""
    def build():
        rows = []
        for period, mode, reset in ALPHA_READINGS:
            over = {"controller.alpha_rate_limit_period": period,
                    "controller.alpha_rate_limit_mode": mode, "controller.alpha_reset": reset}
            for name in ("plain_wall_50hz", "plain_wall_20hz"):
                for c in PROPOSED:
                    s = ctx.summary(name, c, over)
                    rows.append([period, mode, reset, name.removeprefix("plain_wall_"), c,
                                 s["contact_count"], s["stick2"], s["passivity_min_J"],
                                 s["passivity_final_J"], is_smooth(s)])
        return {"rows": rows}
    return _cached(ctx, "alpha_readings", build)["rows"]


def unstick_study(ctx: Context) -> dict:
    """SPEC §5's open question "indirect at v = 0": how brake 2 unsticks, per controller."""
    def build():
        return {c: unstick_events(ctx.result("plain_wall_50hz", c)) for c in ("none",) + PROPOSED}
    return _cached(ctx, "unstick", build)


def direct_reading_study(ctx: Context) -> list:
    """SPEC §5's `direct_reading`: ours vs literal, at the default and a noiseless F/T sensor."""
    def build():
        rows = []
        for reading in ("ours", "literal"):
            for label, over in (("defaults", {}), ("F/T noise 0", QUIET_FT)):
                s = ctx.summary("plain_wall_50hz", "direct",
                                {**over, "controller.direct_reading": reading})
                rows.append([reading, label, s["contact_count"], s["stick2"],
                             s["passivity_min_J"], s["alpha_median_contact"], is_smooth(s)])
        return {"rows": rows}
    return _cached(ctx, "direct_reading", build)["rows"]


# (scenario, controller, label, overrides) whose seed dependence the report states.
SEED_DEPENDENCE_RUNS = (
    ("plain_wall_50hz", "none", "defaults", {}),
    ("plain_wall_50hz", "direct", "defaults", {}),
    ("plain_wall_50hz", "direct", "F/T noise 0", QUIET_FT),
    ("plain_wall_50hz", "indirect", "defaults", {}),
    ("plain_wall_20hz", "none", "defaults", {}),
    ("plain_wall_20hz", "indirect", "defaults", {}),
    ("pullout_50hz", "none", "defaults", {}),
    ("pullout_50hz", "indirect", "defaults", {}),
)


def seed_dependence(ctx: Context) -> list:
    """[scenario, controller, variant, distinct runs over ctx.seeds] for SEED_DEPENDENCE_RUNS
    (runs compared by `fingerprint`: 1 means the noise never reaches the run)."""
    def build():
        rows = []
        for name, c, label, over in SEED_DEPENDENCE_RUNS:
            prints = {s["fingerprint"] for s in ctx.seed_summaries(name, c, over)}
            rows.append([name, c, label, len(prints)])
        return {"rows": rows}
    return _cached(ctx, "seed_dependence", build)["rows"]


def default_findings(ctx: Context) -> list:
    """Defaults the lead may want to revisit: each measured both ways (no default is changed)."""
    rows = []
    cases = (
        ("device.stick_threshold_rad_per_s", (0.05, 0.01)),
        ("device.ft_noise_N", (0.05, 0.0)),
        ("controller.inward_threshold_m_per_s", (0.002, 0.005)),
        ("device.encoder_counts_per_rev", (40000, 4096)),
        ("operator.stiffness_N_per_m", (300.0, 1000.0)),
        ("operator.damping_N_s_per_m", (20.0, 5.0)),
    )
    for key, values in cases:
        for v in values:
            for c in ("none",) + PROPOSED:
                s = ctx.summary("plain_wall_50hz", c, {key: v})
                rows.append([key, f"{v:g}", c, s["contact_count"], s["stick2"],
                             s["passivity_min_J"], s["first_contact_penetration_m"] * 1e3])
    return rows
