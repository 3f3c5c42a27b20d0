"""A claim's result as data (`ClaimResult`), per-seed counts (`SeedCount`) and the verdict rule."""

from __future__ import annotations

import dataclasses
from passive_haptic_lab.reproduction.criteria import NOT_REPRODUCED, PARTLY, REPRODUCED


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


def count_holding(checks) -> int:
    """How many of `checks` (bools or SeedCounts) hold."""
    return sum(bool(c) for c in checks)


def verdict_from(all_hold: bool, some_hold: bool) -> str:
    return REPRODUCED if all_hold else (PARTLY if some_hold else NOT_REPRODUCED)
