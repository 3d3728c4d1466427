"""Time to solution: individual time steps against the global step, and the neighbour search across a range of h.

``run_timesteps``: each scene to its end time with the global step, with individual time steps (power-of-two
bins with the limiter) and with individual steps without the limiter: sub-steps, particle updates (density
and force passes) per particle, loop time, updates per second, the scene's error metric and the energy error,
side by side.

``run_neighbours``: the neighbour search on states with a range of h (a uniform box, the 3D Sedov blast at its
end, an Evrard-like sphere with rho ~ 1/r) with one grid and with one grid per octave of h: candidates visited
per neighbour found and the density and force passes' time per particle (the h iteration included).
"""

from __future__ import annotations

import time

import numpy as np

from ..grid import Domain
from ..run import build_scene, run_scene
from ..scenes.lattice import cubic_lattice
from ..simulation import Parameters, Particles, Simulation
from ..source.fields import MAX_LEVELS
from .throughput import uniform_box

# without the limiter the blast runs into particles asleep for the whole run and energy grows by its order: the
# blow-up guard is off there, so that the run ends and its errors are measured
MODES = (("global", ["time_steps=global"]), ("individual", ["time_steps=individual"]),
         ("individual, no limiter", ["time_steps=individual", "limiter_factor=0", "energy_guard=0"]))
# (scene, dim, n, the metric reported)
CASES = (("sedov", 3, 32, "shock_radius_error"),)
# each scene's metric in the time-to-solution table (``--scenes``), and the resolution it is run at
SCENE_METRICS = {"sod": "L1_density", "sedov": "shock_radius_error", "noh": "post_shock_density_error",
                 "gresho": "L1_vphi", "kh": "mode_amplitude", "square": "interface_displacement",
                 "blob": "surviving_fraction", "mixing": "entropy_change"}


def run_timesteps(cases=CASES, backend: str | None = None, device: str = "cpu", precision: str = "f32",
                  modes=MODES, extra=(), log=print) -> list[dict]:
    records = []
    for scene, dim, n, metric in cases:
        for mode, settings in modes:
            summary = run_scene(scene, dim=dim, n=n, backend=backend, device=device, precision=precision,
                                settings=[*settings, *extra], progress=False).summary
            metrics = summary.get("metrics", {})
            record = {"scene": scene, "dim": dim, "n": n, "n_particles": summary["n_particles"], "mode": mode,
                      "settings": " ".join([*settings, *extra]), "backend": summary["backend"], "device": device,
                      "precision": precision, "steps": summary["steps"],
                      "updates_per_particle": summary["updates_per_particle"], "loop_s": summary["loop_s"],
                      "updates_per_s": summary["particle_steps_per_s"], "metric": metric,
                      "error": metrics.get(metric), "energy_error": summary["energy_error"],
                      "max_energy_error": summary["max_energy_error"], "metrics": metrics}
            records.append(record)
            error = f"{record['error']:+.4g}" if isinstance(record["error"], float) else "-"
            log(f"{scene} {dim}D n={n} {mode}: {record['steps']} steps, {record['updates_per_particle']:.1f} "
                f"updates per particle, {record['loop_s']:.2f} s, {metric} {error}, "
                f"energy error {record['energy_error']:+.2e}")
    return records


def evrard_sphere(n_target: int = 20000, u: float = 0.05, gamma: float = 5.0 / 3.0):
    """An Evrard (1988)-like gas sphere without gravity: M = R = 1, rho = 1 / (2 pi r), u = 0.05, in an open box
    (a cubic lattice inside the unit sphere stretched radially, r -> r^(3/2), so that M(<r) = r^2)."""
    spacing = (4.0 / 3.0 * np.pi / n_target) ** (1.0 / 3.0)
    pos = cubic_lattice((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0), spacing, 3)
    r = np.sqrt(np.sum(pos ** 2, axis=1))
    pos = pos[(r < 1.0) & (r > 0.0)]
    r = r[(r < 1.0) & (r > 0.0)]
    pos = pos * np.sqrt(r)[:, None]
    r_new = r ** 1.5
    n = len(pos)
    mass = np.full(n, 1.0 / n)
    rho = 1.0 / (2.0 * np.pi * r_new)
    entropy = (gamma - 1.0) * u / rho ** (gamma - 1.0)
    h = 2.0 * (mass / rho) ** (1.0 / 3.0)
    domain = Domain(3, (-1.0, -1.0, -1.0), (0.0, 0.0, 0.0), (False, False, False))
    return Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=entropy, h=h), domain


def sedov_end_state(n: int = 32, backend: str | None = None, device: str = "cpu"):
    """The 3D Sedov blast (n per unit length) at its end time, as particles."""
    prepared = build_scene("sedov", 3, n, ["time_steps=individual"])
    data = run_scene("sedov", dim=3, n=n, backend=backend, device=device, progress=False, prepared=prepared).particles
    setup = prepared[0]
    particles = Particles(pos=data["pos"], vel=data["vel"], mass=data["mass"], entropy=data["entropy"],
                          h=data["h"], ids=data["ids"])
    return particles, setup.domain


def _time_passes(sim: Simulation, repeats: int) -> float:
    """The best time of a density pass (with its grid build) and a force pass, over ``repeats`` tries."""
    best = float("inf")
    for _ in range(repeats):
        sim.backend.synchronize()
        start = time.perf_counter()
        sim.compute_forces()
        sim.backend.synchronize()
        best = min(best, time.perf_counter() - start)
    return best


def run_neighbours(states=("uniform box", "sedov end", "evrard-like sphere"), levels=(1, 2, 3, MAX_LEVELS),
                   backend: str | None = None, device: str = "cpu", precision: str = "f32", n: int = 32768,
                   repeats: int = 3, log=print) -> list[dict]:
    makers = {"uniform box": lambda: uniform_box(n), "sedov end": lambda: sedov_end_state(32, backend, device),
              "evrard-like sphere": lambda: evrard_sphere(n)}
    records = []
    for state in states:
        particles, domain = makers[state]()
        for level_count in levels:
            parameters = Parameters(grid_levels=level_count)
            if state == "sedov end":
                parameters.courant = 0.075
            sim = Simulation(particles, domain, parameters, backend=backend, device=device, precision=precision)
            counts = sim.neighbour_counts()
            seconds = _time_passes(sim, repeats)
            h = sim.backend.to_numpy(sim.arrays["h"])
            record = {"state": state, "grid_levels": level_count, "levels_used": len(sim.grid.plan),
                      "n_particles": sim.n, "h_range": float(h.max() / h.min()),
                      "force_neighbours": float(counts["force"].mean()),
                      "candidates": float(counts["candidates"].mean()),
                      "used_fraction": float(counts["force"].sum() / counts["candidates"].sum()),
                      "passes_ms": 1e3 * seconds, "updates_per_s": sim.n / seconds, "backend": sim.backend.name,
                      "device": device, "precision": precision}
            records.append(record)
            log(f"{state} ({record['h_range']:.1f}x in h), {level_count} level(s) ({record['levels_used']} used): "
                f"{record['candidates']:.0f} candidates for {record['force_neighbours']:.0f} neighbours "
                f"({record['used_fraction']:.1%}), {1e3 * seconds:.1f} ms per density + force pass, "
                f"{record['updates_per_s']:.3g} updates/s")
    return records
