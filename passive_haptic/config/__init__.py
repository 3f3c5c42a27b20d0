"""Scenarios: the typed sections, the one source of every key (`sections`), the key tables read
from them (`schema`) and TOML loading and validation (`loader`)."""

from passive_haptic.config.loader import Scenario, from_dict, load
from passive_haptic.config.sections import (
    ControllerSection,
    DeviceSection,
    OperatorSection,
    TopLevel,
    WallSection,
)

__all__ = [
    "ControllerSection",
    "DeviceSection",
    "OperatorSection",
    "Scenario",
    "TopLevel",
    "WallSection",
    "from_dict",
    "load",
]
