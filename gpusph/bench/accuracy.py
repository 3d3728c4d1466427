"""Run time against error: the same scenes across resolutions, neighbour numbers, precisions and backends.

A point is one full run of a scene (start-up and compilation excluded, reported apart); its error is the
scene's metric against the analytic reference. The Pareto front (no other point is both faster and more
accurate) is what a user picks settings from.
"""

from __future__ import annotations

import itertools

from ..analytic import kh as kh_solution
from ..io.diagnostics import atomic_path
from ..run import run_scene
from ..scenes import SCENES

# (scene, dim, resolutions, the metric on the error axis, extra settings)
SWEEPS = [
    ("sod", 1, (160, 320, 640, 1280, 2560), "L1_density", ({}, {"n_neighbours": 5.0})),
    ("sod", 1, (320, 640, 1280), "L1_density", ({"kernel": "quintic"}, {"kernel": "wendland_c2"},
                                                {"formulation": "energy"}, {"viscosity_switch": "morris-monaghan"},
                                                {"time_steps": "global"}, {"time_steps": "individual"})),
    ("sod", 3, (32, 48, 64), "L1_density", ({},)),
]
OPTIONAL_SWEEPS = [  # scenes that exist once their modules are registered
    ("sedov", 3, (16, 24), "shock_radius_error", ({"time_steps": "global"}, {"time_steps": "individual"})),
    ("gresho", 2, (32, 64), "L1_vphi", ({},)),
]


# candidate defaults, each run on every scene below on top of the scene's own defaults ("{n_neighbours}": the
# candidate's neighbour number in the scene's dimension). A default is taken where it is on the Pareto front
# of every scene, not where it helps one scene at another's cost.
DEFAULT_CANDIDATES = (
    ("defaults", ()),
    ("cullen-dehnen", ("viscosity_switch=cullen-dehnen", "alpha=0")),
    ("cullen-dehnen, wendland_c4", ("viscosity_switch=cullen-dehnen", "alpha=0", "kernel=wendland_c4",
                                    "n_neighbours={n_neighbours}")),
)
# Wendland C4 with about 2.7 times the cubic spline's neighbours in 2D and 3D (Dehnen & Aly 2012 run it with
# 200 and more in 3D: no pairing instability), a little more than its default in 1D
CANDIDATE_NEIGHBOURS = {1: 6.0, 2: 60.0, 3: 200.0}
# (scene, dim, resolutions, the metric on the error axis)
DEFAULT_SCENES = (
    ("sod", 1, (320, 640), "L1_density"),
    ("sod", 3, (32, 48), "L1_density"),
    ("sedov", 3, (24, 32), "shock_radius_error"),
    ("noh", 2, (40, 80), "post_shock_density_error"),
    ("gresho", 2, (32, 64), "L1_vphi"),
    ("square", 2, (32, 64), "interface_displacement"),
    ("kh", 2, (64, 128), "growth_rate_error"),
)


def history_metrics(scene: str, summary) -> dict:
    """Metrics of a run's history rather than its end: Kelvin-Helmholtz's fitted growth rate of the mode
    amplitude (``analytic.kh.fit_growth_rate``) against the linear one."""
    if scene != "kh":
        return {}
    times = [t for t, _ in summary["history"]]
    sigma, used = kh_solution.fit_growth_rate(times, [m["mode_amplitude"] for _, m in summary["history"]])
    linear = summary["metrics"]["linear_growth_rate"]
    return {"growth_rate": sigma, "fit_points": used, "growth_rate_error": sigma / linear - 1.0}


def run_defaults(backend: str = "taichi", device: str = "cpu", precision: str = "f32", quick: bool = False,
                 log=print) -> list[dict]:
    """Every candidate default on every scene of ``DEFAULT_SCENES``: error and wall time side by side, and
    whether the run is on its scene's Pareto front (``on_front``)."""
    records = []
    for scene, dim, ns, metric in DEFAULT_SCENES:
        if scene not in SCENES:
            continue
        subset = []
        for (name, settings), n in itertools.product(DEFAULT_CANDIDATES, ns[:1] if quick else ns):
            chosen = [s.format(n_neighbours=CANDIDATE_NEIGHBOURS[dim]) for s in settings]
            result = run_scene(scene, dim=dim, n=n, backend=backend, device=device, precision=precision,
                               settings=chosen, progress=False)
            summary = result.summary
            metrics = {**summary.get("metrics", {}), **history_metrics(scene, summary)}
            error = metrics.get(metric)
            if error is not None and error != error:  # a growth rate with too few points in its window
                error = None
            record = {"scene": scene, "dim": dim, "n": n, "n_particles": summary["n_particles"],
                      "candidate": name, "settings": " ".join(chosen), "backend": backend, "device": device,
                      "precision": precision, "metric": f"|{metric}|",
                      "error": abs(error) if error is not None else None, "wall_s": summary["loop_s"],
                      "energy_error": summary["energy_error"], "metrics": metrics}
            subset.append(record)
            shown = "-" if record["error"] is None else f"{record['error']:.3e}"
            log(f"{scene} {dim}D n={n} {name}: {metric} = {shown} in {record['wall_s']:.2f} s")
        timed = [r for r in subset if r["error"] is not None]
        front = {id(timed[k]) for k in pareto_front([(r["wall_s"], r["error"]) for r in timed])}
        for r in subset:
            r["on_front"] = id(r) in front
        records.extend(subset)
    return records


