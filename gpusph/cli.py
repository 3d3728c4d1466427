"""Command line: ``gpusph run SCENE ...``, ``gpusph info``.

Bad input is a one-line message on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from . import __version__
from .backends import BACKENDS, DEVICES, PRECISIONS
from .errors import UserError


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: one line, exit 2
        sys.stderr.write(f"gpusph: error: {message}\n")
        raise SystemExit(2)


def _add_run_options(p: argparse.ArgumentParser, scene) -> None:
    p.add_argument("--dim", type=int, choices=scene.DIMS, default=None,
                   help=f"dimension (default {scene.DIMS[0]})")
    p.add_argument("--n", type=int, default=None, help=f"resolution: {scene.RESOLUTION_HELP}")
    p.add_argument("--backend", choices=BACKENDS, default=None,
                   help="compute framework (default: $GPUSPH_BACKEND, else taichi: the faster one on the CPU)")
    p.add_argument("--device", choices=DEVICES, default=None, help="cpu or cuda (default: $GPUSPH_DEVICE, else cpu)")
    p.add_argument("--precision", choices=PRECISIONS, default="f64", help="floating-point precision (default f64)")
    p.add_argument("--t-end", type=float, default=None, help="end time (default: the scene's)")
    p.add_argument("--out", default=None, help=f"output directory (default: runs/{scene.NAME}_<dim>d)")
    p.add_argument("--snap-every", type=float, default=None, help="time between snapshots (default: the scene's)")
    p.add_argument("--max-steps", type=int, default=None, help="stop after this many steps")
    p.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE",
                   help="a physics parameter (gamma, alpha, kernel, n_neighbours, courant, balsara, viscosity, "
                        f"h_tolerance, ...) or a scene setting ({', '.join(scene.SETTINGS)})")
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
    return parser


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


def _print_summary(summary: dict) -> None:
    print(f"{summary['scene']} {summary['dim']}D: {summary['n_particles']} particles, {summary['steps']} steps to "
          f"t = {summary['time']:.6g} on {summary['backend']}/{summary['device']}/{summary['precision']}")
    print(f"  wall time {summary['loop_s']:.2f} s (+{summary['startup_s']:.2f} s start-up and compilation), "
          f"{summary['particle_steps_per_s']:.3g} particle-steps/s")
    print(f"  relative energy error {summary['energy_error']:.3e}, momentum "
          f"({', '.join(f'{p:.2e}' for p in summary['momentum'])})")
    for key, value in summary.get("metrics", {}).items():
        print(f"  {key} = {value:.4e}" if isinstance(value, float) else f"  {key} = {value}")
    if summary.get("out"):
        print(f"  wrote {len(summary['snapshots'])} snapshots and diagnostics.csv to {summary['out']}")


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "info":
            return _info()
        from .run import run_scene

        from .scenes import SCENES

        dim = args.dim or SCENES[args.scene].DIMS[0]
        out = args.out or os.path.join("runs", f"{args.scene}_{dim}d")
        summary = run_scene(args.scene, dim=dim, n=args.n, backend=args.backend, device=args.device,
                            precision=args.precision, t_end=args.t_end, out=out, snap_every=args.snap_every,
                            settings=args.settings, progress=not args.quiet, max_steps=args.max_steps)
        summary.pop("simulation")
        summary["out"] = out
        if args.json:
            print(json.dumps(summary, indent=2, default=float))
        else:
            _print_summary(summary)
        return 0
    except UserError as exc:
        sys.stderr.write(f"gpusph: error: {exc}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("gpusph: interrupted\n")
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
