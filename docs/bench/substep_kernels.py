"""Each kernel's time per sub-step (every launch synchronised): Sedov 3D n = 32, individual steps, t = 0.002 to 0.02.
Usage: python docs/bench/substep_kernels.py BACKEND [KEY=VALUE ...]   (CPU, f32; the settings added to the scene's)"""
import sys, time, collections
from gpusph.run import build_scene
from gpusph.simulation import Simulation
backend = sys.argv[1]
setup = build_scene("sedov", 3, 32, ["time_steps=individual"] + sys.argv[2:])[0]
sim = Simulation(setup.particles, setup.domain, setup.parameters, backend=backend, device="cpu", precision="f32")
sim.run(0.002)
times, counts = collections.Counter(), collections.Counter()
L = sim.launches
orig_call = type(L).__call__  # launches over the active list come through here too, named NAME_active
def call(self, name, n, **kw):
    t = time.perf_counter(); r = orig_call(self, name, n, **kw); sim.backend.synchronize()
    times[name] += time.perf_counter() - t; counts[name] += 1; return r
type(L).__call__ = call
s0 = sim.step_count; t0 = time.perf_counter()
sim.run(0.02)
wall = time.perf_counter() - t0; n = sim.step_count - s0
print(backend, "substeps", n, "wall", round(wall, 2), "kernels", round(sum(times.values()), 2))
for k, v in times.most_common(14):
    print(f"  {k:32s} {1e3*v/n:7.3f} ms/substep  {counts[k]/n:5.2f} per substep")
