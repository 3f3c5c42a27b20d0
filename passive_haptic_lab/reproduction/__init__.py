"""The paper's reproduction, claim by claim, in two phases: compute as data, then render.

Modules, in the order data flows:
  criteria   the criteria constants, noise seeds, robustness range and study grids;
  context    `Context`, the run cache every claim and study runs through;
  measures   measurements on one RunResult (first contact, γ, exit drift, ...) and the
             per-run criteria (`is_smooth`, `is_chatter`, ...);
  results    `ClaimResult` (a claim's data: numbers, per-seed counts, verdict, prose) and
             `SeedCount`;
  claims/    one module per claim, named for what the paper claims, each with `measure(ctx)`;
  studies    the sensitivity studies (data only);
  series     the figures' data (every series a figure draws, computed from the runs);
  render     the Markdown, from the data only;
  figures    the figures, from the data only (they never start a run);
  build      `build(out, claims, progress)`: what `passive-haptic reproduce` does.

The names below are re-exported for tests and notebooks.
"""

from passive_haptic_lab.reproduction.claims import CLAIMS  # noqa: F401
from passive_haptic_lab.reproduction.context import (  # noqa: F401
    SCENARIO_DIR,
    Context,
    fingerprint,
    load_shipped,
    plain_wall_overrides,
    robustness_variants,
    seeded,
)
from passive_haptic_lab.reproduction.criteria import *  # noqa: F401,F403
from passive_haptic_lab.reproduction.measures import *  # noqa: F401,F403
from passive_haptic_lab.reproduction.results import (  # noqa: F401
    ClaimResult,
    SeedCount,
    count_holding,
    verdict_from,
)
from passive_haptic_lab.reproduction.studies import *  # noqa: F401,F403
