"""The point of Springel's lecture about formulations, on a small 2D Sedov blast (n = 48, t = 0.01): the
conservative grad-h formulations give a proper blast and conserve energy; the classic and geometric ones show
the errors the lecture names. Warp and Taichi give the same numbers (measured: docs/results.md, Formulations).

- entropy, energy: energy error 6.8e-4 / -5.3e-4, shock radius -6.6% (at this resolution).
- energy-asymmetric ("asymmetric form ok"): energy error -5.2e-4, shock radius -8.4%.
- entropy-wbar ("energy fluctuates by several percent"): energy error +5.4%.
- geometric ("no explosion at all"): shock radius -22.7%.
- energy-hbar, energy-wbar ("severe error in total energy"): the symmetrised first law takes more energy from
  the cold particles next to the hot ones than they have, at a finite rate that no time step outruns: the run
  stops with a clear error; held by an explicit energy floor it runs, with 6-8x the energy error.
"""

import pytest

from gpusph.run import run_scene


def sedov_2d(target, formulation, *settings):
    backend, device = target
    return run_scene("sedov", dim=2, n=48, backend=backend, device=device, progress=False, t_end=0.01,
                     settings=[f"formulation={formulation}", "time_steps=global", *settings])


@pytest.mark.parametrize("formulation, energy_error", [("entropy", 6.77e-4), ("energy", -5.34e-4),
                                                       ("energy-asymmetric", -5.21e-4)])
def test_conservative_and_asymmetric_formulations_give_a_proper_blast(target, formulation, energy_error):
    summary = sedov_2d(target, formulation)
    # the energy error is the integrator's (second order in dt): pinned to 5% of its measured value
    assert summary["energy_error"] == pytest.approx(energy_error, rel=0.05)
    assert -0.09 < summary["metrics"]["shock_radius_error"] < -0.05


def test_standard_entropy_formulation_loses_energy_conservation(target):
    """Without grad-h terms the equations of motion follow from no Lagrangian: energy is off by percents."""
    summary = sedov_2d(target, "entropy-wbar")
    assert 0.045 < summary["max_energy_error"] < 0.065


def test_geometric_formulation_gives_no_proper_explosion(target):
    summary = sedov_2d(target, "geometric")
    assert -0.25 < summary["metrics"]["shock_radius_error"] < -0.20


@pytest.mark.parametrize("formulation", ["energy-hbar", "energy-wbar"])
def test_symmetrised_energy_equation_drives_u_to_zero(target, formulation):
    with pytest.raises(RuntimeError, match="falls to zero at a finite rate"):
        sedov_2d(target, formulation)
    held = sedov_2d(target, formulation, "energy_floor=1e-7")  # the background's u is 1.5e-6
    assert held["floored_particle_steps"] > 0
    assert 3.5e-3 < held["energy_error"] < 6e-3  # measured 4.2e-3 (hbar), 5.0e-3 (wbar): 6-8x the above
