"""Pure physics formulas of gpusph (shared source: no loops, no I/O).

``kernels``: smoothing kernels; ``eos``: ideal-gas equation of state; ``viscosity``: artificial viscosity and
the Balsara switch; ``conservative``: the grad-h terms and the smoothing-length constraint of Springel &
Hernquist (2002); ``formulations``: the pair terms of every formulation the seed compares, and conduction;
``cooling``: pluggable cooling functions; ``reconstruction``: the slope-limited velocity jump the viscosity
can be given instead of the raw one.
"""

from . import conservative, cooling, eos, formulations, kernels, reconstruction, viscosity

PHYSICS_MODULES = (kernels, eos, viscosity, reconstruction, conservative, formulations, cooling)
