"""Running a scene end to end: build it, evolve it, write snapshots, the run log and the comparison."""

from __future__ import annotations

import math
import os
import signal
import sys
import threading
import time as wallclock
from dataclasses import asdict, dataclass, replace

import numpy as np

from . import __version__, parallel
from .errors import Terminated, UserError
from .io.checkpoint import read_checkpoint, write_checkpoint
from .io.diagnostics import atomic_write_text, read_diagnostic_rows, write_diagnostics, write_json
from .io.rundir import MARKER, STOP_FILE, RunDirectory
from .io.snapshot import STANDARD_DATASETS, multi_file_name, snapshot_name, write_snapshot
from .scenes import SCENES
from .scenes.base import parse_settings
from .simulation import Parameters, Simulation, check_neighbour_number
from .source.fields import snapshot_names

MAX_SNAPSHOTS = 100_000  # a run's snapshot times are an array: more is a typo, not a plan
# a run without cooling whose total energy moved by more than this says so (the blow-up guard,
# Parameters.energy_guard, stops it at 0.5); Springel's entropy-wbar row of the Sedov comparison is at 8e-2
ENERGY_WARNING = 0.05
# a run projected (from its pace after PROJECTION_AFTER s) to need more than PROJECTION_WARNING s says so once
PROJECTION_AFTER = 10.0
PROJECTION_WARNING = 3600.0


def write_particles(path: str, sim: Simulation, data: dict, parameters: dict, files=None) -> None:
    """The snapshot of ``data`` (``sim.particles()`` at ``sim.time``): every field with a snapshot name
    (``fields.snapshot_names``), floats in the run's precision; ``files``: (files, particles in all) where
    ``data`` is one rank's file of a multi-file snapshot."""
    d = sim.domain
    datasets = {name: data[key] if name == "ParticleIDs" else data[key].astype(sim.backend.np_real)
                for key, name in snapshot_names(sim.config).items()}
    # periodic axes in [0, BoxSize) as GADGET writes them (yt then places the box); the run's own frame is the
    # file's plus BoxOrigin (``read_snapshot`` adds it back)
    periodic = np.array([a < d.dim and d.periodic[a] for a in range(3)])
    origin = np.where(periodic, d.lower, 0.0)
    if np.any(origin != 0):
        shifted = (data["pos"] - origin).astype(sim.backend.np_real)
        edge = np.asarray(d.size, dtype=shifted.dtype)[periodic]
        inside = shifted[:, periodic]  # a wrapped coordinate may round onto the far edge
        shifted[:, periodic] = np.where(inside >= edge, 0, np.maximum(inside, 0))
        datasets["Coordinates"] = shifted
    extra = {name: datasets.pop(name) for name in list(datasets) if name not in STANDARD_DATASETS
             and name != "ParticleIDs"}  # e.g. self-gravity's Potential and Acceleration
    attributes = {"Code": "gpusph " + __version__, "BoxOrigin": origin,
                  "Periodic": periodic.astype(np.int32),
                  # GADGET-4's unit attributes: the run's code units, as given (no conversion)
                  "UnitLength_in_cm": 1.0, "UnitMass_in_g": 1.0, "UnitVelocity_in_cm_per_s": 1.0}
    write_snapshot(path, time=sim.time, box_size=tuple(float(s) for s in d.size), dim=d.dim, datasets=datasets,
                   extra_datasets=extra, attributes=attributes, parameters=parameters, gamma=sim.parameters.gamma,
                   convention=sim.parameters.snapshot_format, files=files)


@dataclass
class RunResult:
    """What a scene's run returns: its JSON-able ``summary`` (also readable by key: ``result["metrics"]``)
    and the host copy of the final ``particles`` (``Simulation.particles()``)."""

    summary: dict
    particles: dict

    def __getitem__(self, key: str):
        return self.summary[key]

    def get(self, key: str, default=None):
        return self.summary.get(key, default)


def duration(seconds: float) -> str:
    """A wall time as people say it: 42 s, 7.5 min, 3.2 h, 12 days."""
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= 2 * size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.2g} s"


