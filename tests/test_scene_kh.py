"""The Kelvin-Helmholtz scene at low resolution: the initial state, and the growth of the seeded mode.

Measured at n = 48 (f64, Warp and Taichi agree to 1e-12; the scene's defaults: Wendland C4 with 40
neighbours, the Cullen & Dehnen switch from alpha = 0), mode amplitude M (McNally et al. 2012) at t = 0, 0.5,
1:

    smooth, no conduction (4050 particles):  0.0100  0.009064  0.028859   (the seed first dephases, then grows)
    sharp,  no conduction (3928 particles):  0.0100  0.018075  0.052533
    sharp,  conduction    (3928 particles):  0.0100  0.021207  0.075741   (conduction lets it grow faster)

with energy errors 2.7e-7, 3.44e-5, 2.81e-5 (at t = 1.5: M = 0.0799, 0.0879, 0.1164). With the Morris &
Monaghan switch, the earlier default, M(1.5) was 0.0113, 0.0109 and 0.0261: its noise-fed alpha suppressed
the sharp contact's mode. At this resolution
the smooth layer's fitted rate is not yet its linear 2.82 (the README gives the growth against resolution),
so there is no analytic target here: the bounds are windows of +-3% about these deterministic values (a 1e-13
perturbation of the initial positions, another device's round-off, moves them by < 2e-9), and the energy
error (exact: 0) at most 1.3x the measured one.
"""

import numpy as np
import pytest

from gpusph.analytic import kh as kh_solution
from gpusph.errors import UserError
from gpusph.run import run_scene


@pytest.mark.parametrize("interface", ["smooth", "sharp"])
def test_kh_initial_state(target, interface):
    backend, device = target
    summary = run_scene("kh", dim=2, n=48, backend=backend, device=device, t_end=0.0, progress=False,
                        settings=[f"interface={interface}"])
    data = summary.particles
    assert summary["metrics"]["mode_amplitude"] == pytest.approx(0.01, rel=1e-4)
    assert data["mass"].sum() == pytest.approx(1.5, rel=5e-3)
    smoothing = 0.025 if interface == "smooth" else 0.0
    y = data["pos"][:, 1]
    exact = kh_solution.mcnally_profile(y, 1.0, 2.0, smoothing)
    far = np.minimum(np.abs(y - 0.25), np.abs(y - 0.75)) > 0.1  # measured: 0.66% (smooth), 0.60% (sharp)
    assert np.max(np.abs(data["rho"][far] / exact[far] - 1)) < 8e-3
    assert np.std(data["pressure"][far] / 2.5 - 1) < 5e-4  # measured 2.9e-4, 3.2e-5


def mode_amplitudes(target, settings):
    """M at t = 0, 0.5, 1, from the run's metric history."""
    backend, device = target
    summary = run_scene("kh", dim=2, n=48, backend=backend, device=device, t_end=1.0, progress=False,
                        settings=list(settings), snap_every=0.5)
    return [metrics["mode_amplitude"] for _, metrics in summary["history"]], summary


@pytest.mark.parametrize("settings, expected, energy", [
    (["interface=smooth"], (0.009064, 0.028859), 2.7e-7),
    (["interface=sharp"], (0.018075, 0.052533), 3.44e-5),
    (["interface=sharp", "conduction=true"], (0.021207, 0.075741), 2.81e-5),
])
def test_kh_mode_growth(target, settings, expected, energy):
    amplitudes, summary = mode_amplitudes(target, settings)
    assert len(amplitudes) == 3 and amplitudes[0] == pytest.approx(0.01, rel=1e-4)
    assert amplitudes[1] == pytest.approx(expected[0], rel=0.03)
    assert amplitudes[2] == pytest.approx(expected[1], rel=0.03)
    assert amplitudes[2] > 1.4 * amplitudes[1]  # it grows
    assert abs(summary["energy_error"]) <= 1.3 * energy


@pytest.mark.parametrize("setting", ["interface=wavy", "smoothing=0.2", "wavelength=0.3", "rho_1=-1",
                                     "seed_width=-1"])
def test_kh_bad_settings(setting):
    with pytest.raises(UserError):
        run_scene("kh", dim=2, n=48, t_end=0.0, settings=[setting], progress=False)
