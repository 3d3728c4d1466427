"""Ideal-gas equation of state in the entropy variable (seed: P = (gamma - 1) rho u, P_i = A_i rho_i^gamma).

Shared source: compiled by Warp and Taichi and run by NumPy for initial conditions and diagnostics.
"""

from ..backends.codegen import shared


@shared()
def entropy_from_pressure(pressure, rho, gamma):
    """A = P / rho^gamma."""
    return pressure / pow(rho, gamma)


@shared()
def internal_energy_from_entropy(entropy, rho, gamma):
    """u = A rho^(gamma - 1) / (gamma - 1) (seed)."""
    return entropy * pow(rho, gamma - real(1.0)) / (gamma - real(1.0))


@shared()
def sound_speed(pressure, rho, gamma):
    """c = sqrt(gamma P / rho)."""
    return sqrt(gamma * pressure / rho)
