"""Noh implosion in 3D: convergence of the post-shock state with resolution, for three schemes: ``standard``
(the Monaghan 1997 signal-velocity viscosity on the raw velocity jump, no conduction: the scheme of Springel's
lecture notes), ``reconstructed`` (the viscosity on the reconstructed jump) and ``reconstructed-conduction``
(that viscosity with artificial conduction, the scene's default).

    python demos/noh_convergence.py --n 12 24                              # on the CPU (minutes)
    python demos/noh_convergence.py --device cuda --precision f32 --n 48 96 128 --out runs/noh_conv
    python demos/noh_convergence.py --plot-only --out runs/noh_conv        # the figure from saved runs

Each run leaves <out>/noh3d_n<N>_<scheme>.json (summary and metrics) and .npz (radius, density, radial
velocity and entropy of up to 200,000 particles drawn at random); the figure <out>/noh_convergence.png shows
the density profiles, the mean post-shock density and the particles' entropy scatter against n, and each
scheme's particle entropies at its largest n. No snapshots are written (a 3D run at n = 128 has 8.8 million
particles).
"""

import argparse
import glob
import json
import os
import sys

import numpy as np

from gpusph.errors import UserError
from gpusph.io.diagnostics import atomic_path, atomic_write_text
from gpusph.run import run_scene
from gpusph.scenes import noh as noh_scene
from gpusph.scenes.common import radial_profile

# every scheme names both switches, so the scene's defaults do not leak into the comparison
SCHEMES = {
    "standard": ["viscosity_reconstruction=false", "conduction=false"],
    "reconstructed": ["viscosity_reconstruction=true", "conduction=false"],
    "reconstructed-conduction": ["viscosity_reconstruction=true", "conduction=true"],
}
SAMPLE = 200_000
# the names that runs saved before a scheme was renamed carry
FORMER_SCHEME_NAMES = {"seed": "standard"}
GAMMA = noh_scene.DEFAULT_PARAMETERS["gamma"]  # every scheme keeps the scene's gamma


def run_one(n, scheme, args) -> dict:
    summary = run_scene("noh", dim=3, n=n, backend=args.backend, device=args.device, precision=args.precision,
                        settings=[*SCHEMES[scheme], *args.settings], progress=False)
    data = summary.particles
    pos, vel = data["pos"], data["vel"]
    r = np.sqrt(np.sum(pos * pos, axis=1))
    v_r = np.sum(pos * vel, axis=1) / np.maximum(r, 1e-300)
    keep = np.random.default_rng(0).permutation(len(r))[:SAMPLE]
    stem = os.path.join(args.out, f"noh3d_n{n}_{scheme}")
    record = {key: summary[key] for key in ("n", "n_particles", "steps", "loop_s", "energy_error", "backend",
                                            "device", "precision", "time", "metrics")}
    record["scheme"] = scheme
    # both written atomically: a run interrupted here leaves the old files or the new ones
    with atomic_path(stem + ".npz") as tmp:
        np.savez_compressed(tmp, r=r[keep].astype(np.float32), rho=data["rho"][keep].astype(np.float32),
                            v_r=v_r[keep].astype(np.float32), entropy=data["entropy"][keep].astype(np.float32))
    atomic_write_text(stem + ".json", json.dumps(record, indent=1))
    m = record["metrics"]
    print(f"n = {n:4d} {scheme:24s} {record['n_particles']:9d} particles: post-shock density "
          f"{m['post_shock_density']:.2f} / 64 ({100 * m['post_shock_density_error']:+.1f}%), shock radius "
          f"{100 * m['shock_radius_error']:+.1f}%, rms speed {m['post_shock_speed_rms']:.3f}, density scatter "
          f"{m['post_shock_density_scatter']:.3f}, ln A scatter {m['post_shock_entropy_scatter']:.3f} (median A "
          f"{100 * m['post_shock_entropy_median_error']:+.1f}%), energy error {record['energy_error']:.1e}; "
          f"{record['steps']} steps "
          f"in {record['loop_s']:.1f} s", flush=True)
    return record


def load_records(out: str) -> list:
    records = []
    for path in sorted(glob.glob(os.path.join(out, "noh3d_n*_*.json"))):
        try:
            with open(path) as f:
                record = json.load(f)
            record.setdefault("scheme", record.get("viscosity"))  # runs saved before the scheme had a name
            record["scheme"] = FORMER_SCHEME_NAMES.get(record["scheme"], record["scheme"])
            if record["scheme"] not in SCHEMES:
                raise ValueError(f"unknown scheme {record['scheme']!r}")
            missing = {"n", "n_particles", "time", "metrics", "backend", "device", "precision"} - set(record)
            if missing:
                raise ValueError(f"no {', '.join(sorted(missing))}")
            sample = np.load(os.path.splitext(path)[0] + ".npz")  # written beside the record
        except (OSError, ValueError, KeyError) as exc:  # a file this demo did not write, or a lost sample
            raise UserError(f"{path}: not a readable run of this demo ({exc})") from None
        record["sample"] = {key: sample[key] for key in sample.files}
        if "post_shock_entropy_scatter" not in record["metrics"]:  # older runs: from the sample (entropy formulation)
            shell = shell_of(record["sample"]["r"], record)
            record["metrics"]["post_shock_entropy_scatter"] = float(np.std(np.log(record["sample"]["entropy"][shell])))
        records.append(record)
    if not records:
        raise UserError(f"no runs in {out}")
    records.sort(key=lambda rec: (list(SCHEMES).index(rec["scheme"]), rec["n"]))
    return records


