"""Analytic reference solutions used to validate the SPH code.

Modules: ``riemann`` (exact Riemann solver, shock tubes), ``sedov``
(Sedov--Taylor blast wave), ``noh`` (Noh implosion), ``gresho`` (Gresho--Chan
vortex).
"""

from .riemann import star_state, sample

__all__ = ["star_state", "sample"]
from .sedov import (sedov_alpha, sedov_beta, sedov_profile, sedov_reduced,
                    shock_radius, shock_speed)
from .noh import noh_post_shock, noh_shock_radius, noh_shock_speed, noh_solution
from .gresho import azimuthal_velocity, gresho_l1, gresho_pressure, gresho_velocity

__all__ += [
    "sedov_alpha", "sedov_beta", "sedov_profile", "sedov_reduced",
    "shock_radius", "shock_speed",
    "noh_post_shock", "noh_shock_radius", "noh_shock_speed", "noh_solution",
    "azimuthal_velocity", "gresho_l1", "gresho_pressure", "gresho_velocity",
]
