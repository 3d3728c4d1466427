"""The Taylor-Sedov comparison of formulations in Springel's lecture, and the cost of each term of the force pass.

``run_formulations``: the same 3D Sedov blast (``gpusph.scenes.sedov``) with every formulation and the global
time step, to the end time: the total energy error at the end and its largest excursion, the shock radius against
R(t) = beta (E t^2 / rho)^(1/5), beta = 1.15167, and the peak density. Formulations that evolve u get the
thermal time step (``Parameters.thermal_courant``); one whose u still falls to zero at a finite rate is run
again with an explicit energy floor a tenth of the background's u, and the record says how many
particle-steps the floor held.

``run_terms``: force-pass time with and without each optional term, on the given backends: the terms that
are off are not in the compiled code ("skip what a scene doesn't need").
"""

from __future__ import annotations

import time

from ..configuration import FORMULATIONS
from ..errors import SimulationError
from ..physics.formulations import formulation as formulation_module
from ..run import run_scene
from ..scenes import sedov
from ..simulation import Parameters, Simulation
from .throughput import uniform_box

FLOOR_FRACTION = 0.1  # the energy floor, where a formulation needs one, in units of the background's u


def run_formulations(n: int = 32, dim: int = 3, backend: str | None = None, device: str = "cpu",
                     precision: str = "f64", log=print) -> list[dict]:
    records = []
    gamma = sedov.DEFAULT_PARAMETERS["gamma"]
    u_background = sedov.SETTINGS["p_background"] / ((gamma - 1.0) * sedov.SETTINGS["rho"])
    for formulation in FORMULATIONS:
        settings = [f"formulation={formulation}", "time_steps=global"]  # the lecture's comparison: one global step
        stopped = None
        try:
            summary = run_scene("sedov", dim=dim, n=n, backend=backend, device=device, precision=precision,
                                settings=settings, progress=False).summary
        except SimulationError as exc:  # u falls to zero at a finite rate: run again with a floor
            stopped = str(exc)
            log(f"{formulation}: {stopped}; again with an energy floor")
            settings.append(f"energy_floor={FLOOR_FRACTION * u_background:g}")
            summary = run_scene("sedov", dim=dim, n=n, backend=backend, device=device, precision=precision,
                                settings=settings, progress=False).summary
        m = summary["metrics"]
        record = {"formulation": formulation, "thermal": formulation_module(formulation).THERMAL, "n": n,
                  "n_particles": summary["n_particles"], "t_end": summary["time"], "steps": summary["steps"],
                  "thermal_limited_steps": summary["thermal_limited_steps"],
                  "without_floor": stopped, "floored_particle_steps": summary["floored_particle_steps"],
                  "energy_floor": FLOOR_FRACTION * u_background if stopped else None,
                  "energy_error": summary["energy_error"], "max_energy_error": summary["max_energy_error"],
                  "shock_radius": m.get("shock_radius"), "shock_radius_exact": m.get("shock_radius_exact"),
                  "shock_radius_error": m.get("shock_radius_error"), "density_peak": m.get("density_peak"),
                  "L1_density": m.get("L1_density"), "wall_s": summary["loop_s"], "backend": summary["backend"],
                  "device": device, "precision": precision}
        records.append(record)
        log(f"{formulation}: energy error {record['energy_error']:+.2e} (largest {record['max_energy_error']:.2e}), "
            f"shock radius {record['shock_radius']:.4f} vs {record['shock_radius_exact']:.4f} "
            f"({record['shock_radius_error']:+.2%}), peak density {record['density_peak']:.2f}, "
            f"{record['thermal_limited_steps']} steps set by the thermal step, "
            f"{record['floored_particle_steps']} particle-steps on the floor")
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
            sims[label].force_pass()
        best = {(label, phase): float("inf") for label in sims for phase in ("density", "force")}
        for _ in range(rounds):
            for label, sim in sims.items():
                for phase, run_pass in (("density", sim.density_pass), ("force", sim.force_pass)):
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
