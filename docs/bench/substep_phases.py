"""Where a sub-step's time goes: Sedov 3D with individual time steps, every phase synchronised and timed.
Usage: python docs/bench/substep_phases.py N BACKEND T_END [cuda|cpu]   (one JSON line: ms per sub-step by phase)"""
import json, sys, time
from gpusph.run import build_scene
from gpusph.simulation import Simulation

n, backend, t_end = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
device = sys.argv[4] if len(sys.argv) > 4 else "cuda"
setup = build_scene("sedov", 3, n, ["time_steps=individual"])[0]
sim = Simulation(setup.particles, setup.domain, setup.parameters, backend=backend, device=device, precision="f32")
sim.run(0.001)
sim.backend.synchronize()
start, steps0, upd0, builds0 = time.perf_counter(), sim.step_count, sim.updates, sim.grid_builds
sim.run(t_end / 2)
sim.backend.synchronize()
plain = time.perf_counter() - start
steps1, upd1 = sim.step_count, sim.updates
sim.profile = True
start = time.perf_counter()
sim.run(t_end)
sim.backend.synchronize()
profiled = time.perf_counter() - start
substeps = sim.step_count - steps1
print(json.dumps({"n": sim.n, "backend": backend, "unprofiled_s_per_substep": plain / max(steps1 - steps0, 1),
                  "active_fraction": (upd1 - upd0) / max(steps1 - steps0, 1) / sim.n,
                  "profiled_s_per_substep": profiled / max(substeps, 1), "grid_builds": sim.grid_builds - builds0,
                  "substeps": sim.step_count - steps0,
                  "phase_ms_per_substep": {k: 1e3 * v / max(substeps, 1) for k, v in sim.phase_times.items()}}),
      flush=True)
