"""Time-step criteria beyond the Courant condition dt_i = 2 C h_i / v_sig,i (which the force pass applies)."""

from ..source.codegen import shared


@shared
def thermal_timestep(thermal, rate, thermal_courant):
    """dt_i <= C_u thermal_i / |d thermal_i / dt| where the thermal variable falls, so that it loses at most
    the fraction C_u in one step: what a formulation whose u (or A) an adiabatic expansion or cooling can
    drive below zero needs (a criterion many energy-based codes use); no limit where it rises."""
    dt = real(FAR)
    if rate < real(0.0):
        dt = thermal_courant * thermal / (-rate)
    return dt
