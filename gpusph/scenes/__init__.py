"""Test problems: initial conditions, boxes and the references they are judged against."""

from . import blob, evrard, gresho, ic, kh, mixing, noh, polytrope, sedov, sod, square
from .base import check_scene_module

SCENES = {module.NAME: module for module in (sod, sedov, gresho, noh, square, mixing, kh, blob, evrard, polytrope,
                                             ic)}
for _module in SCENES.values():
    check_scene_module(_module)
del _module
