"""The cost of a distributed step: the uniform periodic box of ``gpusph bench throughput`` on R ranks.

    python docs/bench/mpi_scaling.py N BACKEND DEVICE PRECISION STEPS            # one process (the baseline)
    mpiexec -n R python docs/bench/mpi_scaling.py N BACKEND DEVICE PRECISION STEPS

prints one JSON line (from rank 0): seconds per step, particle-steps/s, and per step the time of the
download, the decomposition, the migration, the halo copies, the install and the halo's density results (the
slowest rank's; each exchange after a barrier, whose time is the "wait" for slower ranks), the halo rows per own
row, and the load imbalance.
"""

import json
import platform
import sys
import time

import numpy as np

from gpusph import parallel
from gpusph.bench.throughput import uniform_box
from gpusph.simulation import Parameters, Simulation


def main():
    n, backend, device, precision = int(float(sys.argv[1])), sys.argv[2], sys.argv[3], sys.argv[4]
    steps = int(sys.argv[5]) if len(sys.argv) > 5 else 5
    comm = parallel.world()
    particles, domain = uniform_box(n)
    started = time.perf_counter()
    if comm is None:
        sim = Simulation(particles, domain, Parameters(), backend=backend, device=device, precision=precision)
    else:
        from gpusph.parallel.simulation import DistributedSimulation

        parallel.pick_local_gpu(device)
        sim = DistributedSimulation(particles, domain, Parameters(), backend=backend, device=device,
                                    precision=precision, comm=comm)
    if comm is not None:
        sim.measure_waits = True  # the exchanges' times without the waits for slower ranks
    sim.step(sim.last.dt_next)  # compiles what the first step compiles
    sim.backend.synchronize()
    setup_s = time.perf_counter() - started
    exchange = dict(getattr(sim, "exchange_times", {}))
    if comm is not None:
        comm.Barrier()
    start = time.perf_counter()
    for _ in range(steps):
        sim.step(sim.last.dt_next)
    sim.backend.synchronize()
    if comm is not None:
        comm.Barrier()
    per_step = (time.perf_counter() - start) / steps
    record = {"n_particles": sim.particle_count, "ranks": 1 if comm is None else comm.Get_size(),
              "backend": backend, "device": device, "precision": precision, "steps": steps,
              "seconds_per_step": per_step, "particle_steps_per_s": sim.particle_count / per_step,
              "setup_and_compile_s": setup_s, "machine": platform.node(),
              "processor": platform.processor() or platform.machine()}
    if comm is not None:
        mine = {k: (v - exchange.get(k, 0.0)) / steps for k, v in sim.exchange_times.items()}
        everyone = comm.gather({"exchange": mine, "own": sim.n_own, "halo": sim.n - sim.n_own}, root=0)
        if comm.Get_rank() != 0:
            return
        own = np.array([e["own"] for e in everyone])
        record.update(
            exchange_s_per_step={k: max(e["exchange"][k] for e in everyone) for k in mine},
            exchange_fraction=max(sum(v for k, v in e["exchange"].items() if k != "wait") for e in everyone)
            / per_step,
            halo_per_own=float(sum(e["halo"] for e in everyone) / own.sum()),
            imbalance=float(own.max() / own.mean() - 1), own_rows=own.tolist())
    print(json.dumps(record), flush=True)


if __name__ == "__main__":
    main()
