"""`none`: the passive constraint and force approximation only (α = 1)."""

from passive_haptic.control.controllers.base import Controller


class NoControl(Controller):
    """Fc' = Fc. The paper's "no control" runs."""

    name = "none"
