"""Self-gravity: the tree's force error against direct summation for a range of opening angles, and the time of
each (the tree's build and walk apart) across particle numbers.

States: a Plummer sphere (scale radius 0.3, truncated at 99% of its mass) and Evrard's rho ~ 1/r sphere at t = 0,
both of total mass 1, cold (the force pass adds nothing), softening 0.01. The error of particle i is
|a_tree - a_direct| / |a_direct|; the table gives its median and 99th percentile. Direct summation's rate is
given in pair interactions per second (N^2 per pass).
"""

from __future__ import annotations

import time

import numpy as np

from ..grid import Domain
from ..simulation import Parameters, Particles, Simulation

OPEN = Domain(3, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (False, False, False))
SOFTENING = 0.01
OPENINGS = (0.3, 0.4, 0.5, 0.6, 0.7, 0.8)
COLD = 1e-12


def plummer_sphere(n: int, seed: int = 1, scale: float = 0.3) -> Particles:
    rng = np.random.default_rng(seed)
    radius = scale / np.sqrt(rng.uniform(0.0, 0.99, n) ** (-2.0 / 3.0) - 1.0)
    return _cold(_on_sphere(rng, radius))


def evrard_sphere_state(n: int, seed: int = 1) -> Particles:
    """rho ~ 1/r inside r = 1: M(<r) = r^2, so r = sqrt(uniform)."""
    rng = np.random.default_rng(seed)
    return _cold(_on_sphere(rng, np.sqrt(rng.uniform(0.0, 1.0, n))))


def _on_sphere(rng, radius):
    direction = rng.normal(size=(len(radius), 3))
    return direction / np.linalg.norm(direction, axis=1)[:, None] * radius[:, None]


def _cold(pos):
    n = len(pos)
    return Particles(pos=pos, vel=np.zeros_like(pos), mass=np.full(n, 1.0 / n), entropy=np.full(n, COLD),
                     h=np.full(n, 0.05))


STATES = {"plummer": plummer_sphere, "evrard": evrard_sphere_state}


def _timed(backend, launch, repeat: int) -> float:
    launch()
    backend.synchronize()
    start = time.perf_counter()
    for _ in range(repeat):
        launch()
    backend.synchronize()
    return (time.perf_counter() - start) / repeat


def gravity_alone(sim: Simulation) -> np.ndarray:
    """The gravitational acceleration of every particle (in id order), from a fresh pass: the force pass's
    acceleration is zeroed first."""
    be, a = sim.backend, sim.arrays
    be.copy_into(a["accel"], np.zeros((sim.n, 3)))
    if sim.tree is not None:
        sim.tree.build(sim.bbox)
    sim.launches("gravity_pass", sim.n)
    accel = be.to_numpy(a["accel"]).astype(np.float64)
    return accel[np.argsort(be.to_numpy(a["ids"]))]


def run_gravity(states=("plummer", "evrard"), n: int = 20000, sizes=(1000, 10000, 100000), backend: str = "taichi",
                device: str = "cpu", precision: str = "f32", openings=OPENINGS, direct_limit: int = 200000,
                repeat: int = 3, log=print) -> list[dict]:
    """The error table (``openings`` at ``n`` particles of each state) and the timing table (``sizes``, the
    Plummer sphere, the default opening; direct summation up to ``direct_limit`` particles)."""
    records = []
    for state in states:
        particles = STATES[state](n)
        direct = Simulation(particles, OPEN, Parameters(gravity="direct", softening=SOFTENING), backend=backend,
                            device=device, precision=precision)
        reference = gravity_alone(direct)
        norm = np.linalg.norm(reference, axis=1)
        for theta in openings:
            sim = Simulation(particles, OPEN, Parameters(gravity="tree", softening=SOFTENING, tree_opening=theta),
                             backend=backend, device=device, precision=precision)
            error = np.linalg.norm(gravity_alone(sim) - reference, axis=1) / norm
            walk = _timed(sim.backend, lambda: sim.launches("gravity_pass", sim.n), repeat)
            record = {"table": "error", "state": state, "n_particles": sim.n, "opening": theta,
                      "median_error": float(np.median(error)), "p99_error": float(np.percentile(error, 99)),
                      "max_error": float(error.max()), "walk_ms": walk * 1e3, "nodes": sim.tree.nodes,
                      "backend": backend, "device": device, "precision": precision}
            records.append(record)
            log(f"{state} N={sim.n} theta={theta}: median {record['median_error']:.2e}, 99% "
                f"{record['p99_error']:.2e}, walk {walk * 1e3:.1f} ms")
    for size in sizes:
        particles = plummer_sphere(int(size))
        sim = Simulation(particles, OPEN, Parameters(gravity="tree", softening=SOFTENING), backend=backend,
                         device=device, precision=precision)
        build = _timed(sim.backend, lambda: sim.tree.build(sim.bbox), repeat)
        walk = _timed(sim.backend, lambda: sim.launches("gravity_pass", sim.n), repeat)
        record = {"table": "time", "state": "plummer", "n_particles": sim.n, "opening": Parameters().tree_opening,
                  "build_ms": build * 1e3, "walk_ms": walk * 1e3, "tree_ms": (build + walk) * 1e3,
                  "backend": backend, "device": device,
                  "precision": precision}
        if size <= direct_limit:
            direct = Simulation(particles, OPEN, Parameters(gravity="direct", softening=SOFTENING), backend=backend,
                                device=device, precision=precision)
            direct_s = _timed(direct.backend, lambda: direct.launches("gravity_pass", direct.n), 1)
            record.update(direct_ms=direct_s * 1e3, direct_pairs_per_s=direct.n * (direct.n - 1) / direct_s,
                          tree_speedup=direct_s / (build + walk))
        records.append(record)
        log(f"N={sim.n}: tree build {build * 1e3:.1f} ms + walk {walk * 1e3:.1f} ms"
            + (f", direct {record['direct_ms']:.1f} ms ({record['direct_pairs_per_s']:.3g} pairs/s)"
               if "direct_ms" in record else ""))
    return records


ERROR_COLUMNS = [("state", "state", ""), ("N", "n_particles", "d"), ("theta", "opening", ".1f"),
                 ("median error", "median_error", ".2e"), ("99% error", "p99_error", ".2e"),
                 ("max error", "max_error", ".2e"), ("walk ms", "walk_ms", ".1f")]
TIME_COLUMNS = [("N", "n_particles", "d"), ("theta", "opening", ".1f"), ("tree build ms", "build_ms", ".1f"),
                ("tree walk ms", "walk_ms", ".1f"), ("direct ms", "direct_ms", ".1f"),
                ("direct pairs/s", "direct_pairs_per_s", ".3g"), ("tree speed-up", "tree_speedup", ".1f")]
