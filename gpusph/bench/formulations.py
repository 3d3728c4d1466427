"""The seed's Taylor-Sedov comparison of formulations, and the cost of each term of the force pass.

``run_formulations``: the same 3D Sedov blast (``gpusph.scenes.sedov``) with every formulation: the total
energy error at the end and the shock radius against R(t) = beta (E t^2 / rho)^(1/5), beta = 1.15167.

``run_terms``: force-pass time with and without each optional term, on the given backends: the terms that
are off are not in the compiled code ("skip what a scene doesn't need").
"""

from __future__ import annotations

import time

from ..errors import UserError
from ..physics.formulations import FORMULATIONS
from ..run import run_scene
from ..simulation import Parameters, Simulation
from .throughput import uniform_box


def run_formulations(n: int = 24, dim: int = 3, backend: str | None = None, device: str = "cpu",
                     precision: str = "f64", log=print) -> list[dict]:
    records = []
    for formulation in FORMULATIONS:
        try:
            summary = run_scene("sedov", dim=dim, n=n, backend=backend, device=device, precision=precision,
                                settings=[f"formulation={formulation}"], progress=False)
        except (UserError, RuntimeError) as exc:  # a formulation that blows up is a result too
            records.append({"formulation": formulation, "n": n, "failed": str(exc), "backend": backend,
                            "device": device, "precision": precision})
            log(f"{formulation}: failed: {exc}")
            continue
        summary.pop("simulation")
        m = summary["metrics"]
        record = {"formulation": formulation, "n": n, "n_particles": summary["n_particles"],
                  "steps": summary["steps"], "energy_error": summary["energy_error"],
                  "max_energy_error": summary.get("max_energy_error"),
                  "shock_radius": m.get("shock_radius"), "shock_radius_exact": m.get("shock_radius_exact"),
                  "shock_radius_error": m.get("shock_radius_error"), "density_peak": m.get("density_peak"),
                  "L1_density": m.get("L1_density"), "wall_s": summary["loop_s"], "backend": summary["backend"],
                  "device": device, "precision": precision}
        records.append(record)
        log(f"{formulation}: energy error {record['energy_error']:+.2e}, shock radius {record['shock_radius']:.4f} "
            f"vs {record['shock_radius_exact']:.4f} ({record['shock_radius_error']:+.2%}), peak density "
            f"{record['density_peak']:.2f}")
    return records


TERMS = [("no viscosity", dict(viscosity=False)), ("viscosity", dict()), ("viscosity + Balsara", dict(balsara=True)),
         ("viscosity + conduction", dict(conduction=True)),
         ("viscosity + reconstruction", dict(viscosity_reconstruction=True)),
         ("energy formulation", dict(formulation="energy")),
         ("geometric formulation", dict(formulation="geometric"))]


def run_terms(n: int = 20000, backends=("taichi", "warp"), device: str = "cpu", precision: str = "f64",
              repeats: int = 5, rounds: int = 5, log=print) -> list[dict]:
    """The best of ``rounds`` batches of ``repeats`` density passes (with the grid build they need) and force
    passes per configuration, the configurations interleaved round by round so that a slow spell of a shared
    machine does not favour one of them."""
    records = []
    for backend in backends:
        sims = {}
        for label, overrides in TERMS:
            particles, domain = uniform_box(n)
            sims[label] = Simulation(particles, domain, Parameters(**overrides), backend=backend, device=device,
                                     precision=precision)
            sims[label]._force_pass()
        best = {(label, phase): float("inf") for label in sims for phase in ("density", "force")}
        for _ in range(rounds):
            for label, sim in sims.items():
                for phase, run_pass in (("density", sim._density_pass), ("force", sim._force_pass)):
                    sim.backend.synchronize()
                    start = time.perf_counter()
                    for _ in range(repeats):
                        run_pass()
                    sim.backend.synchronize()
                    best[label, phase] = min(best[label, phase], (time.perf_counter() - start) / repeats)
        for label, sim in sims.items():
            records.append({"backend": backend, "device": device, "precision": precision, "terms": label,
                            "n_particles": sim.n, "density_pass_ms": 1e3 * best[label, "density"],
                            "force_pass_ms": 1e3 * best[label, "force"]})
            log(f"{backend}/{device}/{precision} {label}: density pass {1e3 * best[label, 'density']:.2f} ms, "
                f"force pass {1e3 * best[label, 'force']:.2f} ms")
    return records
