"""Pure physics formulas of gpusph (shared source: no loops, no I/O).

``kernels``: smoothing kernels; ``eos``: ideal-gas equation of state; ``viscosity``: artificial viscosity and
the Balsara switch; ``conservative``: the Springel & Hernquist (2002) entropy formulation.
"""

from . import conservative, eos, kernels, viscosity

PHYSICS_MODULES = (kernels, eos, viscosity, conservative)