class Progress:
    """A one-line progress bar on stderr (a line per 10% when stderr is not a terminal), with the time left at
    the pace so far; and, whatever ``enabled``, one warning where that pace projects a run of more than
    PROJECTION_WARNING seconds (measured from PROJECTION_AFTER seconds on)."""

    def __init__(self, t_end: float, enabled: bool = True):
        self.t_end, self.enabled = t_end, enabled
        self.tty = sys.stderr.isatty()
        self.last_print = 0.0
        self.last_decile = -1
        self.start = wallclock.perf_counter()
        self.t_start = self.first_step = None  # the time and step count before the first step, at its end
        self.warned = False

    def remaining(self, sim: Simulation, elapsed: float) -> float | None:
        """Seconds to t_end at the pace so far (None before any simulated time has passed)."""
        advanced = sim.time - self.t_start
        return elapsed * (self.t_end - sim.time) / advanced if advanced > 0 else None

    def update(self, sim: Simulation) -> None:
        now = wallclock.perf_counter()
        if self.t_start is None:
            self.t_start, self.first_step = sim.time - sim.last.dt, sim.step_count - 1
        elapsed = now - self.start
        left = self.remaining(sim, elapsed)
        steps = sim.step_count - self.first_step
        rate = f"  {steps / elapsed:.3g} steps/s" if elapsed > 0 else ""
        if not self.warned and elapsed > PROJECTION_AFTER and left is not None and left > PROJECTION_WARNING:
            self.warned = True
            sys.stderr.write(f"{'' if not self.tty or not self.enabled else chr(10)}gpusph: warning: at this pace "
                             f"(step {sim.step_count}, dt {sim.last.dt:.3g}, {elapsed / steps:.3g} s "
                             f"a step) the run needs about {duration(left)} more to t = {self.t_end:.4g}; h spans "
                             f"{sim.h_min:.3g} to {sim.h_max:.3g}\n")
        if not self.enabled:
            return
        fraction = min(sim.time / self.t_end, 1.0) if self.t_end > 0 else 1.0
        decile = int(fraction * 10)
        eta = f"  {duration(left)} left" if left is not None and fraction < 1 else ""
        if self.tty and (now - self.last_print > 0.2 or fraction >= 1):
            bar = "#" * int(30 * fraction)
            sys.stderr.write(f"\r[{bar:<30}] t = {sim.time:.4g} / {self.t_end:.4g}  step {sim.step_count}  "
                             f"{elapsed:.1f} s{rate}{eta}   ")
            sys.stderr.flush()
            self.last_print = now
        elif not self.tty and decile > self.last_decile:
            sys.stderr.write(f"t = {sim.time:.4g} / {self.t_end:.4g}  step {sim.step_count}  {elapsed:.1f} s{rate}"
                             f"{eta}\n")
            self.last_decile = decile

    def close(self) -> None:
        if self.enabled and self.tty:
            sys.stderr.write("\n")


CONFIG_NAME = "config.toml"  # the run's resolved options, beside its snapshots: --config reruns it


def toml_literal(value) -> str:
    """A single value as TOML writes it (a float to the bit: repr)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(value) if isinstance(value, float) else str(value)


def resolved_config(record: dict, scene_settings: dict) -> str:
    """TOML of a run's resolved options, every parameter it ran with and its scene settings as given (before a
    scene fills in what they imply, such as a Sod variant's states): ``--config`` reruns it."""

    lines = [f"# gpusph {__version__}: the options of this run; gpusph run {record['scene']} --config FILE reruns it",
             f'scene = "{record["scene"]}"']
    for key in ("dim", "n", "backend", "device", "precision", "t_end", "snap_every"):
        lines.append(f"{key} = {toml_literal(record[key])}")
    lines.append("")
    lines.append("[set]")
    values = {**{k: v for k, v in record["parameters"].items() if v is not None}, **scene_settings}
    lines += [f"{key} = {toml_literal(value)}" for key, value in values.items()]
    return "\n".join(lines) + "\n"


