"""Classic SPH with the internal energy, no grad-h terms, the kernel average W_bar = [W(h_i) + W(h_j)]/2.

The equations of ``energy_hbar`` with the symmetrised kernel instead of the symmetrised smoothing length (the
lecture's "standard energy formulation").
"""

from ..eos import energy_unchanged as internal_energy_from_thermal
from ..eos import energy_unchanged as thermal_from_internal_energy
from ..eos import energy_unchanged as thermal_rate_from_heating
from ..eos import pressure_from_energy as pressure_from_thermal
from .common import classic_force_factor as particle_force_factor
from .common import classic_pressure_pair as pressure_pair
from .common import mass_density_end as end_density
from .common import mass_density_predict as predict_state
from .common import kernel_average_gradient as mean_kernel_gradient
from .energy_hbar import pressure_heating

NAME = "energy-wbar"
THERMAL = "energy"
DESCRIPTION = "energy-wbar: classic SPH, u evolved, no grad-h, W_bar = [W(h_i) + W(h_j)]/2"