def sweeps(quick: bool = False):
    for scene, dim, ns, metric, variants in SWEEPS + [s for s in OPTIONAL_SWEEPS if s[0] in SCENES]:
        yield scene, dim, (ns[:2] if quick else ns), metric, variants


def run_accuracy(backends=("taichi", "warp"), devices=("cpu",), precisions=("f64", "f32"), quick=False,
                 log=print) -> list[dict]:
    records = []
    for scene, dim, ns, metric, variants in sweeps(quick):
        for backend, device, precision, variant, n in itertools.product(backends, devices, precisions, variants, ns):
            settings = [f"{k}={v}" for k, v in variant.items()]
            summary = run_scene(scene, dim=dim, n=n, backend=backend, device=device, precision=precision,
                                settings=settings, progress=False).summary
            metrics = summary.get("metrics", {})
            record = {
                "scene": scene, "dim": dim, "n": n, "n_particles": summary["n_particles"], "backend": backend,
                "device": device, "precision": precision,
                "n_neighbours": summary["parameters"]["n_neighbours"] or "default",
                "variant": ", ".join(f"{k}={v}" for k, v in variant.items()) or "default",
                "kernel": summary["parameters"]["kernel"], "time_steps": summary["parameters"]["time_steps"],
                "wall_s": summary["loop_s"], "updates_per_particle": summary["updates_per_particle"],
                "startup_s": summary["startup_s"], "steps": summary["steps"],
                "particle_steps_per_s": summary["particle_steps_per_s"], "metric": f"|{metric}|",
                "error": abs(metrics[metric]) if metric in metrics else None, "energy_error": summary["energy_error"], "metrics": metrics,
            }
            records.append(record)
            log(f"{scene} {dim}D n={n} {backend}/{device}/{precision} {variant or ''}: {metric} = "
                f"{record['error']:.3e} in {record['wall_s']:.2f} s")
    return records


def pareto_front(points: list[tuple[float, float]]) -> list[int]:
    """Indices of the points that no other point beats in both time and error."""
    order = sorted(range(len(points)), key=lambda k: (points[k][0], points[k][1]))
    front, best = [], float("inf")
    for k in order:
        if points[k][1] < best:
            front.append(k)
            best = points[k][1]
    return front


def plot_accuracy(records: list[dict], path: str) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = sorted({(r["scene"], r["dim"]) for r in records})
    fig, axes = plt.subplots(1, len(groups), figsize=(5.2 * len(groups), 4.2), constrained_layout=True,
                             squeeze=False)
    markers = {"taichi": "o", "warp": "s"}
    for ax, (scene, dim) in zip(axes[0], groups):
        subset = [r for r in records if (r["scene"], r["dim"]) == (scene, dim) and r["error"] is not None]
        families = sorted({(r["backend"], r["device"], r["precision"], r["variant"]) for r in subset})
        for family in families:
            pts = sorted((r["wall_s"], r["error"], r["n"]) for r in subset
                         if (r["backend"], r["device"], r["precision"], r["variant"]) == family)
            label = f"{family[0]}/{family[1]}/{family[2]}" + ("" if family[3] == "default" else f", {family[3]}")
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=markers.get(family[0], "^"), lw=0.8,
                    label=label, alpha=0.85)
            for t, e, n in pts:
                ax.annotate(str(n), (t, e), fontsize=6, xytext=(2, 2), textcoords="offset points")
        front = pareto_front([(r["wall_s"], r["error"]) for r in subset])
        fx = [subset[k]["wall_s"] for k in front]
        fy = [subset[k]["error"] for k in front]
        ax.step(fx, fy, where="post", color="black", lw=1.5, alpha=0.4, label="Pareto front")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time of the run [s]")
        ax.set_ylabel(subset[0]["metric"] if subset else "error")
        ax.set_title(f"{scene} {dim}D (labels: --n)")
        ax.legend(fontsize=6)
        ax.grid(True, which="both", alpha=0.3)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return path


def best_settings(records: list[dict]) -> list[dict]:
    """For each scene, the Pareto-optimal runs (the table behind the plot)."""
    picked = []
    for scene, dim in sorted({(r["scene"], r["dim"]) for r in records}):
        subset = [r for r in records if (r["scene"], r["dim"]) == (scene, dim) and r["error"] is not None]
        picked.extend(subset[k] for k in pareto_front([(r["wall_s"], r["error"]) for r in subset]))
    return picked