class StopRequests:
    """Ctrl-C, SIGTERM and a STOP file, taken at the end of the step under way (``requested``) so that the
    run's state is whole when it is written; a second Ctrl-C stops at once. Installed only in the main thread
    (signals cannot be caught elsewhere)."""

    def __init__(self, stop_file: str | None):
        self.stop_file, self.pending, self.saved = stop_file, None, {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for signum, cause in ((signal.SIGINT, KeyboardInterrupt), (signal.SIGTERM, Terminated)):
                self.saved[signum] = signal.signal(signum, lambda *_, c=cause: self._request(c))
        return self

    def _request(self, cause) -> None:
        if self.pending is KeyboardInterrupt and cause is KeyboardInterrupt:
            raise KeyboardInterrupt  # the second Ctrl-C: now
        self.pending = cause

    def requested(self):
        if self.pending is None and self.stop_file and os.path.exists(self.stop_file):
            os.remove(self.stop_file)
            self.pending = KeyboardInterrupt
        return None if self.pending is None else self.pending()

    def __exit__(self, *exc) -> None:
        for signum, handler in self.saved.items():
            signal.signal(signum, handler)


def build_scene(scene: str, dim: int | None = None, n: int | None = None, settings=()):
    if scene not in SCENES:
        raise UserError(f"unknown scene '{scene}' (choose from {', '.join(SCENES)})")
    module = SCENES[scene]
    dim = module.DIMS[0] if dim is None else dim
    if dim not in module.DIMS:
        raise UserError(f"{scene} runs in {', '.join(map(str, module.DIMS))}D, not {dim}D")
    n = module.DEFAULT_N[dim] if n is None else n
    if n < 1:
        raise UserError(f"--n must be positive (got {n})")
    physics, scene_settings = parse_settings(settings, module.SETTINGS)
    parameters = replace(Parameters(), **{**getattr(module, "DEFAULT_PARAMETERS", {}), **physics})
    parameters.check()
    return module.build(dim, n, scene_settings, parameters), dim, n, scene_settings


def run_scene(scene: str, dim: int | None = None, n: int | None = None, backend: str | None = None,
              device: str | None = None, precision: str = "f64", t_end: float | None = None,
              out: str | None = None, snap_every: float | None = None, settings=(), progress: bool = True,
              max_steps: int | None = None, prepared: tuple | None = None, resume: bool = False,
              checkpoint_every: float | None = None) -> RunResult:
    """Run a scene; returns a summary (metrics against the reference, timings, conservation). Its
    ``history`` holds (time, metrics) at t = 0 and every snapshot time, with or without ``out``; ``metrics``
    is the last of them. ``prepared``: what ``build_scene`` returned for these arguments, when the caller
    needed the setup before the run (it is not built again). ``out`` is locked for the run
    (``io.rundir.RunDirectory``); the run writes ``out/checkpoint.hdf5`` at every snapshot, every
    ``checkpoint_every`` seconds of wall time and where it is stopped (Ctrl-C, SIGTERM, a file ``out/STOP``: at the
    end of the step under way), and ``resume`` continues the run in ``out`` from it (the scene, its settings,
    backend, device and precision are the checkpoint's), to the bit as the uninterrupted run."""
    resumed = None  # (arrays, host state, run record) of the checkpoint resumed from
    if resume:
        if not out:
            raise UserError("--resume needs the run's directory")
        resumed = read_checkpoint(out)
        record = resumed[2]
        if record["scene"] != scene:
            raise UserError(f"--resume {out}: the checkpoint is of scene {record['scene']}, not {scene}")
        scene, dim, n, settings = record["scene"], record["dim"], record["n"], record["settings"]
        backend, device, precision = record["backend"], record["device"], record["precision"]
        snap_every = record["snap_every"] if snap_every is None else snap_every
        t_end = record["t_end"] if t_end is None else t_end
    comm = parallel.world()
    if comm is not None and (resume or checkpoint_every is not None):
        raise UserError("checkpoints and --resume are not distributed yet: run them in one process")
    prepared = prepared or build_scene(scene, dim, n, settings)
    if comm is not None:
        from .parallel.simulation import check_parameters

        check_parameters(prepared[0].parameters)
    t_end, snap_every = run_times(prepared[0], t_end, snap_every, max_steps)
    check_neighbour_number(prepared[0].particles.mass, prepared[0].parameters, prepared[1])
    arguments = dict(scene=scene, dim=dim, n=n, backend=backend, device=device, precision=precision, t_end=t_end,
                     snap_every=snap_every, settings=settings, progress=progress, max_steps=max_steps,
                     prepared=prepared, resumed=resumed, checkpoint_every=checkpoint_every, comm=comm,
                     shared_out=out)
    if comm is not None and comm.Get_rank() != 0:  # rank 0 writes the run's files (each a multi-file part)
        out = None
        arguments["progress"] = False
    if not out:  # every input checked before anything is written
        return _run_scene(**arguments, out=None, directory=None)
    with RunDirectory(out) as directory:
        return _run_scene(**arguments, out=out, directory=directory)


def run_times(setup, t_end: float | None, snap_every: float | None, max_steps: int | None) -> tuple[float, float]:
    """The end time and the time between snapshots (the scene's where not given), checked."""
    if t_end is None and math.isnan(setup.t_end):
        raise UserError("initial conditions from a file have no end time of their own: give --t-end")
    t_end = setup.t_end if t_end is None else t_end
    if snap_every is None and math.isnan(setup.snap_every):  # a tenth of the run
        snap_every = t_end / 10 if t_end > 0 else 1.0
    snap_every = setup.snap_every if snap_every is None else snap_every
    if not (t_end >= 0 and math.isfinite(t_end)):
        raise UserError(f"--t-end must be >= 0 and finite (got {t_end})")
    if not (snap_every > 0 and math.isfinite(snap_every)):
        raise UserError(f"--snap-every must be > 0 and finite (got {snap_every})")
    if t_end / snap_every > MAX_SNAPSHOTS:
        raise UserError(f"--t-end {t_end:g} with --snap-every {snap_every:g} asks for {t_end / snap_every:.3g} "
                        f"snapshots (at most {MAX_SNAPSHOTS})")
    if max_steps is not None and max_steps < 0:
        raise UserError(f"--max-steps must be >= 0 (got {max_steps})")
    return t_end, snap_every


def make_simulation(setup, backend, device, precision, comm=None) -> Simulation:
    """The scene's simulation: in one process, or this rank's part of a distributed run (``comm``)."""
    if comm is None:
        return Simulation(setup.particles, setup.domain, setup.parameters, backend=backend, device=device,
                          precision=precision)
    from .parallel.simulation import DistributedSimulation

    parallel.pick_local_gpu(device)
    return DistributedSimulation(setup.particles, setup.domain, setup.parameters, backend=backend, device=device,
                                 precision=precision, comm=comm)


def _run_scene(scene, dim, n, backend, device, precision, t_end, out, snap_every, settings, progress, max_steps,
               prepared, resumed, checkpoint_every, directory: RunDirectory | None, comm=None,
               shared_out: str | None = None) -> RunResult:
    setup, dim, n, scene_settings = prepared
    scene_settings = setup.settings or scene_settings
    started = wallclock.perf_counter()
    sim = make_simulation(setup, backend, device, precision, comm)
    ranks = 1 if comm is None else comm.Get_size()
    startup = wallclock.perf_counter() - started
    if resumed:
        sim.restore(resumed[0], resumed[1])
    elif directory:  # started: the earlier run's snapshots and checkpoint give way to this run's
        directory.clear_earlier()
    record = {"scene": scene, "dim": dim, "n": n, "backend": sim.backend.name, "device": sim.backend.device,
              "precision": sim.backend.precision, "n_particles": sim.particle_count, "ranks": ranks, "t_end": t_end,
              "parameters": asdict(setup.parameters), "scene_settings": scene_settings, "version": __version__}
    snapshot_parameters = {"Scene": scene, "Backend": sim.backend.name, "Device": sim.backend.device,
                           "Precision": sim.backend.precision, "Gamma": setup.parameters.gamma,
                           "ArtificialViscosityAlpha": setup.parameters.alpha, "Kernel": setup.parameters.kernel,
                           "ViscositySwitch": setup.parameters.viscosity_switch,
                           "Formulation": sim.scheme.DESCRIPTION,
                           "NeighbourNumber": setup.parameters.neighbour_number(dim),
                           # every resolved parameter, by the name --set takes
                           **{key: value for key, value in asdict(setup.parameters).items() if value is not None}}
    rows = [sim.initial.row()]
    snapshots = []
    if resumed:  # the rows and snapshots up to the checkpoint
        rows = [row for row in read_diagnostic_rows(os.path.join(out, "diagnostics.csv"))
                if row["step"] <= sim.step_count]
        snapshots = list(resumed[2]["snapshots"])
    record.update(dim=dim, n=n, settings=list(settings), snap_every=snap_every)
    last_checkpoint = [wallclock.perf_counter()]

    # the time of the last output: with individual time steps a checkpoint written at an output between two
    # sub-steps holds the state of the sub-step before, and a resumed run must not write that output again
    output_done = [resumed[2].get("output_time", -math.inf) if resumed else -math.inf]

    def checkpoint() -> None:
        if out and comm is None:
            write_checkpoint(out, *sim.state(), run={**record, "snapshots": snapshots,
                                                     "output_time": output_done[0]})
            write_diagnostics(os.path.join(out, "diagnostics.csv"), rows)
            last_checkpoint[0] = wallclock.perf_counter()

    history = []
    comparing_s = 0.0  # time spent on the comparison with the reference: not part of the run's cost
    fetched = {}  # the last host copy of the particles, and its time

    def on_output(s: Simulation) -> None:
        nonlocal comparing_s
        if not shared_out and setup.compare is None:  # the same on every rank of a distributed run
            return
        started = wallclock.perf_counter()
        output_done[0] = s.time
        if comm is not None and s.particle_count > setup.parameters.snapshot_gather:
            # too many to gather: every rank writes its own particles, one file of GADGET's multi-file layout
            fetched.update(time=s.time, data=None)
            if shared_out:
                index = len(snapshots)
                write_particles(os.path.join(shared_out, multi_file_name(index, comm.Get_rank())), s,
                                s.particles(gather=False), snapshot_parameters, files=(ranks, s.particle_count))
                snapshots.append(multi_file_name(index, 0))  # the set's first file, which yt loads
            return
        data = s.particles()  # a distributed run's: gathered on rank 0 (None on the others)
        fetched.update(time=s.time, data=data)
        if data is None:
            return
        if out:
            path = os.path.join(out, snapshot_name(len(snapshots)))
            write_particles(path, s, data, snapshot_parameters)
            snapshots.append(os.path.basename(path))
            checkpoint()
            started = wallclock.perf_counter()  # the snapshot, and the fetch it needs, are part of the run
        if setup.compare is not None:
            history.append((s.time, setup.compare(data, s.time)))
        comparing_s += wallclock.perf_counter() - started

    bar = Progress(t_end, progress)  # its projection's warning also when quiet
    bar.warned = comm is not None and comm.Get_rank() != 0  # rank 0 speaks for a distributed run

    stop = StopRequests(os.path.join(out, STOP_FILE) if out else None)

    def on_step(diag) -> None:
        rows.append(diag.row())
        bar.update(sim)
        if checkpoint_every is not None and wallclock.perf_counter() - last_checkpoint[0] > checkpoint_every:
            checkpoint()
        cause = stop.requested()
        if comm is not None and comm.allreduce(cause is not None, op=parallel.any_op()) and cause is None:
            cause = KeyboardInterrupt()  # another rank was stopped: every rank stops at the same step
        if cause is not None:  # between two steps: the state is whole
            checkpoint()
            raise cause

    # Ctrl-C and SIGTERM are taken at the end of a step from before the record says "running" until the
    # last record is written (a scheduler's stop leaves a checkpoint or a finished run, never a process
    # killed mid-run or mid-write); the record comes before the first snapshot, so that the directory is
    # known as a gpusph run's before anything else is written there
    with stop:
        try:
            if out:
                write_json(os.path.join(out, MARKER), {**record, "status": "running"})
                atomic_write_text(os.path.join(out, CONFIG_NAME), resolved_config(record, prepared[3]))
            if not resumed:
                on_output(sim)
            output_times = np.arange(1, int(np.floor(t_end / snap_every + 1e-9)) + 1) * snap_every
            output_times = output_times[output_times > output_done[0]]
            loop_start, compared_before = wallclock.perf_counter(), comparing_s
            sim.run(t_end, output_times=output_times, on_output=on_output, on_step=on_step, max_steps=max_steps)
        except BaseException as error:  # the record says so (and the last whole step's time), no row is lost
            if sim.last.step > rows[-1]["step"]:  # the step the blow-up guard stopped at
                rows.append(sim.last.row())
            if out:
                write_diagnostics(os.path.join(out, "diagnostics.csv"), rows)
                status = "interrupted" if isinstance(error, KeyboardInterrupt) else "failed"
                write_json(os.path.join(out, MARKER), {**record, "status": status, "error": str(error) or status,
                                                       "time": rows[-1]["time"], "snapshots": snapshots})
            raise
        sim.backend.synchronize()
        loop_time = wallclock.perf_counter() - loop_start - (comparing_s - compared_before)
        bar.close()
        if sim.time < t_end:  # stopped by max_steps: keep the last state too (and a checkpoint to resume from)
            on_output(sim)
        initial, final = sim.initial, sim.last
        scale = max(abs(initial.e_tot), 1e-300)
        # with self-gravity and individual time steps an inactive particle's potential is that of its last step:
        # the total energy is only the current one where every particle is active (the synchronisation points)
        current = [row for row in rows if not (sim.config.uses_gravity and sim.individual) or row["active"] == sim.n]
        summary = {
            **record, "steps": sim.step_count, "time": sim.time, "startup_s": startup, "loop_s": loop_time,
            "particle_updates": sim.updates, "updates_per_particle": sim.updates / sim.particle_count,
            # particle updates (density and force passes) per second: particle-steps/s with the global step
            "particle_steps_per_s": sim.updates / loop_time if loop_time > 0 else None,
            "energy_error": (final.e_tot - initial.e_tot) / scale,
            "max_energy_error": max((abs(row["E_tot"] - initial.e_tot) for row in current), default=0.0) / scale,
            "thermal_limited_steps": sim.thermal_limited_steps, "floored_particle_steps": sim.floored_particle_steps,
            "momentum": list(final.momentum), "snapshots": snapshots,
        }
        summary["warnings"] = [f"the total energy changed by {summary['energy_error']:.2g} of its initial value "
                               f"(above {ENERGY_WARNING:g}): the time steps may be too long for the scheme (lower "
                               f"--set courant, now {setup.parameters.courant:g})"] if (
            abs(summary["energy_error"]) > ENERGY_WARNING and sim.config.cooling == "none") else []
        if setup.compare is not None and history:
            summary["metrics"] = history[-1][1]  # on_output ran at the final time
            summary["history"] = history
        if comm is not None:
            summary.update(rank=comm.Get_rank(), exchange_s=dict(sim.exchange_times), exchanges=sim.exchanges,
                           rebalances=sim.decomposition.rebalances, halo_retries=sim.halo_retries,
                           halo_rows=sim.n - sim.n_own, own_rows=sim.n_own)
        if out:
            write_diagnostics(os.path.join(out, "diagnostics.csv"), rows)
            write_json(os.path.join(out, MARKER), {**summary, "status": "finished"})
        final = fetched["data"] if fetched.get("time") == sim.time else sim.particles()
        return RunResult(summary, final)
