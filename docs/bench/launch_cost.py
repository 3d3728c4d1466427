"""What a launch costs the host and what it costs in all: Sedov 3D with individual steps, stopped at T, then
each kernel below launched REPEAT times over K particles (the active ones' kernels over the first K of the
active list): host microseconds per launch (issued, not waited for) and wall microseconds per launch (issued
and waited for, every REPEAT launches once).
Usage: python docs/bench/launch_cost.py BACKEND DEVICE N T K [REPEAT]   (one JSON line; GPUSPH_WARP_LAUNCH=plain
for Warp's plain launch path, GPUSPH_TAICHI_LAUNCH=plain for Taichi's)"""
import json, os, sys, time
from gpusph.run import build_scene
from gpusph.simulation import Simulation

backend, device, n, t, k = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
repeat = int(sys.argv[6]) if len(sys.argv) > 6 else 200
setup = build_scene("sedov", 3, n, ["time_steps=individual"])[0]
sim = Simulation(setup.particles, setup.domain, setup.parameters, backend=backend, device=device, precision="f32")
sim.run(t)
sizes = {"force_pass_active": k, "density_pass_active": k, "close_and_open_active": k, "drift": sim.n,
         "reduce": sim.reduction.blocks, "count_active": sim.active_blocks, "scan_active": 1}
result = {"backend": backend, "device": device, "n": sim.n, "t": t, "k": k,
          "launch_path": os.environ.get("GPUSPH_WARP_LAUNCH" if backend == "warp" else "GPUSPH_TAICHI_LAUNCH",
                                        "default"), "us_per_launch": {}}
be = sim.backend
for name in sizes:  # threads of each kernel timed
    if name not in sim.launches.kernels:
        continue
    for _ in range(3):
        sim.launches(name, sizes[name])
    be.synchronize()
    start = time.perf_counter()
    for _ in range(repeat):
        sim.launches(name, sizes[name])
    issued = time.perf_counter() - start
    be.synchronize()
    waited = time.perf_counter() - start
    result["us_per_launch"][name] = {"host": round(1e6 * issued / repeat, 1), "wall": round(1e6 * waited / repeat, 1),
                                     "threads": sizes[name]}
print(json.dumps(result), flush=True)
