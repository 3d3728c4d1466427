"""Springel's mixing Gedankenexperiment (Springel's 2010/2014 SPH lecture notes), computed with the code's own
density estimate, at several resolutions.

    python demos/mixing.py                   # 3D n = 16, 32, 64 and 1D n = 256 ... 4096 (seconds)
    python demos/mixing.py --dim 3 --n 32 64 128

For each run: the thermal energy of the separated phases (lecture: 1), after mixing at fixed entropies
(lecture: (5/8)(9/2)^(2/3) = 1.70) and the entropy change that mixing at constant energy needs (lecture: 2.58;
the lecture rounds it to 2.55). Writes demos/output/mixing/: mixing.png (the three numbers against the
resolution, with the lecture's values) and the renders mixing_separated.png (density) and mixing_mixed.png
(entropy) of the middle 3D resolution (n = 32 by default: its lattice points stay visible).
"""

import argparse
import os
import sys

import numpy as np

from gpusph.errors import UserError
from gpusph.render.particles import render_particles
from gpusph.run import run_scene

DEFAULT_NS = {3: [16, 32, 64], 1: [256, 1024, 4096]}
KEYS = (("E_therm_separated", "E_therm_separated_lecture", "E_therm before mixing"),
        ("E_therm_mixed", "E_therm_mixed_lecture", "E_therm after mixing, fixed A"),
        ("entropy_change", "entropy_change_lecture", "Delta S to mix at fixed energy"))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dim", type=int, nargs="+", default=[3, 1], choices=(1, 3))
    parser.add_argument("--n", type=int, nargs="+", default=None, help="resolutions (default: per dimension)")
    parser.add_argument("--backend", default=None, choices=("warp", "taichi"))
    parser.add_argument("--device", default=None, choices=("cpu", "cuda"))
    parser.add_argument("--precision", default="f64", choices=("f32", "f64"))
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", default=None, help="output directory (default demos/output/mixing)")
    args = parser.parse_args(argv)
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "output", "mixing")
    os.makedirs(out, exist_ok=True)
    results = {}
    try:
        for dim in args.dim:
            for n in args.n or DEFAULT_NS[dim]:
                summary = run_scene("mixing", dim=dim, n=n, backend=args.backend, device=args.device,
                                    precision=args.precision, settings=args.settings, progress=False)
                m = summary["metrics"]
                results.setdefault(dim, []).append((n, m, summary))
                print(f"mixing {dim}D n = {n} ({summary['n_particles']} particles): E_therm "
                      f"{m['E_therm_separated']:.4f} before (lecture 1), {m['E_therm_mixed']:.4f} after mixing "
                      f"(lecture {m['E_therm_mixed_lecture']:.4f}), Delta S = {m['entropy_change']:.4f} (lecture "
                      f"{m['entropy_change_lecture']:.4f}), A_bar = {m['A_bar']:.4f} ({m['A_bar_lecture']:.4f}), "
                      f"mixed density {m['rho_mixed_mean']:.4f}")
    except UserError as exc:
        print(f"mixing demo: error: {exc}", file=sys.stderr)
        return 2

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(14, 3.9), constrained_layout=True)
    markers = {3: "o-", 1: "s--"}
    for ax, (key, lecture_key, label) in zip(axes, KEYS):
        for dim, rows in sorted(results.items(), reverse=True):
            ns = np.array([n for n, _, _ in rows], dtype=float)
            ax.semilogx(ns, [mm[key] for _, mm, _ in rows], markers[dim], ms=4, label=f"gpusph {dim}D")
        lecture = next(iter(results.values()))[0][1][lecture_key]
        ax.axhline(lecture, color="black", lw=1, ls=":", label=f"Springel's lecture {lecture:.3f}")
        ax.set_xlabel("n (dense-phase particles per unit length)")
        ax.set_title(label, fontsize=10)
        ax.legend(fontsize=7)
    fig.suptitle("Mixing two phases at P = 2/3 (A = 1/48 and 2/3, total mass 9/2) with the code's density estimate",
                 fontsize=10)
    figure = os.path.join(out, "mixing.png")
    fig.savefig(figure, dpi=110)
    plt.close(fig)

    if 3 in results:
        n, _, summary = results[3][len(results[3]) // 2]  # the middle resolution: its points are still visible
        data = summary.particles
        render_particles(data["pos"], data["rho"], os.path.join(out, "mixing_separated.png"), point_size=5)
        from gpusph.run import build_scene

        setup, _, _, _ = build_scene("mixing", 3, n, args.settings)
        mixed = setup.info["mixed_particles"]
        render_particles(mixed.pos, mixed.entropy, os.path.join(out, "mixing_mixed.png"), label="entropy",
                         point_size=5)
    print(f"wrote {figure} and the renders in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
