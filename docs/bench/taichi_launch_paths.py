"""Which of Taichi's launch paths agree: Sedov 3D n = 16 runs in one process, in the order argv[1] gives (f: the fast
launch path, p: Taichi's own), each printed as a digest of its particles.
Usage: python docs/bench/taichi_launch_paths.py ffpp [individual|global] [cuda|cpu]
PROBE_FAST_MATH=0: Taichi initialised with fast_math off (before the backend, which then keeps it)."""
import hashlib, os, sys
import numpy as np
from gpusph.backends.taichi_backend import TaichiBackend
from gpusph.run import build_scene
from gpusph.simulation import Simulation

order, steps = sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else "individual"
device = sys.argv[3] if len(sys.argv) > 3 else "cuda"
if os.environ.get("PROBE_FAST_MATH") == "0":
    import taichi as ti
    from gpusph.backends import taichi_backend
    ti.init(arch=ti.cuda if device == "cuda" else ti.cpu, default_fp=ti.f64, default_ip=ti.i32, offline_cache=True,
            fast_math=False)
    taichi_backend._initialised_arch = device
out = []
for c in order:
    backend = TaichiBackend(device, "f32")
    backend.fast_launch = c == "f"
    setup = build_scene("sedov", 3, 16, [f"time_steps={steps}"])[0]
    sim = Simulation(setup.particles, setup.domain, setup.parameters, backend=backend)
    sim.run(0.01, max_steps=60)
    p = sim.particles()
    data = b"".join(np.ascontiguousarray(p[k]).tobytes() for k in ("pos", "vel", "rho", "h", "entropy"))
    digest = hashlib.sha1(data).hexdigest()[:12]
    out.append(f"{c}:{digest}:{sim.step_count}")
print(steps, order, " ".join(out), flush=True)
