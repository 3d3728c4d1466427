"""Sod shock tube demo: run, compare with the exact Riemann solution, draw the profiles and the particles.

    python demos/sod.py                      # 1D, n = 1280, on the CPU (a few seconds)
    python demos/sod.py --dim 3 --n 32       # 3D glass
    python demos/sod.py --device cuda        # on an NVIDIA GPU
    python demos/sod.py --set variant=toro3  # Toro's strong-shock test 3: (1, 1000) | (1, 0.01), t = 0.012
"""

import argparse
import os
import sys

import numpy as np

from gpusph.analytic import riemann
from gpusph.errors import UserError
from gpusph.render.particles import render_particles
from gpusph.render.profiles import plot_profiles
from gpusph.run import run_scene


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dim", type=int, default=1, choices=(1, 3))
    parser.add_argument("--n", type=int, default=None)
    parser.add_argument("--backend", default=None, choices=("warp", "taichi"))
    parser.add_argument("--device", default=None, choices=("cpu", "cuda"))
    parser.add_argument("--precision", default="f64", choices=("f32", "f64"))
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE",
                        help="scene settings and physics parameters, as for gpusph run")
    parser.add_argument("--out", default=None,
                        help="output directory (default demos/output/sod_<dim>d, sod_<dim>d_<variant>)")
    args = parser.parse_args(argv)
    variant = next((v.partition("=")[2] for v in args.settings if v.startswith("variant=")), "sod")
    name = f"sod_{args.dim}d" + ("" if variant == "sod" else f"_{variant}")
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "output", name)
    try:
        summary = run_scene("sod", dim=args.dim, n=args.n, backend=args.backend, device=args.device,
                            precision=args.precision, out=out, settings=args.settings)
    except UserError as exc:
        print(f"sod demo: error: {exc}", file=sys.stderr)
        return 2
    data = summary.particles
    metrics = summary["metrics"]
    s = summary["scene_settings"]
    gamma = summary["parameters"]["gamma"]
    x_ref = np.linspace(-0.5, 0.5, 2001)
    rho, vel, p = riemann.sample(s["rho_l"], 0.0, s["p_l"], s["rho_r"], 0.0, s["p_r"], gamma, x_ref,
                                 summary["time"])
    x = data["pos"][:, 0]
    near = np.abs(x) < 0.5
    label = "Sod" if variant == "sod" else f"Sod variant {variant}"
    title = (f"{label} {args.dim}D, {summary['n_particles']} particles, {summary['backend']}/{summary['device']}/"
             f"{summary['precision']}, t = {summary['time']:.3g}: L1(rho) = {metrics['L1_density']:.2e} "
             f"over |x| < {s['x_metric']}")
    figure = plot_profiles(x[near], {"density": data["rho"][near], "velocity": data["vel"][near, 0],
                                     "pressure": data["pressure"][near]},
                           x_ref, {"density": rho, "velocity": vel, "pressure": p},
                           os.path.join(out, "sod_profiles.png"), title=title, xlim=(-0.5, 0.5))
    render = render_particles(data["pos"], data["rho"], os.path.join(out, "sod_particles.png"),
                              camera="xy" if args.dim == 1 else None, point_size=4 if args.dim == 1 else None,
                              h=data["h"])
    print(f"{label} {args.dim}D: L1 density {metrics['L1_density']:.3e}, velocity {metrics['L1_velocity']:.3e}, "
          f"pressure {metrics['L1_pressure']:.3e}; energy error {summary['energy_error']:.2e}; "
          f"{summary['particle_steps_per_s']:.3g} particle-steps/s")
    print(f"wrote {figure} and {render}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
