# SPDX-License-Identifier: GPL-3.0-or-later
"""Physics and servo settings (a settings file's keys) and terrain specs."""
import dataclasses
from dataclasses import dataclass
from typing import Optional

from . import _core
from ._values import _is_number, _is_whole

_DEFAULTS = _core.default_settings()


@dataclass(frozen=True)
class Settings:
    """Physics and servo settings (docs/simulation.md), with their documented defaults.
    The keys are a settings file's. ``torque_limit_nm`` and ``speed_limit_rad_s`` of None are the
    module's servo. :meth:`preset` gives the settings of a named preset (``"round1"``)."""

    module: str = _DEFAULTS["module"]
    timestep_s: float = _DEFAULTS["timestep_s"]
    friction: float = _DEFAULTS["friction"]
    torque_limit_nm: Optional[float] = None
    speed_limit_rad_s: Optional[float] = None
    position_gain: float = _DEFAULTS["position_gain"]
    velocity_gain: float = _DEFAULTS["velocity_gain"]
    armature_kg_m2: float = _DEFAULTS["armature_kg_m2"]
    contact_time_constant_s: float = _DEFAULTS["contact_time_constant_s"]
    contact_damping_ratio: float = _DEFAULTS["contact_damping_ratio"]
    solver_iterations: int = _DEFAULTS["solver_iterations"]
    contact_pairs: str = _DEFAULTS["contact_pairs"]
    servo_loop: str = _DEFAULTS["servo_loop"]

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is None and f.default is None:
                continue
            if isinstance(f.default, str):
                ok, what = isinstance(value, str), "a string"
            elif isinstance(f.default, int):
                ok, what = _is_whole(value), "a whole number"
            else:
                ok, what = _is_number(value), "a number"
            if not ok:
                raise TypeError(f"Settings.{f.name} must be {what}, not {value!r}")
        _core.check_settings(_settings_fields(self))

    @classmethod
    def preset(cls, name):
        """The settings of a physics preset: "default" or "round1"."""
        values = _core.default_settings(name)
        module = _core.default_settings()  # the servo limits of the preset's module stay the module's
        for key in ("torque_limit_nm", "speed_limit_rad_s"):
            if values[key] == module[key]:
                values[key] = None
        return cls(**values)


def _settings_fields(settings):
    return {f.name: getattr(settings, f.name) for f in dataclasses.fields(settings)}


def _settings_dict(settings, terrain=None):
    if terrain is not None and not isinstance(terrain, str):
        raise TypeError(f"terrain must be a terrain spec such as \"rough:0.02:0.25:7\", not {terrain!r}")
    if settings is None:
        return None if terrain is None else dict(terrain=terrain)
    if not isinstance(settings, Settings):
        raise TypeError(f"settings must be a hormodular.Settings, not {settings!r}")
    fields = _settings_fields(settings)
    if terrain is not None:
        fields["terrain"] = terrain
    return fields


def _terrain_list(terrain):
    if terrain is None:
        return []
    terrains = [terrain] if isinstance(terrain, str) else list(terrain) if isinstance(terrain, (list, tuple)) else None
    if terrains is None or not all(isinstance(t, str) for t in terrains):
        raise TypeError(f"terrain must be a terrain spec or a list of them, not {terrain!r}")
    return terrains
