"""The force pass over K active particles of a Sedov 3D state (individual steps): time per launch and per particle
update against K, to see where a sub-step's pass stops costing in proportion to its active particles.
Usage: [LANES=L1,L2,...] python docs/bench/active_pass_times.py BACKEND DEVICE PRECISION N T K1,K2,... [KEY=VALUE ...]
The state is the run's at time T; the K particles are those of the deepest time bins (a sub-step's active
particles are of its deepest bins), ties in particle order, or K spread evenly over the particles (the cell
order, so over the box), launched as a sub-step launches it (its walks dealt out to lanes where they fit:
``walk_lanes=1`` for one thread per particle); LANES: the deepest selections again with each of these lane counts
(the same compiled lane kernels, the count a run-time parameter). Prints one JSON line per (selection, K) and one for the pass over every particle, then
for each the particles' smoothing lengths and the neighbours and candidates their walks visit (mean, largest)."""
import json, os, sys, time

import numpy as np

from gpusph.run import build_scene
from gpusph.simulation import Simulation

backend, device, precision, n, t_state = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), float(sys.argv[5])
counts = [int(float(k)) for k in sys.argv[6].split(",")]  # K
setup = build_scene("sedov", 3, n, ["time_steps=individual"] + sys.argv[7:])[0]
sim = Simulation(setup.particles, setup.domain, setup.parameters, backend=backend, device=device,
                 precision=precision)
sim.run(t_state)
be, arrays = sim.backend, sim.arrays
saved = be.to_numpy(arrays["active_list"])
time_bin = be.to_numpy(arrays["time_bin"])
deepest_first = np.argsort(-time_bin, kind="stable")


def chosen_particles(selection, k):
    """The k particles of a selection (their indices in the current particle order)."""
    if selection == "deepest":
        return deepest_first[:k]
    if selection == "all":
        return np.arange(sim.n)
    return np.linspace(0, sim.n - 1, k).astype(np.int64)


def timed(launch, repeats=None):
    launch()
    be.synchronize()
    repeats = repeats or 5
    start = time.perf_counter()
    for _ in range(repeats):
        launch()
    be.synchronize()
    return (time.perf_counter() - start) / repeats


def time_pass(selection, k):
    """The force pass over the k particles of a selection, launched as a sub-step launches it; one JSON line."""
    chosen = chosen_particles(selection, k)
    listed = saved.copy()
    listed[:k] = np.sort(chosen)
    be.copy_into(arrays["active_list"], listed)
    seconds = timed(lambda: sim._launch_active("force_pass", k), repeats=20 if k < sim.n // 10 else 5)
    print(json.dumps({"backend": backend, "device": device, "precision": precision, "n": sim.n, "t": t_state,
                      "selection": selection, "k": k, "lanes": sim.lanes_of("force_pass", k),
                      "bins": [int(time_bin[chosen].min()), int(time_bin[chosen].max())], "ms": 1e3 * seconds,
                      "us_per_update": 1e6 * seconds / k}), flush=True)


whole = timed(lambda: sim.launches("force_pass", sim.n))
print(json.dumps({"backend": backend, "device": device, "precision": precision, "n": sim.n, "t": t_state,
                  "selection": "all", "k": sim.n, "ms": 1e3 * whole, "us_per_update": 1e6 * whole / sim.n}))
for selection in ("deepest", "spread"):
    for k in counts:
        if k <= sim.n:
            time_pass(selection, k)
for lanes in [int(x) for x in os.environ.get("LANES", "").split(",") if x] if sim.walk_lanes > 1 else []:
    sim.walk_lanes = lanes
    sim.rows.set_int(walk_lanes=lanes)
    sim.rows.upload()
    for k in counts:
        if k <= sim.n:
            time_pass("deepest", k)
be.copy_into(arrays["active_list"], saved)
# what the walks of those particles visit (on a grid built anew for the same state; keyed by particle id)
ids = be.to_numpy(arrays["ids"])
h = be.to_numpy(arrays["h"])
visited = sim.neighbour_counts()
for selection in ("deepest", "spread", "all"):
    for k in (counts if selection != "all" else [sim.n]):
        if k > sim.n:
            continue
        chosen = chosen_particles(selection, k)
        row = {"selection": selection, "k": k, "h_mean": float(h[chosen].mean()), "h_max": float(h[chosen].max())}
        for key in ("force", "candidates"):
            values = visited[key][ids[chosen]]
            row[key] = [float(values.mean()), int(values.max())]
        print(json.dumps(row), flush=True)
