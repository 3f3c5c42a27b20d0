"""Scenarios: the schema of every key (`schema`) and TOML loading and validation (`loader`)."""

from passive_haptic.scenario.loader import Scenario, from_dict, load

__all__ = ["Scenario", "from_dict", "load"]
