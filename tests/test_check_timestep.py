"""The Courant time step dt = min_i 2 C h_i / v_sig,i (GADGET-2 convention, h the support radius, C = 0.15) on
states where it is known, v_sig,i = max(c_i + c_i, max_j c_i + c_j - 3 min(w_ij, 0)) over r_ij < max(h_i, h_j).

- gas at rest: every pair has w_ij = 0, so v_sig = 2c and dt = C h / c exactly;
- a supersonic converging flow: the pair maximum of c_i + c_j - 3 w_ij sets dt (against tests/independent.py,
  computed from positions, masses, entropies and velocities alone);
- the step count of a reference run (Sod 1D), pinned with the dt that explains it.
"""

import math

import numpy as np
import pytest

from gpusph.run import run_scene

from helpers import by_id, lattice_box, make_sim
import independent


@pytest.mark.parametrize("dim,cells,courant", [(1, 40, 0.15), (2, 16, 0.15), (3, 8, 0.15), (2, 16, 0.3)])
def test_dt_of_gas_at_rest(target, dim, cells, courant):
    """At rest v_sig = c_i + c_i = 2c, so dt = 2 C h / (2 c) = C h / c with c = sqrt(gamma P / rho) and h from
    V_d h^d rho = N_ngb m (1D: h = 2 dx, rho exact). The engine's h meets its constraint to 1e-5, so h (and dt)
    to 1e-5 / d."""
    gamma, rho0, p0 = 1.4, 4.0, 2.5
    particles, domain = lattice_box(dim, cells, rho=rho0, pressure=p0, gamma=gamma)
    sim = make_sim(particles, domain, target, gamma=gamma, courant=courant)
    ref = independent.evaluate(particles.pos, particles.vel, particles.mass, particles.entropy, dim, gamma,
                               box=(1.0, 1.0, 1.0), periodic=domain.periodic, courant=courant)
    expected = courant * ref.h / np.sqrt(gamma * p0 / rho0 * (ref.rho / rho0) ** (gamma - 1))
    assert sim.last.dt_next == pytest.approx(expected.min(), rel=1e-5)
    if dim == 1:  # the lattice sum is exact at h = 2 dx: dt = C 2 dx / sqrt(gamma P / rho)
        assert sim.last.dt_next == pytest.approx(courant * 2.0 / cells / math.sqrt(gamma * p0 / rho0), rel=1e-5)


@pytest.mark.parametrize("dim", [1, 2])
def test_dt_of_a_converging_flow_is_set_by_the_fastest_pair(target, dim):
    """Two streams colliding at x = 1/2, v_x = -U tanh((x - 1/2) / dx) with U = c (2D: plus a shear): across
    the collision w_ij ~ -2U, so the pair maximum of c_i + c_j - 3 w_ij is ~4x the 2c of gas at rest, and the
    engine's dt must be the minimum over particles of 2 C h_i / (that pair maximum). Both sides solve h to
    1e-10, so they agree to round-off (measured 6e-12); the rest-state value (or a minimum over pairs) would be
    3x larger."""
    gamma = 5.0 / 3.0
    cells = {1: 80, 2: 20}[dim]
    particles, domain = lattice_box(dim, cells, rho=1.0, pressure=1.0, gamma=gamma)
    c = math.sqrt(gamma)
    x = particles.pos[:, 0]
    particles.vel[:, 0] = -c * np.tanh((x - 0.5) * cells)
    if dim == 2:
        particles.vel[:, 1] = 0.5 * c * np.sin(2 * np.pi * particles.pos[:, 1] + 1.0)
    sim = make_sim(particles, domain, target, gamma=gamma, h_tolerance=1e-10, h_accept=0.0)
    ref = independent.evaluate(particles.pos, particles.vel, particles.mass, particles.entropy, dim, gamma,
                               box=(1.0, 1.0, 1.0), periodic=domain.periodic)
    at_rest = np.min(0.15 * ref.h / ref.c_sound)
    assert ref.dt < 0.4 * at_rest  # the pair term dominates
    assert sim.last.dt_next == pytest.approx(ref.dt, rel=1e-9)
    data = by_id(sim.particles())
    np.testing.assert_allclose(data["h"], ref.h, rtol=1e-9)


SOD_N = 160
SOD_STEPS = 142


def test_sod_step_count(target, tmp_path):
    """Sod 1D, n = 160 (180 particles), to t = 0.2 in four legs of 0.05 (the scene's snapshot times).

    The undisturbed dense gas (rho = 1, P = 1, h = 2 dx = 1/80, c = sqrt(1.4)) at rest alone would give
    dt = C h / c = 1.5847e-3, i.e. 4 x ceil(0.05 / dt) = 128 steps, and no step can be longer (v_sig >= 2 c_i
    for every particle). The start-up pulse that runs with each rarefaction head compresses the dense gas a
    little (rho up to 1.06, approach speeds ~0.04: v_sig = c_i + c_j - 3 w_ij = 2.42 to 2.62 against 2c = 2.37)
    and sets dt = 1.33e-3 to 1.55e-3 (checked against tests/independent.py at t = 0.01 ... 0.2): measured 142
    steps (37, 36, 35, 34 per leg), identical on both backends. Without the factor 2 of dt = 2 C h / v_sig the
    count doubles (284); a Courant factor 10% off moves it by ~13."""
    backend, device = target
    summary = run_scene("sod", dim=1, n=SOD_N, backend=backend, device=device, out=str(tmp_path), progress=False)
    log = independent.read_diagnostics(tmp_path / "diagnostics.csv")
    rest_dt = 0.15 * (2.0 / SOD_N) / math.sqrt(1.4)
    assert 4 * math.ceil(0.05 / rest_dt) == 128
    dt = np.array(log["dt"][1:])
    assert len(dt) == summary["steps"]
    assert dt.max() <= rest_dt * (1 + 1e-5) and dt.min() > 0.8 * rest_dt
    assert summary["steps"] == SOD_STEPS
