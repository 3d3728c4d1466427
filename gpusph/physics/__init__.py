"""Pure physics formulas of gpusph (shared source: no loops over particles, no I/O).

``kernels``: smoothing kernels; ``eos``: the ideal-gas equation of state in both thermal variables;
``viscosity``: artificial viscosity and its switches; ``reconstruction``: the slope-limited velocity jump the
viscosity can be given instead of the raw one; ``conservative``: the grad-h terms and the smoothing-length
constraint of Springel & Hernquist (2002); ``conduction``: Price (2008) artificial conduction; ``cooling``:
pluggable cooling functions; ``timestep``: time-step criteria; ``formulations``: one module per SPH formulation, bound by name.
"""

from . import conduction, conservative, cooling, eos, kernels, reconstruction, timestep, viscosity
from .formulations import common as formulation_common

# compiled into every configuration (the formulation's own module is added by name)
PHYSICS_MODULES = (kernels, eos, viscosity, reconstruction, conservative, conduction, timestep, formulation_common,
                   cooling)
