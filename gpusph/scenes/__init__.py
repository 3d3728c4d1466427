"""Test problems: initial conditions, boxes and the references they are judged against."""

from . import sod

SCENES = {module.NAME: module for module in (sod,)}
