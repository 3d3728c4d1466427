"""gpusph against PySPH on the same problem and machine: the Sod shock tube, time at matched error.

PySPH (the Python SPH framework a user would otherwise pick) runs its own ``sod_shocktube`` example with its
traditional grad-h SPH scheme (``--scheme tsph``, the closest to Springel & Hernquist 2002) to t = 0.2, with
``--nl`` particles on the dense half [-0.5, 0], i.e. 2 nl per unit length, which is gpusph's ``--n``. Both
errors are the particle-mean L1 of density over |x| < 0.4 against the same exact solution. PySPH's time is its
own "Run took" (its Cython compilation excluded, as gpusph's is). PySPH is an optional extra
(``pip install pysph``), never needed by the tests; it may live in another Python (``--pysph-python``).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile

import numpy as np

from ..analytic import riemann
from ..errors import UserError
from ..io.diagnostics import atomic_path
from ..run import run_scene

_DUMP = """
import json, sys, glob
import numpy as np
from pysph.solver.utils import load
files = sorted(glob.glob(sys.argv[1] + '/sod_shocktube_*.npz'))
data = load(files[-1])
f = data['arrays']['fluid']
np.savez(sys.argv[2], x=f.x, rho=f.rho, u=f.u, p=f.p, t=data['solver_data']['t'])
"""


def pysph_available(python: str) -> bool:
    result = subprocess.run([python, "-c", "import pysph"], capture_output=True)
    return result.returncode == 0


def l1_errors(x, rho, u, p, t, gamma=1.4, x_metric=0.4) -> dict:
    sel = np.abs(x) < x_metric
    r, v, pe = riemann.sample(1.0, 0.0, 1.0, 0.125, 0.0, 0.1, gamma, x[sel], t)
    return {"L1_density": float(np.mean(np.abs(rho[sel] - r))), "L1_velocity": float(np.mean(np.abs(u[sel] - v))),
            "L1_pressure": float(np.mean(np.abs(p[sel] - pe)))}


def run_pysph(python: str, nl: int, workdir: str) -> dict:
    out = os.path.join(workdir, f"pysph_nl{nl}")
    cmd = [python, "-m", "pysph.examples.gas_dynamics.sod_shocktube", "--scheme", "tsph", "--nl", str(nl),
           "--tf", "0.2", "-d", out, "--pfreq", "100000000"]
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"PySPH failed: {result.stderr[-2000:]}")
    took = re.search(r"Run took:\s*([0-9.eE+-]+)", result.stdout)
    dump = os.path.join(workdir, f"pysph_nl{nl}.npz")
    subprocess.run([python, "-c", _DUMP, out, dump], check=True, capture_output=True)
    data = np.load(dump)
    return {"code": "pysph (tsph)", "n": 2 * nl, "n_particles": int(len(data["x"])),
            "wall_s": float(took.group(1)) if took else float("nan"),
            **l1_errors(data["x"], data["rho"], data["u"], data["p"], float(data["t"]))}


def run_gpusph(n: int, backend: str, device: str, precision: str) -> dict:
    summary = run_scene("sod", dim=1, n=n, backend=backend, device=device, precision=precision, progress=False)
    return {"code": f"gpusph ({backend}/{device}/{precision})", "n": n, "n_particles": summary["n_particles"],
            "wall_s": summary["loop_s"], **{k: v for k, v in summary["metrics"].items() if k.startswith("L1")}}


def time_at_error(points: list[dict], error: float) -> float:
    """Wall time at a given L1(rho), interpolated in log-log between the measured runs (extrapolated at the
    ends along the nearest segment)."""
    pts = sorted((p["L1_density"], p["wall_s"]) for p in points)
    e = np.log([p[0] for p in pts])
    t = np.log([p[1] for p in pts])
    k = int(np.clip(np.searchsorted(e, np.log(error)), 1, len(e) - 1))
    slope = (t[k] - t[k - 1]) / (e[k] - e[k - 1])
    return float(np.exp(t[k - 1] + slope * (np.log(error) - e[k - 1])))


def run_compare(pysph_python: str | None = None, resolutions=(320, 640, 1280, 2560), backend: str = "warp",
                device: str = "cpu", precision: str = "f64", log=print) -> dict:
    python = pysph_python or sys.executable
    if not pysph_available(python):
        raise UserError(f"PySPH is not importable by {python}: `pip install pysph` (into this or another Python, "
                        "then --pysph-python PATH)")
    with tempfile.TemporaryDirectory() as workdir:
        run_pysph(python, 40, workdir)  # warm-up: PySPH compiles its kernels on the first run
        theirs = []
        for n in resolutions:
            theirs.append(run_pysph(python, n // 2, workdir))
            log(f"pysph n={n}: L1(rho) = {theirs[-1]['L1_density']:.3e} in {theirs[-1]['wall_s']:.2f} s")
    run_gpusph(160, backend, device, precision)  # warm-up: compile
    ours = []
    for n in resolutions:
        ours.append(run_gpusph(n, backend, device, precision))
        log(f"gpusph n={n}: L1(rho) = {ours[-1]['L1_density']:.3e} in {ours[-1]['wall_s']:.2f} s")
    ratios = []
    for point in theirs:
        ours_time = time_at_error(ours, point["L1_density"])
        ratios.append({"L1_density": point["L1_density"], "pysph_s": point["wall_s"], "gpusph_s": ours_time,
                       "speedup": point["wall_s"] / ours_time})
    return {"pysph": theirs, "gpusph": ours, "matched_error": ratios}


def plot_compare(result: dict, path: str) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4.2), constrained_layout=True)
    for key, marker in (("pysph", "o"), ("gpusph", "s")):
        pts = result[key]
        ax.plot([p["wall_s"] for p in pts], [p["L1_density"] for p in pts], marker=marker, label=pts[0]["code"])
        for p in pts:
            ax.annotate(str(p["n"]), (p["wall_s"], p["L1_density"]), fontsize=7, xytext=(3, 3),
                        textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time of the run [s]")
    ax.set_ylabel("L1 error of density, |x| < 0.4, t = 0.2")
    ax.set_title("Sod 1D: gpusph vs PySPH on one machine (labels: n)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return path
