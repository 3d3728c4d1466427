"""Sedov-Taylor blast demo: run, compare with the similarity solution, draw the radial profiles and the particles.

    python demos/sedov.py                    # 3D, 32^3 glass particles, t = 0.05, on the CPU (about a minute)
    python demos/sedov.py --dim 2            # 2D, 128^2
    python demos/sedov.py --device cuda --n 64

Writes demos/output/sedov_<dim>d/: snapshots, diagnostics.csv, sedov_profiles.png (density, radial velocity
and pressure against r with the exact curves, and the total energy against time) and sedov_particles.png.
"""

import argparse
import csv
import os
import sys

import numpy as np

from gpusph.analytic import sedov as sedov_solution
from gpusph.errors import UserError
from gpusph.render.particles import render_particles
from gpusph.run import run_scene


def read_diagnostics(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return np.array([float(r["time"]) for r in rows]), np.array([float(r["E_tot"]) for r in rows])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dim", type=int, default=3, choices=(2, 3))
    parser.add_argument("--n", type=int, default=None)
    parser.add_argument("--backend", default=None, choices=("warp", "taichi"))
    parser.add_argument("--device", default=None, choices=("cpu", "cuda"))
    parser.add_argument("--precision", default="f64", choices=("f32", "f64"))
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", default=None, help="output directory (default demos/output/sedov_<dim>d)")
    args = parser.parse_args(argv)
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "output", f"sedov_{args.dim}d")
    try:
        summary = run_scene("sedov", dim=args.dim, n=args.n, backend=args.backend, device=args.device,
                            precision=args.precision, out=out, settings=args.settings)
    except UserError as exc:
        print(f"sedov demo: error: {exc}", file=sys.stderr)
        return 2
    data = summary.particles
    m = summary["metrics"]
    s = summary["scene_settings"]
    gamma, dim, t = summary["parameters"]["gamma"], args.dim, summary["time"]
    pos = data["pos"][:, :dim]
    r = np.sqrt(np.sum(pos * pos, axis=1))
    v_r = np.sum(pos * data["vel"][:, :dim], axis=1) / np.maximum(r, 1e-300)
    r_ref = np.linspace(1e-4, 0.5, 2000)
    rho_ref, v_ref, p_ref = sedov_solution.sedov_profile(r_ref, t, s["energy"], s["rho"], gamma, dim)
    times, energy = read_diagnostics(os.path.join(out, "diagnostics.csv"))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(17, 3.8), constrained_layout=True)
    for ax, values, ref, label in zip(axes[:3], (data["rho"], v_r, data["pressure"]), (rho_ref, v_ref, p_ref),
                                      ("density", "radial velocity", "pressure")):
        ax.plot(r, values, ".", ms=1, color="tab:blue", alpha=0.4, label="gpusph particles")
        ax.plot(r_ref, ref, "-", lw=1.3, color="black", label="similarity solution")
        ax.axvline(m["shock_radius"], color="tab:red", lw=0.8, ls="--", label="measured shock (density peak)")
        ax.set_xlabel("r")
        ax.set_ylabel(label)
        ax.set_xlim(0, 0.5)
    axes[0].legend(loc="upper left", fontsize=7)
    axes[3].plot(times, energy / energy[0] - 1.0, "-", color="tab:blue")
    axes[3].set_xlabel("t")
    axes[3].set_ylabel("E_tot / E_tot(0) - 1")
    axes[3].ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    fig.suptitle(f"Sedov {dim}D, {summary['n_particles']} particles ({s['ic']}), {summary['backend']}/"
                 f"{summary['device']}/{summary['precision']}, t = {t:.3g}: shock radius {m['shock_radius']:.4f} vs "
                 f"{m['shock_radius_exact']:.4f} ({100 * m['shock_radius_error']:+.1f}%), energy error "
                 f"{summary['energy_error']:.1e}, L1(rho) = {m['L1_density']:.3f}", fontsize=10)
    figure = os.path.join(out, "sedov_profiles.png")
    fig.savefig(figure, dpi=110)
    plt.close(fig)

    if dim == 3:  # a slab through the centre, seen from +z
        n_side = round(len(r) ** (1.0 / 3.0))
        slab = np.abs(data["pos"][:, 2]) < 1.5 / n_side
        shown, values = data["pos"][slab], data["rho"][slab]
    else:
        shown, values = data["pos"], data["rho"]
    render = render_particles(shown, values, os.path.join(out, "sedov_particles.png"), camera="xy",
                              window_size=(800, 700), point_size=4 if dim == 3 else 3)
    print(f"Sedov {dim}D: shock radius {m['shock_radius']:.4f} vs similarity {m['shock_radius_exact']:.4f} "
          f"({100 * m['shock_radius_error']:+.2f}%), peak density {m['density_peak']:.2f} (exact 4), "
          f"L1 density {m['L1_density']:.3f}, energy error {summary['energy_error']:.2e}; "
          f"{summary['steps']} steps, {summary['loop_s']:.1f} s, {summary['particle_steps_per_s']:.3g} particle-steps/s")
    print(f"wrote {figure} and {render}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
