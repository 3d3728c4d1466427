"""Throughput of a full step on a uniform periodic 3D box (the yardstick of the GPU throughput targets).

A step here is everything: grid build and sort, h iteration and density pass, force pass, kick/drift and the
time-step reduction. Compilation is excluded (a warm-up run compiles) and reported separately.
"""

from __future__ import annotations

import platform
import time

import numpy as np

from ..grid import Domain
from ..simulation import Parameters, Particles, Simulation


def uniform_box(n_target: int, seed: int = 0, jitter: float = 0.3):
    """About n_target particles on a jittered cubic lattice in a periodic unit box (rho = 1, P = 1)."""
    per_side = max(4, int(round(n_target ** (1.0 / 3.0))))
    spacing = 1.0 / per_side
    axis = (np.arange(per_side) + 0.5) * spacing
    pos = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    rng = np.random.default_rng(seed)
    pos = np.mod(pos + rng.uniform(-jitter, jitter, pos.shape) * spacing, 1.0)
    n = len(pos)
    vel = rng.normal(0.0, 0.05, pos.shape)  # gentle subsonic motion: viscosity and h iteration stay busy
    particles = Particles(pos=pos, vel=vel, mass=np.full(n, 1.0 / n), entropy=np.full(n, 0.6),
                          h=np.full(n, 2.25 * spacing))
    return particles, Domain(3, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (True, True, True))


def measure(n: int, backend: str, device: str, precision: str, steps: int = 10, warmup: int = 2,
            parameters: Parameters | None = None) -> dict:
    particles, domain = uniform_box(n)
    start = time.perf_counter()
    sim = Simulation(particles, domain, parameters or Parameters(), backend=backend, device=device,
                     precision=precision)
    for _ in range(warmup):
        sim.step(sim.last.dt_next)
    sim.backend.synchronize()
    setup_s = time.perf_counter() - start
    loops_before = sim.h_loops
    start = time.perf_counter()
    for _ in range(steps):
        sim.step(sim.last.dt_next)
    sim.backend.synchronize()
    elapsed = time.perf_counter() - start
    h_loops = (sim.h_loops - loops_before) / (sim.n * steps)
    # one more set of steps with every phase synchronised and timed
    sim.profile = True
    profile_start = time.perf_counter()
    for _ in range(max(2, steps // 3)):
        sim.step(sim.last.dt_next)
    profiled = time.perf_counter() - profile_start
    counts = sim.neighbour_counts()
    phases = {k: v / profiled for k, v in sim.phase_times.items()}
    return {
        "n_particles": sim.n, "backend": backend, "device": device, "precision": precision, "steps": steps,
        "seconds_per_step": elapsed / steps, "particle_steps_per_s": sim.n * steps / elapsed,
        "setup_and_compile_s": setup_s, "phase_fractions": phases,
        "neighbours_mean": float(counts["force"].mean()), "density_loops_per_step": h_loops,
        "candidate_efficiency": float(counts["density"].sum() / counts["candidates"].sum()),
        "device_bytes_per_particle": sim.device_bytes() / sim.n,
        "machine": platform.node(), "processor": platform.processor() or platform.machine(),
    }


def run_throughput(backends=("taichi", "warp"), devices=("cpu",), precisions=("f32", "f64"),
                   sizes=(10**4, 10**5), steps: int = 10, parameters: Parameters | None = None,
                   log=print) -> list[dict]:
    records = []
    for device in devices:
        for backend in backends:
            for precision in precisions:
                for n in sizes:
                    record = measure(int(n), backend, device, precision, steps=steps, parameters=parameters)
                    records.append(record)
                    log(f"{backend}/{device}/{precision} N={record['n_particles']}: "
                        f"{record['particle_steps_per_s']:.3g} particle-steps/s "
                        f"({1e9 / record['particle_steps_per_s']:.1f} ns per particle-step)")
    return records


TABLE_COLUMNS = [("backend", "backend", ""), ("device", "device", ""), ("precision", "precision", ""),
                 ("N", "n_particles", "d"), ("particle-steps/s", "particle_steps_per_s", ".3g"),
                 ("density", "phase_fractions.density", ".0%"), ("force", "phase_fractions.force", ".0%"),
                 ("grid+sort", "phase_fractions.grid", ".0%"), ("integrate", "phase_fractions.integrate", ".0%"),
                 ("host sync", "phase_fractions.host sync", ".0%"),
                 ("h loops", "density_loops_per_step", ".2f"),
                 ("candidates used", "candidate_efficiency", ".0%"),
                 ("bytes/particle", "device_bytes_per_particle", ".0f"), ("setup+compile s", "setup_and_compile_s", ".1f")]
