"""Ideal-gas equation of state, P = (gamma - 1) rho u = A rho^gamma, for both thermal variables.

A formulation evolves either the entropic function A (Springel & Hernquist 2002) or the internal energy u; it
binds the pair of conversions of its variable below under the names ``pressure_from_thermal``,
``internal_energy_from_thermal``, ``thermal_from_internal_energy`` and ``thermal_rate_from_heating``.
"""

from ..source.codegen import shared


@shared
def entropy_from_pressure(pressure, rho, gamma):
    """A = P / rho^gamma."""
    return pressure / pow(rho, gamma)


@shared
def sound_speed(pressure, rho, gamma):
    """c = sqrt(gamma P / rho)."""
    return sqrt(gamma * pressure / rho)


# ---- the thermal variable A
@shared
def pressure_from_entropy(entropy, rho, gamma):
    """P = A rho^gamma."""
    return entropy * pow(rho, gamma)


@shared
def internal_energy_from_entropy(entropy, rho, gamma):
    """u = A rho^(gamma - 1) / (gamma - 1)."""
    return entropy * pow(rho, gamma - real(1.0)) / (gamma - real(1.0))


@shared
def entropy_from_internal_energy(u, rho, gamma):
    """A = (gamma - 1) u / rho^(gamma - 1)."""
    return u * (gamma - real(1.0)) / pow(rho, gamma - real(1.0))


@shared
def entropy_rate_from_heating(heating, rho, gamma):
    """dA/dt = (gamma - 1) / rho^(gamma - 1) du/dt."""
    return (gamma - real(1.0)) / pow(rho, gamma - real(1.0)) * heating


# ---- the thermal variable u
@shared
def pressure_from_energy(u, rho, gamma):
    """P = (gamma - 1) rho u."""
    return (gamma - real(1.0)) * rho * u


@shared
def energy_unchanged(u, rho, gamma):
    """u from u: the energy formulations' conversion to and from the internal energy, and of its rate."""
    return u

