"""Command line: ``gpusph run SCENE ...``, ``gpusph info``.

Bad input is a one-line message on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys

from . import __version__
from .backends import BACKENDS, DEVICES, PRECISIONS
from .errors import SimulationError, Terminated, UserError


def _say(line: str) -> None:
    """A one-line error on stderr: from rank 0 alone in a distributed run (every rank meets the same one)."""
    from .parallel import launcher_rank

    if launcher_rank() == 0:
        sys.stderr.write(line)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: one line, exit 2
        _say(f"gpusph: error: {message}\n")
        raise SystemExit(2)


def _add_run_options(p: argparse.ArgumentParser, scene) -> None:
    if scene.NAME == "ic":
        p.add_argument("--ic", dest="ic_file", default=None, metavar="FILE.hdf5",
                       help="the initial conditions: a GADGET/SWIFT-style HDF5 file (gas in PartType0)")
    p.add_argument("--dim", type=int, choices=scene.DIMS, default=None,
                   help=f"dimension (default {scene.DIMS[0]})")
    p.add_argument("--n", type=int, default=None, help=f"resolution: {scene.RESOLUTION_HELP}")
    p.add_argument("--backend", choices=BACKENDS, default=None,
                   help="compute framework (default: $GPUSPH_BACKEND, else taichi: the faster one on the CPU)")
    p.add_argument("--device", choices=DEVICES, default=None, help="cpu or cuda (default: $GPUSPH_DEVICE, else cpu)")
    p.add_argument("--precision", choices=PRECISIONS, default=None, help="floating-point precision (default f64)")
    p.add_argument("--t-end", type=float, default=None, help="end time (default: the scene's)")
    p.add_argument("--out", default=None, help=f"output directory (default: runs/{scene.NAME}_<dim>d)")
    p.add_argument("--snap-every", type=float, default=None, help="time between snapshots (default: the scene's)")
    p.add_argument("--max-steps", type=int, default=None, help="stop after this many steps")
    p.add_argument("--resume", default=None, metavar="DIR",
                   help="continue the run in DIR from its checkpoint (written at every snapshot and where a run is "
                        "stopped: Ctrl-C, SIGTERM, a file DIR/STOP); the result equals the uninterrupted run's")
    p.add_argument("--checkpoint-every", type=float, default=None, metavar="MINUTES",
                   help="also write a checkpoint every this many minutes of wall time")
    p.add_argument("--config", default=None, metavar="FILE.toml",
                   help="the run's options (dim, n, backend, device, precision, t_end, snap_every, max_steps, out, "
                        "threads) and a [set] table of parameters and scene settings, in TOML (or YAML: FILE.yml); "
                        "the command line wins. A run writes its resolved config.toml into its directory")
    p.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE",
                   help="a physics parameter (gamma, alpha, kernel, n_neighbours, courant, balsara, viscosity, "
                        f"h_tolerance, ...) or a scene setting ({', '.join(scene.SETTINGS)})")
    p.add_argument("--threads", type=int, default=None,
                   help="CPU threads of the Taichi backend (default: every core; Warp's CPU backend uses one)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")


def build_parser() -> argparse.ArgumentParser:
    from .scenes import SCENES

    parser = _Parser(prog="gpusph", description="SPH for astrophysical gas dynamics on Warp and Taichi")
    parser.add_argument("--version", action="version", version=f"gpusph {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = commands.add_parser("run", help="run a scene")
    scenes = run.add_subparsers(dest="scene", required=True, metavar="SCENE", parser_class=_Parser)
    for name, module in SCENES.items():
        _add_run_options(scenes.add_parser(name, help=module.DESCRIPTION, description=module.DESCRIPTION), module)
    commands.add_parser("info", help="versions, backends and devices available here")
    plot = commands.add_parser("plot", help="a run's conservation history (energies, energy error, momentum drift)",
                               description="draw DIR/diagnostics.csv: the energies, the total energy's relative "
                                           "change and the momentum's drift against time, into DIR/conservation.png")
    plot.add_argument("dir", metavar="DIR", help="a run's output directory")
    plot.add_argument("--out", default=None, help="the PNG to write (default DIR/conservation.png)")
    render = commands.add_parser(
        "render", help="SPH-interpolated slices and column projections of snapshots (PNG), or a run's movie (MP4)",
        description="draw a snapshot as an SPH-interpolated image on a pixel grid, computed by the backend: a "
                    "slice (the interpolant on a plane, a 2D run's plane) or a column along a line of sight (the "
                    "column density, or the density-weighted mean of another quantity); with a run's directory, "
                    "every snapshot in it, or with --movie one MP4 of them")
    render.add_argument("snapshot", metavar="SNAPSHOT", help="a snapshot file, or a run's directory")
    render.add_argument("--quantity", default="density", help="density (default), internal_energy, pressure, "
                        "entropy, speed, vx, vy, vz, h, alpha")
    render.add_argument("--kind", choices=("slice", "column"), default="slice",
                        help="slice (default) or column (3D runs)")
    render.add_argument("--axis", default="z", help="the slice's normal or the line of sight: x, y or z (default)")
    render.add_argument("--at", type=float, default=None, help="where the slice cuts its axis (default: the middle)")
    render.add_argument("--resolution", type=int, default=512, help="pixels along the longer side (default 512)")
    render.add_argument("--region", default=None, metavar="LEFT,RIGHT,BOTTOM,TOP",
                        help="the part of the plane to draw, in the image's axes (default: the box, or the "
                             "particles' extent on open axes)")
    scale = render.add_mutually_exclusive_group()
    scale.add_argument("--log", dest="log", action="store_true", default=None, help="a log colour scale")
    scale.add_argument("--linear", dest="log", action="store_false",
                       help="a linear colour scale (default: log where a positive quantity spans a factor 20)")
    render.add_argument("--movie", default=None, metavar="FILE.mp4",
                        help="with a run's directory: one MP4 of its snapshots (imageio-ffmpeg)")
    render.add_argument("--fps", type=float, default=8.0, help="a movie's frames per second (default 8)")
    render.add_argument("--out", default=None, help="the PNG to write (default: beside the snapshot, its name with "
                        "the quantity and kind); with a directory: the directory the PNGs go to")
    render.add_argument("--backend", choices=BACKENDS, default=None, help="compute framework (default as for run)")
    render.add_argument("--device", choices=DEVICES, default=None, help="cpu or cuda (default as for run)")
    render.add_argument("--precision", choices=PRECISIONS, default="f32", help="precision of the sums (default f32)")
    stress = commands.add_parser("stress", help="a battery of hard regimes with pass/fail criteria",
                                 description="a battery of hard regimes (blasts, implosions, contrasts, unit "
                                             "scalings, random and clumpy positions, vacuum, kernels at many "
                                             "neighbours, every formulation), each judged on its outcome, finite "
                                             "values, particles kept, energy, momentum and h; exit 1 if any fails")
    stress.add_argument("--quick", action="store_true", help="the quick subset (a minute or two on a 2-core CPU)")
    stress.add_argument("--backend", default="taichi,warp", help="comma-separated backends")
    stress.add_argument("--device", default="cpu", help="comma-separated devices (cpu, cuda)")
    stress.add_argument("--precision", default="f64", help="comma-separated precisions (a case of its own "
                                                           "precision runs in that)")
    stress.add_argument("--only", action="append", default=[], metavar="CASE", help="run this case (repeatable)")
    stress.add_argument("--list", action="store_true", help="list the cases and exit")
    stress.add_argument("--out", default="stress-results", help="directory for stress.json and stress.md")
    bench = commands.add_parser("bench", help="benchmarks: throughput, run time against error, PySPH")
    kinds = bench.add_subparsers(dest="bench", required=True, parser_class=_Parser)
    for name, text in (("throughput", "particle-steps per second of a uniform periodic 3D box"),
                       ("accuracy", "run time against error across resolutions and settings, with a Pareto plot"),
                       ("compare", "the Sod tube by gpusph and by PySPH on this machine, time at matched error"),
                       ("formulations", "the Taylor-Sedov comparison of Springel's lecture: every formulation on one 3D blast"),
                       ("terms", "force-pass time with and without each optional term"),
                       ("timesteps", "time to solution with individual time steps against the global step"),
                       ("neighbours", "the neighbour search across a range of h: one grid against one per octave"),
                       ("gravity", "self-gravity: the tree's force error against direct summation, and their times")):
        b = kinds.add_parser(name, help=text, description=text)
        b.add_argument("--backend", default="taichi,warp" if name not in ("compare", "formulations", "timesteps",
                                                                         "neighbours", "gravity") else
                       ("warp" if name == "compare" else "taichi"), help="comma-separated backends")
        b.add_argument("--device", default="cpu", help="comma-separated devices (cpu, cuda)")
        b.add_argument("--precision", default="f32,f64" if name in ("throughput", "accuracy") else
                       ("f32" if name in ("timesteps", "neighbours", "gravity") else "f64"),
                       help="comma-separated precisions")
        b.add_argument("--out", default="bench-results", help="directory for the JSON, CSV and PNG results")
        if name == "throughput":
            b.add_argument("--n", default="1e4,1e5", help="comma-separated particle numbers")
            b.add_argument("--steps", type=int, default=10, help="timed steps per point")
        if name == "accuracy":
            b.add_argument("--quick", action="store_true", help="two resolutions per scene only (with --defaults: one)")
            b.add_argument("--defaults", action="store_true",
                           help="the candidate defaults (viscosity switch, kernel) on every scene instead")
        if name == "formulations":
            b.add_argument("--n", type=int, default=32, help="Sedov resolution (particles per unit length)")
        if name == "terms":
            b.add_argument("--n", type=int, default=20000, help="particles in the uniform box")
        if name == "timesteps":
            b.add_argument("--scenes", default="sedov:3:32", help="comma-separated SCENE:DIM:N")
        if name in ("throughput", "timesteps"):
            b.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                           help="a parameter for every run (repeatable)")
        if name == "neighbours":
            b.add_argument("--n", type=int, default=32768, help="particles of the uniform box and the sphere")
        if name == "gravity":
            b.add_argument("--n", type=int, default=20000, help="particles of the force-error table's states")
            b.add_argument("--sizes", default="1e3,1e4,1e5", help="comma-separated particle numbers of the "
                                                                   "timing table")
            b.add_argument("--direct-limit", type=float, default=2e5, help="time direct summation up to this N")
        if name == "compare":
            b.add_argument("--pysph-python", default=None, help="a Python that can import pysph (default: this one)")
            b.add_argument("--n", default="320,640,1280,2560", help="comma-separated resolutions (particles per "
                                                                    "unit length on the dense side)")
    return parser


def _split(text: str, choices=None) -> list[str]:
    items = [t.strip() for t in text.split(",") if t.strip()]
    for item in items:
        if choices and item not in choices:
            raise UserError(f"'{item}' is not one of {', '.join(choices)}")
    if not items:
        raise UserError("an empty list")
    return items


def _bench(args) -> int:
    from .bench import report

    backends = _split(args.backend, BACKENDS)
    devices = _split(args.device, DEVICES)
    precisions = _split(args.precision, PRECISIONS)
    if args.bench == "throughput":
        from .bench.throughput import TABLE_COLUMNS, run_throughput

        try:
            sizes = [int(float(x)) for x in _split(args.n)]
        except ValueError:
            raise UserError(f"--n: expected numbers, got '{args.n}'") from None
        if args.steps < 1 or min(sizes) < 1:
            raise UserError("--steps and --n must be at least 1")
        from .scenes.base import parse_settings
        from .simulation import Parameters

        overrides, _ = parse_settings(args.set, {})
        records = run_throughput(backends, devices, precisions, sizes, args.steps, Parameters(**overrides))
        paths = report.write_results(args.out, "throughput", records)
        print(report.table(records, TABLE_COLUMNS))
    elif args.bench == "accuracy" and args.defaults:
        from .bench.accuracy import run_defaults

        records = run_defaults(backends[0], devices[0], precisions[0], quick=args.quick)
        paths = report.write_results(args.out, "defaults", records)
        print(report.table(records, [
            ("scene", "scene", ""), ("dim", "dim", "d"), ("n", "n", "d"), ("N", "n_particles", "d"),
            ("candidate", "candidate", ""), ("metric", "metric", ""), ("error", "error", ".3e"),
            ("wall s", "wall_s", ".2f"), ("energy error", "energy_error", "+.1e"), ("on front", "on_front", "")]))
    elif args.bench == "accuracy":
        from .bench.accuracy import best_settings, plot_accuracy, run_accuracy

        records = run_accuracy(backends, devices, precisions, quick=args.quick)
        paths = report.write_results(args.out, "accuracy", records)
        paths += (plot_accuracy(records, f"{args.out}/accuracy.png"),)
        print(report.table(best_settings(records), [
            ("scene", "scene", ""), ("dim", "dim", "d"), ("n", "n", "d"), ("backend", "backend", ""),
            ("device", "device", ""), ("precision", "precision", ""), ("variant", "variant", ""),
            ("error", "error", ".3e"), ("metric", "metric", ""), ("wall s", "wall_s", ".2f")]))
    elif args.bench == "formulations":
        from .bench.formulations import run_formulations

        records = run_formulations(args.n, 3, backends[0], devices[0], precisions[0])
        paths = report.write_results(args.out, "formulations", records)
        print(report.table(records, [("formulation", "formulation", ""), ("thermal", "thermal", ""),
                                     ("energy error", "energy_error", "+.2e"),
                                     ("largest |error|", "max_energy_error", ".2e"),
                                     ("shock radius", "shock_radius", ".4f"), ("R(t)", "shock_radius_exact", ".4f"),
                                     ("radius error", "shock_radius_error", "+.1%"),
                                     ("peak density", "density_peak", ".2f"),
                                     ("thermal-step steps", "thermal_limited_steps", "d"),
                                     ("floored particle-steps", "floored_particle_steps", "d"),
                                     ("steps", "steps", "d"), ("wall s", "wall_s", ".1f")]))
    elif args.bench == "terms":
        from .bench.formulations import run_terms

        records = run_terms(args.n, backends, devices[0], precisions[0])
        paths = report.write_results(args.out, "terms", records)
        print(report.table(records, [("backend", "backend", ""), ("device", "device", ""),
                                     ("precision", "precision", ""), ("terms", "terms", ""),
                                     ("N", "n_particles", "d"), ("density pass ms", "density_pass_ms", ".2f"),
                                     ("force pass ms", "force_pass_ms", ".2f")]))
    elif args.bench == "timesteps":
        from .bench.timesteps import SCENE_METRICS, run_timesteps

        cases = []
        for item in _split(args.scenes):
            try:
                scene, dim, n = item.split(":")
                cases.append((scene, int(dim), int(n), SCENE_METRICS[scene]))
            except (ValueError, KeyError):
                raise UserError(f"--scenes: expected SCENE:DIM:N with a known scene, got '{item}'") from None
        records = run_timesteps(cases, backends[0], devices[0], precisions[0], extra=args.set)
        paths = report.write_results(args.out, "timesteps", records)
        print(report.table(records, [("scene", "scene", ""), ("dim", "dim", "d"), ("N", "n_particles", "d"),
                                     ("mode", "mode", ""), ("steps", "steps", "d"),
                                     ("updates/particle", "updates_per_particle", ".1f"),
                                     ("loop s", "loop_s", ".2f"), ("updates/s", "updates_per_s", ".3g"),
                                     ("metric", "metric", ""), ("error", "error", "+.4g"),
                                     ("energy error", "energy_error", "+.2e")]))
    elif args.bench == "neighbours":
        from .bench.timesteps import run_neighbours

        records = run_neighbours(backend=backends[0], device=devices[0], precision=precisions[0], n=args.n)
        paths = report.write_results(args.out, "neighbours", records)
        print(report.table(records, [("state", "state", ""), ("h range", "h_range", ".1f"),
                                     ("levels", "grid_levels", "d"), ("used", "levels_used", "d"),
                                     ("candidates", "candidates", ".0f"), ("neighbours", "force_neighbours", ".0f"),
                                     ("used fraction", "used_fraction", ".1%"), ("passes ms", "passes_ms", ".1f"),
                                     ("updates/s", "updates_per_s", ".3g")]))
    elif args.bench == "gravity":
        from .bench.gravity import ERROR_COLUMNS, TIME_COLUMNS, run_gravity

        try:
            sizes = [int(float(x)) for x in _split(args.sizes)]
        except ValueError:
            raise UserError(f"--sizes: expected numbers, got '{args.sizes}'") from None
        records = run_gravity(n=args.n, sizes=sizes, backend=backends[0], device=devices[0],
                              precision=precisions[0], direct_limit=int(args.direct_limit))
        paths = report.write_results(args.out, "gravity", records)
        print(report.table([r for r in records if r["table"] == "error"], ERROR_COLUMNS))
        print(report.table([r for r in records if r["table"] == "time"], TIME_COLUMNS))
    else:
        from .bench.compare import plot_compare, run_compare

        try:
            resolutions = [int(x) for x in _split(args.n)]
        except ValueError:
            raise UserError(f"--n: expected integers, got '{args.n}'") from None
        result = run_compare(args.pysph_python, resolutions, backends[0], devices[0], precisions[0])
        paths = report.write_results(args.out, "compare", result["pysph"] + result["gpusph"])
        paths += (plot_compare(result, f"{args.out}/compare.png"),)
        print(report.table(result["matched_error"], [("L1(rho)", "L1_density", ".3e"), ("PySPH s", "pysph_s", ".2f"),
                                                     ("gpusph s", "gpusph_s", ".2f"), ("speed-up", "speedup", ".1f")]))
    print("wrote " + ", ".join(paths))
    return 0


def _info() -> int:
    lines = [f"gpusph {__version__}"]
    try:
        import warp as wp

        wp.config.quiet = True
        lines.append(f"warp {wp.__version__}: cuda {'available' if wp.is_cuda_available() else 'not available'}")
    except Exception as exc:  # pragma: no cover - reporting only
        lines.append(f"warp: unavailable ({exc})")
    try:
        os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "0")
        import taichi as ti

        lines.append(f"taichi {ti.__version__}")
    except Exception as exc:  # pragma: no cover
        lines.append(f"taichi: unavailable ({exc})")
    print("\n".join(lines))
    return 0


def _stress(args) -> int:
    from . import stress
    from .io.diagnostics import atomic_write_text, write_json

    if args.list:
        for case in stress.CASES:
            print(f"{'quick  ' if case.quick else '       '}{case.name}")
        return 0
    records = stress.run_stress(_split(args.backend, BACKENDS), _split(args.device, DEVICES),
                                _split(args.precision, PRECISIONS), quick=args.quick, only=args.only,
                                log=lambda line: print(line, flush=True))
    table = stress.table(records)
    print(table)
    os.makedirs(args.out, exist_ok=True)
    write_json(os.path.join(args.out, "stress.json"), {"cases": records})
    atomic_write_text(os.path.join(args.out, "stress.md"), table + "\n")
    failed = stress.failures(records)
    known = [r for r in records if r["result"] == "known failure"]
    print(f"{len(records) - len(failed) - len(known)} of {len(records)} passed, {len(known)} known failures "
          f"(outside the defaults), {len(failed)} failed; wrote {args.out}/stress.json and stress.md")
    return 1 if failed else 0


def _print_summary(summary: dict) -> None:
    print(f"{summary['scene']} {summary['dim']}D: {summary['n_particles']} particles, {summary['steps']} steps to "
          f"t = {summary['time']:.6g} on {summary['backend']}/{summary['device']}/{summary['precision']}"
          + (f", {summary['ranks']} ranks" if summary.get("ranks", 1) > 1 else ""))
    print(f"  wall time {summary['loop_s']:.2f} s (+{summary['startup_s']:.2f} s start-up and compilation), "
          f"{summary['updates_per_particle']:.1f} updates per particle ({summary['parameters']['time_steps']} "
          f"time steps), {summary['particle_steps_per_s']:.3g} particle updates/s")
    print(f"  relative energy error {summary['energy_error']:.3e}, momentum "
          f"({', '.join(f'{p:.2e}' for p in summary['momentum'])})")
    for key, value in summary.get("metrics", {}).items():
        print(f"  {key} = {value:.4e}" if isinstance(value, float) else f"  {key} = {value}")
    if summary.get("out"):
        print(f"  wrote {len(summary['snapshots'])} snapshots and diagnostics.csv to {summary['out']}")
    for warning in summary.get("warnings", []):
        sys.stderr.write(f"gpusph: warning: {warning}\n")


CONFIG_KEYS = {"dim": int, "n": int, "backend": str, "device": str, "precision": str, "t_end": float,
               "snap_every": float, "max_steps": int, "out": str, "threads": int}


def _apply_config(args) -> None:
    """--config FILE (TOML, read with the standard library, or YAML where the name ends in .yml or .yaml, as
    SWIFT's parameter files do): options the command line left unset, and a [set] table (a ``set:`` mapping)
    whose keys a --set of the same key overrides."""
    import tomllib

    import yaml

    from .run import toml_literal

    is_yaml = args.config.lower().endswith((".yml", ".yaml"))
    try:
        with open(args.config, "rb") as handle:
            data = yaml.safe_load(handle) if is_yaml else tomllib.load(handle)
    except OSError as error:
        raise UserError(f"--config {args.config}: cannot read it ({error.strerror})") from None
    except tomllib.TOMLDecodeError as error:
        raise UserError(f"--config {args.config}: not valid TOML ({error})") from None
    except yaml.YAMLError as error:
        raise UserError(f"--config {args.config}: not valid YAML ({' '.join(str(error).split())})") from None
    if data is None and is_yaml:
        data = {}
    if not isinstance(data, dict):
        raise UserError(f"--config {args.config}: the file must hold a mapping of options (and a 'set' table)")
    scene = data.pop("scene", args.scene)
    if scene != args.scene:
        raise UserError(f"--config {args.config} is for scene '{scene}', not '{args.scene}'")
    table = data.pop("set", {})
    if not isinstance(table, dict) or any(isinstance(v, (dict, list)) for v in table.values()):
        raise UserError(f"--config {args.config}: [set] must be a table of single values")
    for key, value in data.items():
        if key not in CONFIG_KEYS:
            raise UserError(f"--config {args.config}: unknown key '{key}' (known: scene, {', '.join(CONFIG_KEYS)}, "
                            "and the [set] table)")
        expected = CONFIG_KEYS[key]
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if type(value) is not expected:
            kind = {int: "an integer", float: "a number", str: "a string"}[expected]
            raise UserError(f"--config {args.config}: {key} must be {kind} (got {value!r})")
        if getattr(args, key) is None:
            setattr(args, key, value)
    given = {pair.partition("=")[0].strip().replace("-", "_") for pair in args.settings}
    args.settings = [f"{key}={value if isinstance(value, str) else toml_literal(value)}"
                     for key, value in table.items() if key.replace("-", "_") not in given] + list(args.settings)


def _resume_hint(args) -> str:
    """Where a stopped run left a checkpoint: how to go on."""
    from .io.checkpoint import CHECKPOINT_NAME

    out = getattr(args, "resume", None) or getattr(args, "out", None)
    if args.command != "run" or not out or not os.path.exists(os.path.join(out, CHECKPOINT_NAME)):
        return ""
    return f"; continue with: gpusph run {args.scene} --resume {out}"


def _render(args) -> int:
    """``gpusph render``: one PNG per snapshot, or a movie of a run's snapshots."""
    import glob

    from .render.images import ImageMaker, axis_of, draw_image, image_of, resolution_of, write_movie

    axis, resolution = axis_of(args.axis), resolution_of(args.resolution)
    region = args.region.split(",") if args.region else None
    if not os.path.exists(args.snapshot):
        raise UserError(f"render: {args.snapshot} does not exist")
    directory = os.path.isdir(args.snapshot)
    paths = sorted(glob.glob(os.path.join(args.snapshot, "snapshot_*.hdf5"))) if directory else [args.snapshot]
    if not paths:
        raise UserError(f"render: no snapshot_*.hdf5 in {args.snapshot}")
    if args.movie and not directory:
        raise UserError("render: --movie takes a run's directory (its snapshots are the frames)")
    images = []
    for path in paths:
        try:
            maker = ImageMaker(path, args.backend, args.device, args.precision)
        except (OSError, KeyError) as error:
            raise UserError(f"render: {path} is not a readable snapshot ({error})") from None
        image = image_of(maker, args.kind, args.quantity, axis, args.at, resolution, region)
        if args.movie:
            images.append(image)
            continue
        stem = os.path.splitext(os.path.basename(path))[0]
        name = f"{stem}_{args.quantity}_{image.kind}.png"
        target = (os.path.join(args.out, name) if directory else args.out) if args.out else \
            os.path.join(os.path.dirname(path), name)
        if directory and args.out:
            os.makedirs(args.out, exist_ok=True)
        print(f"wrote {draw_image(image, target, log=args.log)}")
    if args.movie:
        print(f"wrote {write_movie(images, args.movie, fps=args.fps, log=args.log)}")
    return 0


def _terminate(signum, frame):
    raise Terminated()


def main(argv=None) -> int:
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if len(argv) > 1 and argv[0] == "run" and (argv[1] == "--ic" or argv[1].startswith("--ic=")):
        argv.insert(1, "ic")  # gpusph run --ic FILE: the scene of initial conditions from a file
    args = parser.parse_args(argv)
    if getattr(args, "ic_file", None):  # recorded absolute, so that --resume finds it from anywhere
        args.settings.append(f"file={os.path.abspath(args.ic_file)}")
    try:
        if args.command == "info":
            return _info()
        if args.command == "bench":
            return _bench(args)
        if args.command == "stress":
            return _stress(args)
        if args.command == "render":
            return _render(args)
        if args.command == "plot":
            from .render.history import plot_history

            print(f"wrote {plot_history(args.dir, args.out)}")
            return 0
        from .run import run_scene

        from .scenes import SCENES

        signal.signal(signal.SIGTERM, _terminate)
        if args.threads is not None:
            if args.threads < 1:
                raise UserError(f"--threads must be at least 1 (got {args.threads})")
            os.environ["GPUSPH_THREADS"] = str(args.threads)
        if args.config:
            _apply_config(args)
        dim = args.dim or SCENES[args.scene].DIMS[0]
        if args.scene == "ic" and args.dim is None and args.ic_file:  # the file's own dimension
            from .scenes.ic import file_dimension

            dim = args.dim = file_dimension(args.ic_file)
        if args.out is not None and not args.out.strip():
            raise UserError("--out: an empty path (leave the option out for runs/<scene>_<dim>d)")
        out = args.resume or args.out or os.path.join("runs", f"{args.scene}_{dim}d")
        if args.resume and args.out and os.path.abspath(args.out) != os.path.abspath(args.resume):
            raise UserError("--resume DIR continues the run in DIR: leave --out out")
        if args.checkpoint_every is not None and not args.checkpoint_every > 0:
            raise UserError(f"--checkpoint-every must be > 0 minutes (got {args.checkpoint_every})")
        summary = run_scene(args.scene, dim=dim, n=args.n, backend=args.backend, device=args.device,
                            precision=args.precision or "f64", t_end=args.t_end, out=out, snap_every=args.snap_every,
                            settings=args.settings, progress=not args.quiet, max_steps=args.max_steps,
                            resume=bool(args.resume),
                            checkpoint_every=None if args.checkpoint_every is None else 60 * args.checkpoint_every
                            ).summary
        summary["out"] = out
        if summary.get("rank", 0) != 0:  # rank 0 reports a distributed run
            return 0
        if args.json:
            print(json.dumps(summary, indent=2, default=float))
        else:
            _print_summary(summary)
        return 0
    except UserError as exc:
        _say(f"gpusph: error: {exc}\n")
        return 2
    except SimulationError as exc:
        _say(f"gpusph: the run stopped: {exc}\n")
        return 1
    except OSError as exc:  # a full disk, an output directory removed or made read-only mid-run
        sys.stderr.write(f"gpusph: cannot write: {exc.strerror or exc} ({exc.filename or 'output'}); what was "
                         "written before is kept\n")
        return 1
    except Terminated:
        sys.stderr.write(f"gpusph: terminated (SIGTERM){_resume_hint(args)}\n")
        return 128 + signal.SIGTERM
    except KeyboardInterrupt:
        sys.stderr.write(f"gpusph: interrupted{_resume_hint(args)}\n")
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
