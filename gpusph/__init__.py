"""gpusph: smoothed particle hydrodynamics for astrophysical gas dynamics on Warp and Taichi.

The SPH of Springel's 2010/2014 SPH lecture notes: the fully conservative entropy formulation of Springel &
Hernquist (2002) with adaptive smoothing lengths, the Monaghan (1997) signal-velocity artificial viscosity, a
hash-grid neighbour search and atomics-free two-pass loops, on the CPU by default or on an NVIDIA GPU.
"""

__version__ = "0.1.0"

from .errors import UserError  # noqa: E402
from .grid import Domain  # noqa: E402
from .simulation import Parameters, Particles, Simulation  # noqa: E402

__all__ = ["Domain", "Parameters", "Particles", "Simulation", "UserError", "__version__"]
