"""What a scene is: initial conditions, a box, default parameters, an end time and a reference to compare.

A scene module defines (``SCENE_PROTOCOL``, checked when ``gpusph.scenes`` is imported):

* ``NAME``, ``DESCRIPTION`` (the help text), ``RESOLUTION_HELP`` (what ``--n`` means);
* ``DIMS`` (the dimensions it runs in, the first the default) and ``DEFAULT_N`` (``--n`` per dimension);
* ``SETTINGS``: its own ``--set`` keys with their defaults (each value's type is the type a --set value must
  have);
* ``DEFAULT_PARAMETERS``: the ``Parameters`` fields it sets differently from the engine's defaults (a --set
  of a parameter overrides them);
* ``build(dim, n, settings, parameters) -> Setup``: ``settings`` is ``SETTINGS`` with the --set values
  applied, ``parameters`` the checked ``Parameters`` (engine defaults, then ``DEFAULT_PARAMETERS``, then
  --set); ``gpusph.run.build_scene`` has already checked that ``dim`` is in ``DIMS`` and that n >= 1.

``gpusph.scenes.common`` holds the helpers that several scenes share.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass, field, fields
from typing import Callable

from ..errors import UserError
from ..grid import Domain
from ..simulation import Parameters, Particles


@dataclass
class Setup:
    particles: Particles
    domain: Domain
    parameters: Parameters
    t_end: float
    snap_every: float
    compare: Callable[[dict, float], dict] | None = None  # (particle data, time) -> metrics
    info: dict = field(default_factory=dict)
    settings: dict | None = None  # the scene settings in effect, where the scene fills some in (a variant)


PARAMETER_KEYS = tuple(f.name for f in fields(Parameters))


def declared_type(hint) -> type:
    """The type a --set value must have for a field annotated ``hint``: ``float`` for ``float | None`` (an
    optional parameter, such as n_neighbours, is given a value, never None)."""
    options = [arg for arg in typing.get_args(hint) if arg is not type(None)]
    return options[0] if options else hint


PARAMETER_TYPES = {key: declared_type(hint) for key, hint in typing.get_type_hints(Parameters).items()
                   if key in PARAMETER_KEYS}


SCENE_PROTOCOL = ("NAME", "DESCRIPTION", "RESOLUTION_HELP", "DIMS", "DEFAULT_N", "SETTINGS", "DEFAULT_PARAMETERS",
                  "build")


def check_scene_module(module) -> None:
    """A TypeError naming what a scene module lacks of ``SCENE_PROTOCOL`` (a programming error, at import)."""
    missing = [name for name in SCENE_PROTOCOL if not hasattr(module, name)]
    if missing:
        raise TypeError(f"scene module {module.__name__} does not define {', '.join(missing)}")
    if not callable(module.build):
        raise TypeError(f"scene module {module.__name__}: build is not callable")
    without_n = [dim for dim in module.DIMS if dim not in module.DEFAULT_N]
    if without_n:
        raise TypeError(f"scene module {module.__name__}: DEFAULT_N has no entry for dim {without_n}")
    unknown = sorted(set(module.DEFAULT_PARAMETERS) - set(PARAMETER_KEYS))
    if unknown:
        raise TypeError(f"scene module {module.__name__}: DEFAULT_PARAMETERS names no Parameters field {unknown}")


def parse_value(text: str):
    """A --set value: bool, int, float or string."""
    lowered = text.lower()
    if lowered in ("true", "yes", "on"):
        return True
    if lowered in ("false", "no", "off"):
        return False
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


def parse_settings(pairs, scene_settings: dict) -> tuple[dict, dict]:
    """Split KEY=VALUE pairs into (Parameters overrides, scene settings), checking the keys."""
    physics, scene = {}, dict(scene_settings)
    given = {}  # key -> the text it was first given: a second, different value is refused, not silently taken
    for pair in pairs or ():
        if "=" not in pair:
            raise UserError(f"--set expects KEY=VALUE, got '{pair}'")
        key, _, text = pair.partition("=")
        key = key.strip().replace("-", "_")
        if key in given and given[key] != text.strip():
            raise UserError(f"--set {key} given twice, as '{given[key]}' and '{text.strip()}': give it once")
        given[key] = text.strip()
        value = parse_value(text.strip())
        if key == "viscosity" and value == "none":  # "viscosity=none" reads as "no artificial viscosity"
            value = False
        if key in PARAMETER_KEYS:
            physics[key] = typed_value(key, value, PARAMETER_TYPES[key], text)
        elif key in scene_settings:
            scene[key] = typed_value(key, value, type(scene_settings[key]), text)
        else:
            known = ", ".join(sorted(PARAMETER_KEYS + tuple(scene_settings)))
            raise UserError(f"--set: unknown key '{key}' (known: {known})")
    return physics, scene


def typed_value(key: str, value, expected: type, text: str):
    """``value`` as an ``expected`` (an int where a float is expected becomes a float), else a UserError: a
    parameter (its declared type) and a scene setting (its default's type) are checked alike."""
    if expected is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if type(value) is not expected:
        raise UserError(f"--set {key}: expected a {expected.__name__}, got '{text}'")
    return value
