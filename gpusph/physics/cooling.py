"""Radiative cooling, the -Lambda(u, rho)/rho term of the first law (as in Springel's lecture notes), as pluggable
shared functions.

A cooling function maps (u, rho, dt) to u after dt of cooling alone; the integrator applies it by operator
splitting, half a step in each kick of the leapfrog (Strang splitting), so any function that is exact or
unconditionally stable keeps u positive at any time step. ``cool_to_floor`` is the example, cooling to a floor:
du/dt = -(u - u_floor) / t_cool, solved exactly, u -> u_floor + (u - u_floor) exp(-dt / t_cool): it never
undershoots the floor, whatever dt. Another function is added by writing it here with the same signature,
decorating it ``@shared`` and naming it in ``COOLING_FUNCTIONS``.
"""

from ..source.codegen import shared

COOLING_FUNCTIONS = {"floor": "cool_to_floor"}


@shared
def cool_to_floor(u, rho, dt, params):
    """Exact relaxation towards u_floor on the timescale t_cool (params P_COOLING_U_FLOOR, P_COOLING_TIME)."""
    floor_u = params[P_COOLING_U_FLOOR]
    result = u
    if u > floor_u:
        result = floor_u + (u - floor_u) * exp(-dt / params[P_COOLING_TIME])
    return result


@shared
def cooled_thermal(thermal, rho, dt, params):
    """The thermal variable (A or u, as the formulation evolves) after dt of cooling by the scene's function."""
    result = thermal
    if static(USE_COOLING):
        gamma = params[P_GAMMA]
        u = internal_energy_from_thermal(thermal, rho, gamma)
        u_new = cooling_function(u, rho, dt, params)
        result = thermal_from_internal_energy(u_new, rho, gamma)
    if static(USE_ENERGY_FLOOR):  # an explicit floor (off by default): the reductions count who sits on it
        result = fmax(result, thermal_from_internal_energy(params[P_ENERGY_FLOOR], rho, params[P_GAMMA]))
    return result
