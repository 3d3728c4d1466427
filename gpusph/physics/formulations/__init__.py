"""SPH formulations, one module each, every module defining the same names (SWIFT's ``src/hydro/<Scheme>/``).

A formulation is bound by name when a configuration is compiled, as the kernel shape is: only its module is
in the namespace, so the loops call ``end_density``, ``pressure_pair`` ... and get that formulation's. Each
module defines

    NAME, THERMAL       its --set formulation= name; the variable it evolves: "entropy" (A) or "energy" (u)
    DESCRIPTION         what it is, with its paper (written to every snapshot's /Parameters)
    end_density(...)    the end of the density pass: rho_i, f_i, P_i, c_i and the force factor of particle i,
                        returning (P_i, c_i) (most take ``common.mass_density_end``)
    predict_state(i, rho_i, ...)        an inactive particle's P_i, c_i and force factor at its drifted density
                                        (individual time steps; most take ``common.mass_density_predict``)
    mean_kernel_gradient(r, h_i, h_j, dw_i, dw_j)   dW_bar/dr of the symmetrised kernel
    pressure_pair(i, j, ...)            the pressure part of the pair coefficient: a_i += -m_j pair r_ij / r,
                                        symmetric in i and j (momentum is conserved to round-off)
    pressure_heating(m_j w_ij, ...)     the adiabatic du_i/dt of the energy formulations: a pair's term
    pressure_from_thermal, internal_energy_from_thermal, thermal_from_internal_energy,
    thermal_rate_from_heating           the equation of state in its thermal variable (``physics.eos``)

A new formulation is a new module here and its name in ``NAMES``.
"""

from __future__ import annotations

import importlib
import types

# the default, the classic schemes of the Taylor-Sedov comparison in Springel's lecture, then pressure-entropy
NAMES = ("entropy", "energy", "energy-hbar", "energy-wbar", "energy-asymmetric", "entropy-wbar", "geometric",
         "pressure-entropy")
THERMAL_VARIABLES = ("entropy", "energy")
INTERFACE = ("NAME", "THERMAL", "DESCRIPTION", "end_density", "predict_state", "mean_kernel_gradient", "pressure_pair",
             "pressure_heating", "pressure_from_thermal", "internal_energy_from_thermal",
             "thermal_from_internal_energy", "thermal_rate_from_heating")


def formulation(name: str) -> types.ModuleType:
    """The module of formulation ``name`` (KeyError for an unknown name)."""
    if name not in NAMES:
        raise KeyError(name)
    module = importlib.import_module(f".{name.replace('-', '_')}", __name__)
    missing = [key for key in INTERFACE if not hasattr(module, key)]
    if missing or module.NAME != name or module.THERMAL not in THERMAL_VARIABLES:
        raise TypeError(f"formulation module {module.__name__} does not define {', '.join(missing) or 'NAME/THERMAL'}")
    return module
