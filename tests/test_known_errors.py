"""The seed's point about formulations, on a small 2D Sedov blast (n = 48, t = 0.01): the conservative grad-h
formulations give a proper blast and conserve energy; the classic and geometric ones show their known errors.

Measured (Warp and Taichi agree): entropy and energy: energy error 6.8e-4 / -5.3e-4, shock radius -6.6%;
geometric: shock radius -22.7% (the seed's "no proper explosion"); energy-hbar and energy-wbar: the
symmetrised energy equation takes more energy from the cold particles next to the hot ones than they have,
u goes negative within ~15 steps and the run stops with a clear error."""

import pytest

from gpusph.run import run_scene


def sedov_2d(target, formulation):
    backend, device = target
    return run_scene("sedov", dim=2, n=48, backend=backend, device=device, progress=False, t_end=0.01,
                     settings=[f"formulation={formulation}"])


@pytest.mark.parametrize("formulation", ["entropy", "energy"])
def test_conservative_formulations_give_a_proper_blast(target, formulation):
    summary = sedov_2d(target, formulation)
    assert abs(summary["energy_error"]) < 1e-3
    assert abs(summary["metrics"]["shock_radius_error"]) < 0.08


def test_geometric_formulation_gives_no_proper_explosion(target):
    summary = sedov_2d(target, "geometric")
    assert summary["metrics"]["shock_radius_error"] < -0.18


@pytest.mark.parametrize("formulation", ["energy-hbar", "energy-wbar"])
def test_symmetrised_energy_equation_drives_u_negative(target, formulation):
    with pytest.raises(RuntimeError, match="thermal energy went negative"):
        sedov_2d(target, formulation)
