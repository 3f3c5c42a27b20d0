"""Brake controllers (SPEC §5): `none`, `tdpc`, `direct`, `indirect`, and any registered one."""

from passive_haptic.control.controllers.base import AlphaLimiter, Controller, ControlState, DeviceFacts
from passive_haptic.control.controllers.registry import BUILTIN, get, names, register, unregister

__all__ = [
    "AlphaLimiter",
    "BUILTIN",
    "Controller",
    "ControlState",
    "DeviceFacts",
    "get",
    "names",
    "register",
    "unregister",
]
