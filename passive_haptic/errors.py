"""Exceptions the command line turns into exit codes (SPEC §7)."""


class ScenarioError(ValueError):
    """Bad input: a scenario file, a key or a command-line value is wrong (exit 2).

    The message names the file and the key and says what was expected.
    """


class SimulationError(RuntimeError):
    """A run failed while it ran: NaN, divergence or a MuJoCo warning (exit 1).

    Attributes:
      sim_time_s: simulated time at which the fault was detected.
      state: a short description of the state at that step.
    """

    def __init__(self, message: str, sim_time_s: float | None = None, state: str = ""):
        detail = message
        if sim_time_s is not None:
            detail += f" at t = {sim_time_s:.4f} s"
        if state:
            detail += f" ({state})"
        super().__init__(detail)
        self.sim_time_s = sim_time_s
        self.state = state
