"""Each launch's time per step, every launch synchronised (so the times include each launch's host cost and
its wait), on the uniform periodic box of `gpusph bench throughput` or on Sedov 3D with individual steps.
Usage: python docs/bench/kernel_times.py BACKEND DEVICE PRECISION box N STEPS
       python docs/bench/kernel_times.py BACKEND DEVICE PRECISION sedov N T_START T_END [KEY=VALUE ...]
Prints one JSON line: the wall time per step (timed launches) and, per kernel, ms per step and launches per step."""
import collections, json, sys, time
from gpusph.bench.throughput import uniform_box
from gpusph.run import build_scene
from gpusph.simulation import Parameters, Simulation

backend, device, precision, scene, n = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(float(sys.argv[5]))
if scene == "box":
    particles, domain = uniform_box(n)
    sim = Simulation(particles, domain, Parameters(), backend=backend, device=device, precision=precision)
    steps = int(sys.argv[6])
    advance = lambda: [sim.step(sim.last.dt_next) for _ in range(steps)]
    sim.step(sim.last.dt_next)
else:
    setup = build_scene("sedov", 3, n, ["time_steps=individual"] + sys.argv[8:])[0]
    sim = Simulation(setup.particles, setup.domain, setup.parameters, backend=backend, device=device,
                     precision=precision)
    sim.run(float(sys.argv[6]))
    advance = lambda: sim.run(float(sys.argv[7]))
times, counts = collections.Counter(), collections.Counter()
def timing(name, launch):
    def timed(*args, **given):
        t = time.perf_counter(); launch(*args, **given); sim.backend.synchronize()
        times[name] += time.perf_counter() - t; counts[name] += 1
    return timed
if hasattr(sim, "launches"):
    launches = type(sim.launches)
    plain = launches.__call__  # launches over the active list come through here too, named NAME_active
    launches.__call__ = lambda self, name, count, **given: timing(name, plain)(self, name, count, **given)
else:  # the code before the declare-once layer: a dict of launches by name
    sim.kernels = {name: timing(name, launch) for name, launch in sim.kernels.items()}
s0, t0 = sim.step_count, time.perf_counter()
advance()
sim.backend.synchronize()
wall, steps = time.perf_counter() - t0, sim.step_count - s0
print(json.dumps({"backend": backend, "device": device, "precision": precision, "scene": scene, "n": sim.n,
                  "steps": steps, "ms_per_step": 1e3 * wall / steps,
                  "launched_ms_per_step": 1e3 * sum(times.values()) / steps,
                  "kernels": {k: [round(1e3 * v / steps, 4), round(counts[k] / steps, 2)] for k, v in times.most_common()}}))