def shell_of(r, record):
    """The scene's metric shell (``scenes.noh.metric_shell``) at the record's time."""
    r_lo, r_hi = noh_scene.metric_shell(record["time"], GAMMA, noh_scene.SETTINGS)
    return (r > r_lo) & (r < r_hi)


def plot(out: str) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gpusph.analytic import noh as noh_solution

    records = load_records(out)
    schemes = [name for name in SCHEMES if any(rec["scheme"] == name for rec in records)]
    fig, axes = plt.subplots(2, 3, figsize=(17, 9.5), constrained_layout=True)
    colours = plt.cm.viridis(np.linspace(0, 0.85, len({rec["n"] for rec in records})))
    colour_of = {n: c for n, c in zip(sorted({rec["n"] for rec in records}), colours)}
    t = records[0]["time"]
    r_ref = np.linspace(1e-4, 0.5, 1000)
    rho_ref, _, _ = noh_solution.noh_solution(r_ref, t, GAMMA, 3, 1.0, 1.0)
    rho2, _, p2 = noh_solution.noh_post_shock(GAMMA, 3)
    entropy_exact = p2 / rho2 ** GAMMA
    shell = noh_scene.metric_shell(t, GAMMA, noh_scene.SETTINGS)
    for ax, scheme in zip(axes[0], schemes):
        for rec in (r for r in records if r["scheme"] == scheme):
            centres, mean = radial_profile(rec["sample"]["r"], rec["sample"]["rho"], 0.005, 0.5)
            ax.plot(centres, mean, "-", color=colour_of[rec["n"]],
                    label=f"n = {rec['n']} ({rec['n_particles']:.2g} particles): {rec['metrics']['post_shock_density']:.1f}")
        ax.plot(r_ref, rho_ref, "k-", lw=1.2, label="exact")
        ax.axvspan(*shell, color="tab:green", alpha=0.1)
        ax.set(xlim=(0, 0.5), ylim=(0, 75), xlabel="r", ylabel="mean density", title=f"{scheme}: binned mean density")
        ax.legend(fontsize=7)
    markers = dict(zip(SCHEMES, "sod"))
    for scheme in schemes:
        chosen = [rec for rec in records if rec["scheme"] == scheme]
        n_run = np.array([rec["n"] for rec in chosen])
        # |error| on the log axis; a run above 64 (overshoot) is drawn hollow
        error = np.array([rec["metrics"]["post_shock_density_error"] for rec in chosen])
        line, = axes[1, 0].plot(n_run, np.abs(error), markers[scheme] + "-", label=scheme)
        above = error > 0
        if above.any():
            axes[1, 0].plot(n_run[above], error[above], markers[scheme], color="white",
                            markeredgecolor=line.get_color(), label=f"{scheme} (above 64)")
        axes[1, 1].plot(n_run, [rec["metrics"]["post_shock_entropy_scatter"] for rec in chosen], markers[scheme] + "-",
                        color=line.get_color(), label=scheme)
        largest = chosen[-1]
        sample = largest["sample"]
        inside = sample["r"] < 0.3
        axes[1, 2].plot(sample["r"][inside][::4], sample["entropy"][inside][::4] / entropy_exact, ",",
                        color=line.get_color(), alpha=0.5)
        axes[1, 2].plot([], [], "o", color=line.get_color(), label=f"{scheme}, n = {largest['n']}")
    n_all = np.array(sorted({rec["n"] for rec in records}), dtype=float)
    first = min(records, key=lambda rec: (rec["n"], rec["scheme"] != "reconstructed"))
    axes[1, 0].plot(n_all, abs(first["metrics"]["post_shock_density_error"]) * first["n"] / n_all, "k:", lw=1,
                    label="1 / n")
    axes[1, 0].set(xscale="log", yscale="log", xlabel="n (particles per unit length)",
                   ylabel="|1 - (mean post-shock density) / 64|", title="mean post-shock density: error")
    axes[1, 1].set(xscale="log", yscale="log", xlabel="n (particles per unit length)",
                   ylabel="std of ln A over the shell's particles",
                   title="per particle: entropy scatter (0 exact)")
    axes[1, 2].axhline(1.0, color="k", lw=1)
    axes[1, 2].axvspan(*shell, color="tab:green", alpha=0.1)
    axes[1, 2].set(xlim=(0, 0.3), ylim=(0, 4), xlabel="r", ylabel="A / A_exact (every 4th sampled particle)",
                   title="particle entropies at the largest n")
    # the runs' n as plain tick labels (log axes would print 3x10^1), leaving out one too close to the last
    ticks = [n_all[0]]
    for n in n_all[1:]:
        if n > 1.15 * ticks[-1]:
            ticks.append(n)
    for ax in axes[1, :2]:
        ax.set_xticks(ticks, [f"{n:g}" for n in ticks])
        ax.set_xticks([], minor=True)
    for ax in axes[1]:
        ax.legend(fontsize=7)
    device = {f"{rec['backend']}/{rec['device']}/{rec['precision']}" for rec in records}
    fig.suptitle(f"Noh implosion 3D at t = {t:g} ({', '.join(sorted(device))})", fontsize=10)
    figure = os.path.join(out, "noh_convergence.png")
    fig.savefig(figure, dpi=100)
    plt.close(fig)
    return figure


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, nargs="+", default=[12, 24])
    parser.add_argument("--scheme", nargs="+", default=list(SCHEMES), choices=list(SCHEMES))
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
            for scheme in args.scheme:
                for n in args.n:
                    run_one(n, scheme, args)
        if not args.no_plot:
            print(f"wrote {plot(args.out)}")
    except UserError as exc:
        print(f"noh_convergence demo: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
