"""Noh implosion in 3D: convergence of the post-shock state with resolution, for the seed's viscosity and the
reconstructed one (the scene's default).

    python demos/noh_convergence.py --n 12 24                              # on the CPU (minutes)
    python demos/noh_convergence.py --device cuda --precision f32 --n 48 96 128 --out runs/noh_conv
    python demos/noh_convergence.py --plot-only --out runs/noh_conv        # the figure from saved runs

Each run leaves <out>/noh3d_n<N>_<viscosity>.json (summary and metrics) and .npz (radius, density, radial
velocity and entropy of up to 200,000 particles drawn at random); the figure <out>/noh_convergence.png shows
the density profiles and the post-shock density against n. No snapshots are written (a 3D run at n = 128 has
8.8 million particles).
"""

import argparse
import glob
import json
import os
import sys

import numpy as np

from gpusph.errors import UserError
from gpusph.run import run_scene
from gpusph.scenes.sedov import radial_profile

VISCOSITIES = {"reconstructed": "viscosity_reconstruction=true", "seed": "viscosity_reconstruction=false"}
SAMPLE = 200_000


def run_one(n, viscosity, args) -> dict:
    summary = run_scene("noh", dim=3, n=n, backend=args.backend, device=args.device, precision=args.precision,
                        settings=[VISCOSITIES[viscosity], *args.settings], progress=False)
    data = summary["simulation"].particles()
    pos, vel = data["pos"], data["vel"]
    r = np.sqrt(np.sum(pos * pos, axis=1))
    v_r = np.sum(pos * vel, axis=1) / np.maximum(r, 1e-300)
    keep = np.random.default_rng(0).permutation(len(r))[:SAMPLE]
    stem = os.path.join(args.out, f"noh3d_n{n}_{viscosity}")
    record = {key: summary[key] for key in ("n", "n_particles", "steps", "loop_s", "energy_error", "backend",
                                            "device", "precision", "time", "metrics")}
    record["viscosity"] = viscosity
    np.savez_compressed(stem + ".npz", r=r[keep].astype(np.float32), rho=data["rho"][keep].astype(np.float32),
                        v_r=v_r[keep].astype(np.float32), entropy=data["entropy"][keep].astype(np.float32))
    with open(stem + ".json", "w") as f:
        json.dump(record, f, indent=1)
    m = record["metrics"]
    print(f"n = {n:4d} {viscosity:13s} {record['n_particles']:9d} particles: post-shock density "
          f"{m['post_shock_density']:.2f} / 64 ({100 * m['post_shock_density_error']:+.1f}%), shock radius "
          f"{100 * m['shock_radius_error']:+.1f}%, rms speed {m['post_shock_speed_rms']:.3f}, density scatter "
          f"{m['post_shock_density_scatter']:.3f}, energy error {record['energy_error']:.1e}; {record['steps']} steps "
          f"in {record['loop_s']:.1f} s", flush=True)
    return record


def plot(out: str) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gpusph.analytic import noh as noh_solution

    records = []
    for path in sorted(glob.glob(os.path.join(out, "noh3d_n*_*.json"))):
        with open(path) as f:
            records.append(json.load(f))
    if not records:
        raise UserError(f"no runs in {out}")
    records.sort(key=lambda rec: (rec["viscosity"], rec["n"]))
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.6), constrained_layout=True)
    colours = plt.cm.viridis(np.linspace(0, 0.85, len({rec["n"] for rec in records})))
    colour_of = {n: c for n, c in zip(sorted({rec["n"] for rec in records}), colours)}
    t = records[0]["time"]
    r_ref = np.linspace(1e-4, 0.5, 1000)
    rho_ref, _, _ = noh_solution.noh_solution(r_ref, t, 5.0 / 3.0, 3, 1.0, 1.0)
    for ax, viscosity in zip(axes[:2], ("seed", "reconstructed")):
        for rec in (r for r in records if r["viscosity"] == viscosity):
            sample = np.load(os.path.join(out, f"noh3d_n{rec['n']}_{viscosity}.npz"))
            centres, mean = radial_profile(sample["r"], sample["rho"], 0.005, 0.5)
            ax.plot(centres, mean, "-", color=colour_of[rec["n"]],
                    label=f"n = {rec['n']} ({rec['n_particles']:.2g} particles): {rec['metrics']['post_shock_density']:.1f}")
        ax.plot(r_ref, rho_ref, "k-", lw=1.2, label="exact")
        ax.axvspan(0.1 * t / 3, 0.8 * t / 3, color="tab:green", alpha=0.1)
        ax.set(xlim=(0, 0.5), ylim=(0, 75), xlabel="r", ylabel="mean density",
               title=f"{viscosity} viscosity: binned mean density at t = {t:g}")
        ax.legend(fontsize=7)
    for viscosity, marker in (("seed", "s"), ("reconstructed", "o")):
        chosen = [rec for rec in records if rec["viscosity"] == viscosity]
        if chosen:
            axes[2].plot([rec["n"] for rec in chosen], [-rec["metrics"]["post_shock_density_error"] for rec in chosen],
                         marker + "-", label=f"{viscosity} viscosity")
    n_all = np.array(sorted({rec["n"] for rec in records}), dtype=float)
    first = min(records, key=lambda rec: (rec["n"], rec["viscosity"] != "reconstructed"))
    axes[2].plot(n_all, -first["metrics"]["post_shock_density_error"] * first["n"] / n_all, "k:", lw=1,
                 label="1 / n")
    axes[2].set(xscale="log", yscale="log", xlabel="n (particles per unit length)",
                ylabel="1 - (post-shock density) / 64", title="Noh 3D: post-shock density error against resolution")
    axes[2].legend(fontsize=8)
    device = {f"{rec['backend']}/{rec['device']}/{rec['precision']}" for rec in records}
    fig.suptitle(f"Noh implosion 3D ({', '.join(sorted(device))})", fontsize=10)
    figure = os.path.join(out, "noh_convergence.png")
    fig.savefig(figure, dpi=110)
    plt.close(fig)
    return figure


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, nargs="+", default=[12, 24])
    parser.add_argument("--viscosity", nargs="+", default=list(VISCOSITIES), choices=list(VISCOSITIES))
    parser.add_argument("--backend", default=None, choices=("warp", "taichi"))
    parser.add_argument("--device", default=None, choices=("cpu", "cuda"))
    parser.add_argument("--precision", default="f64", choices=("f32", "f64"))
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", default=None, help="output directory (default demos/output/noh_convergence)")
    parser.add_argument("--plot-only", action="store_true", help="only draw the figure from the runs in --out")
    parser.add_argument("--no-plot", action="store_true", help="only run (where matplotlib is missing)")
    args = parser.parse_args(argv)
    args.out = args.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "output", "noh_convergence")
    try:
        os.makedirs(args.out, exist_ok=True)
        if not args.plot_only:
            for viscosity in args.viscosity:
                for n in args.n:
                    run_one(n, viscosity, args)
        if not args.no_plot:
            print(f"wrote {plot(args.out)}")
    except UserError as exc:
        print(f"noh_convergence demo: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
