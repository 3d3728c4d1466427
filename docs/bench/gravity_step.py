"""One full SPH + self-gravity step of the Evrard sphere (global step), phase by phase: the ratio of gravity
to hydrodynamics time at a given particle number. Usage: python docs/bench/gravity_step.py N_ACROSS BACKEND DEVICE
[PRECISION] (N_ACROSS = the scene's --n: 268 gives 1.0e7 particles). Prints one JSON line."""

import json
import sys
import time

from gpusph.run import build_scene
from gpusph.simulation import Simulation

n, backend, device = int(sys.argv[1]), sys.argv[2], sys.argv[3]
precision = sys.argv[4] if len(sys.argv) > 4 else "f32"
setup = build_scene("evrard", n=n, settings=["time_steps=global", "ic=lattice"])[0]
start = time.perf_counter()
sim = Simulation(setup.particles, setup.domain, setup.parameters, backend=backend, device=device,
                 precision=precision)
for _ in range(2):
    sim.step(sim.last.dt_next)
sim.backend.synchronize()
setup_s = time.perf_counter() - start
sim.profile, sim.phase_times = True, {}
steps = 3
start = time.perf_counter()
for _ in range(steps):
    sim.step(sim.last.dt_next)
sim.backend.synchronize()
wall = (time.perf_counter() - start) / steps
phases = {k: v / steps for k, v in sim.phase_times.items()}
hydro = phases.get("density", 0.0) + phases.get("force", 0.0)
print(json.dumps({"n_particles": sim.n, "backend": backend, "device": device, "precision": precision,
                  "seconds_per_step": wall, "phase_seconds": phases, "gravity_over_hydro": phases["gravity"] / hydro,
                  "tree_nodes": sim.tree.nodes, "setup_and_compile_s": setup_s, "device_bytes": sim.device_bytes()}))
