"""Property-based tests (hypothesis, derandomized so every run checks the same sets): small random particle
sets in a periodic 3D box — random positions, masses within ±20%, thermal states within a factor 3,
velocities up to Mach ~0.5 — keep momentum to round-off, every value finite, and energy to the leapfrog's
order: halving the Courant factor at least halves the energy error over the same time (second order gives 4;
measured 3.2-3.8)."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gpusph.grid import Domain
from gpusph.simulation import Parameters, Particles, Simulation

SETTINGS = settings(max_examples=8, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


def evolve(seed: int, n: int, mach: float, courant: float, t_end: float = 0.05):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0.0, 1.0, (n, 3))
    vel = rng.normal(0.0, mach, (n, 3))  # c ~ 1 at A ~ 1, rho ~ 1
    mass = rng.uniform(0.8, 1.2, n) / n
    entropy = rng.uniform(0.5, 1.5, n)
    domain = Domain(3, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (True, True, True))
    particles = Particles(pos=pos, vel=vel, mass=mass, entropy=entropy, h=np.full(n, 2.0 * n ** (-1.0 / 3.0)))
    sim = Simulation(particles, domain, Parameters(courant=courant), backend="warp", precision="f64")
    sim.run(t_end, max_steps=400)
    return sim


@SETTINGS
@given(seed=st.integers(0, 2 ** 31), n=st.integers(300, 500), mach=st.floats(0.0, 0.5))
def test_random_sets_keep_momentum_and_stay_finite(seed, n, mach):
    sim = evolve(seed, n, mach, 0.15)
    first, last = sim.initial, sim.last
    scale = np.sqrt(2.0 * first.mass * first.e_tot)
    assert np.linalg.norm(np.subtract(last.momentum, first.momentum)) <= 1e-13 * scale
    data = sim.particles()
    for key in ("pos", "vel", "rho", "h", "pressure", "internal_energy"):
        assert np.all(np.isfinite(data[key])), key
    assert np.all(data["h"] > 0) and np.all(data["rho"] > 0)
    assert len(np.unique(data["ids"])) == n


@SETTINGS
@given(seed=st.integers(0, 2 ** 31), n=st.integers(300, 500), mach=st.floats(0.0, 0.3))
def test_random_sets_conserve_energy_to_the_integrators_order(seed, n, mach):
    coarse = evolve(seed, n, mach, 0.15)
    fine = evolve(seed, n, mach, 0.075)
    error = [abs(s.last.e_tot - s.initial.e_tot) / s.initial.e_tot for s in (coarse, fine)]
    assert error[0] <= 5e-3
    assert error[1] <= 0.5 * error[0]
