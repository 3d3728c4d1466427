"""``gpusph stress``: a battery of hard regimes, each with pass/fail criteria.

Every case is a short run from a scene (``build_scene`` with settings) or from particles made here (random and
clumpy boxes, duplicates, an expansion into vacuum, a box at rest), judged on what a run must never do:

    outcome     it finished, or stopped with the expected one-line cause (``expect``, a regular expression)
    finite      every position, velocity, density, h and thermal value of the final state is finite
    kept        every particle is still there, each id once
    energy      |E(t) - E(0)| / |E(0)| within the case's bound
    momentum    |P(t) - P(0)| within the case's bound times sqrt(2 M E(0)) (the momentum scale of the gas)
    h           every smoothing length positive and at most half the shortest periodic side

and, where the case names one, its own physics check (the pairing instability of the cubic spline at many
neighbours must show, the Wendland kernel's must not; a box at rest must stay at rest). ``QUICK`` cases run in
a few minutes on a 2-core CPU (the test suite runs them); the full battery is ``CASES``.
"""

from __future__ import annotations

import math
import re
import time as wallclock
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .errors import SimulationError, UserError
from .grid import Domain
from .physics.formulations import NAMES as FORMULATIONS
from .physics.kernels import KERNELS
from .physics.kernels import own_weight as kernels_own_weight
from .run import build_scene
from .simulation import Parameters, Particles, Simulation


@dataclass
class Case:
    """One regime. ``scene``: (name, dim, n, settings) for ``build_scene``, or ``make``: a function returning
    (particles, domain, parameters); ``t_end`` None takes the scene's end time."""

    name: str
    scene: tuple | None = None
    make: Callable | None = None
    t_end: float | None = None
    max_steps: int = 400
    energy: float = 1e-2
    momentum: float = 1e-6
    expect: str | None = None  # the cause a stop must name; None: the run must finish
    # (particles, simulation, the scene's comparison with density_scale added) -> (passed, value) of the case's
    # own physics
    check: Callable | None = None
    quick: bool = False
    # why the case fails, where it is known to (a regime outside the defaults): its failure is reported as known
    # and does not fail the battery
    known: str | None = None
    precision: str | None = None  # None: the battery's
    settings: tuple = field(default_factory=tuple)


# ------------------------------------------------------------------------------------------------ particle sets
def _periodic_box(pos: np.ndarray, pressure: float = 1.0, gamma: float = 5.0 / 3.0, vel=None, mass=None):
    n = len(pos)
    mass = np.full(n, 1.0 / n) if mass is None else mass
    spacing = n ** (-1.0 / 3.0)
    particles = Particles(pos=pos, vel=np.zeros_like(pos) if vel is None else vel, mass=mass,
                          entropy=np.full(n, pressure), h=np.full(n, 2.0 * spacing))  # A = P at rho = 1
    return particles, Domain(3, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (True, True, True))


def random_box(n: int = 4096, seed: int = 1):
    """Uniform random points (Poisson noise in density) in a periodic box at P = 1: they must relax, not blow up."""
    pos = np.random.default_rng(seed).uniform(0.0, 1.0, (n, 3))
    return (*_periodic_box(pos), Parameters())


def clumpy_box(n: int = 4096, clumps: int = 8, seed: int = 2):
    """Half the points in Gaussian clumps of width 0.03 (density contrasts of ~100), the rest uniform, P = 1."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(0.0, 1.0, (clumps, 3))
    inner = centres[rng.integers(0, clumps, n // 2)] + rng.normal(0.0, 0.03, (n // 2, 3))
    pos = np.mod(np.concatenate([inner, rng.uniform(0.0, 1.0, (n - n // 2, 3))]), 1.0)
    return (*_periodic_box(pos), Parameters())


def lattice_box(per_side: int = 16, jitter: float = 0.0, seed: int = 3):
    axis = (np.arange(per_side) + 0.5) / per_side
    pos = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    pos = np.mod(pos + np.random.default_rng(seed).uniform(-jitter, jitter, pos.shape) / per_side, 1.0)
    return pos


def duplicates_box():
    """A jittered lattice with 1% of its particles doubled (two at one point: the h iteration still solves)."""
    pos = lattice_box(16, 0.2)
    pos = np.concatenate([pos, pos[:: 100]])
    return (*_periodic_box(pos), Parameters())


def static_box(kernel: str = "cubic", n_neighbours: float | None = None, per_side: int = 16, jitter: float = 0.05):
    """A box at rest on a jittered lattice: noise may not grow (with many neighbours the cubic spline's pairing
    instability may: ``pairing``)."""
    return (*_periodic_box(lattice_box(per_side, jitter)), Parameters(kernel=kernel, n_neighbours=n_neighbours))


def vacuum_ball(n_side: int = 16):
    """A ball of gas (rho = 1, P = 1) in an open box, nothing around it: it expands into vacuum."""
    pos = lattice_box(n_side) * 2.0 - 1.0
    pos = pos[np.sum(pos ** 2, axis=1) < 1.0]
    n = len(pos)
    mass = np.full(n, 4.0 / 3.0 * math.pi / n)
    spacing = 2.0 / n_side
    particles = Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=np.full(n, 1.0),
                          h=np.full(n, 2.0 * spacing))
    return particles, Domain(3, (-1.0, -1.0, -1.0), (0.0, 0.0, 0.0), (False, False, False)), Parameters()


# ------------------------------------------------------------------------------------------------ case checks
def pairing(data: dict) -> float:
    """The fraction of particles whose nearest neighbour is closer than a third of the mean spacing."""
    pos = data["pos"]
    n = len(pos)
    spacing = n ** (-1.0 / 3.0)
    d = pos[:, None, :] - pos[None, :, :]
    d -= np.round(d)  # periodic unit box
    r2 = np.sum(d * d, axis=-1)
    np.fill_diagonal(r2, np.inf)
    return float(np.mean(np.sqrt(r2.min(axis=1)) < spacing / 3.0))


def pairs(expected: bool | None):
    """Pairing (more than a tenth of the particles paired) must show (True), must not (False), or is only
    reported (None)."""
    def check(data, sim, metrics):
        fraction = pairing(data)
        return expected is None or (fraction > 0.1) == expected, fraction
    return check


def at_rest(bound: float):
    def check(data, sim, metrics):
        c = math.sqrt(sim.parameters.gamma * float(np.mean(data["pressure"] / data["rho"])))
        v_rms = float(np.sqrt(np.mean(np.sum(data["vel"] ** 2, axis=1))))
        return v_rms <= bound * c, v_rms / c
    return check


def l1_density_within(bound: float):
    def check(data, sim, metrics):
        value = metrics.get("L1_density", math.nan) / metrics["density_scale"]
        return value <= bound, value
    return check


# ------------------------------------------------------------------------------------------------ the battery
def _cases() -> list[Case]:
    cases = [
        # individual time steps: a pair's forces act on its two particles at different times, so momentum is
        # conserved to the integrator's accuracy, not to round-off
        Case("sedov E=1e10", ("sedov", 3, 16, ("energy=1e10",)), t_end=0.05 / 1e5, momentum=1e-4, quick=True),
        Case("sedov p_background=1e-10", ("sedov", 3, 16, ("p_background=1e-10",)), t_end=0.05, momentum=1e-4),
        Case("noh 1D", ("noh", 1, 200, ()), energy=2e-2, quick=True),
        Case("noh 1D at Mach 1e8", ("noh", 1, 200, ("p_background=1e-16",)), energy=2e-2, quick=True),
        Case("noh 2D", ("noh", 2, 40, ()), energy=2e-2),
        Case("noh 3D", ("noh", 3, 16, ()), energy=2e-2, max_steps=2000),
        Case("toro 3", ("sod", 1, 320, ("variant=toro3",)), quick=True, check=l1_density_within(0.1)),
        Case("courant 0.4 (the bound)", ("sod", 1, 320, ("courant=0.4",)), energy=0.1, quick=True),
        Case("random positions", make=random_box, t_end=0.2, energy=5e-2, quick=True),
        Case("clumpy positions", make=clumpy_box, t_end=0.1, energy=5e-2),
        Case("duplicate particles", make=duplicates_box, t_end=0.1, quick=True),
        Case("vacuum expansion", make=vacuum_ball, t_end=0.5, momentum=1e-5, quick=True),
        Case("static box, 4 sound crossings", make=static_box, t_end=4.0 / math.sqrt(5.0 / 3.0), max_steps=2000,
             check=at_rest(0.02)),
    ]
    # equal masses: the thin side has n / contrast particles per unit length (n a multiple of the contrast)
    for contrast, n in ((10, 320), (100, 1000), (1000, 1000), (10000, 10000)):
        cases.append(Case(f"contact, density contrast {contrast:g}",
                          ("sod", 1, n, (f"rho_r={1.0 / contrast:g}", "p_r=1")), t_end=0.05, quick=contrast == 100))
    # in 3D the thin side's lattice is contrast^(1/3) times coarser: the cross-section (``width`` dense cells)
    # holds whole thin cells and twice the thin side's h; past a contrast of 8 on lattices (the glass tiles
    # would not fit)
    for contrast, n, width, ic in ((8, 32, 16, "glass"), (64, 32, 20, "lattice"), (1000, 20, 50, "lattice")):
        cases.append(Case(f"contact 3D, density contrast {contrast:g}",
                          ("sod", 3, n, (f"rho_r={1.0 / contrast:g}", "p_r=1", f"width={width}", f"ic={ic}")),
                          t_end=0.05))
    for scale in (1e10, 1e-10):
        for precision in ("f32", "f64"):
            cases.append(Case(f"sod in units x{scale:g} ({precision})",
                              ("sod", 1, 320, (f"rho_l={scale:g}", f"p_l={scale:g}", f"rho_r={0.125 * scale:g}",
                                               f"p_r={0.1 * scale:g}")),
                              precision=precision, check=l1_density_within(2e-2),
                              quick=precision == "f32" and scale > 1))
    # a jittered box at rest for 5 time units (6.5 sound crossings): the cubic spline pairs from ~100 neighbours
    # on (Price 2012; docs/results.md has the fractions), the Wendland kernels
    # never (Dehnen & Aly 2012); the quartic and quintic splines are reported; below a kernel's own weight
    # (Wendland C4: 20.6, C6: 28.4 in 3D) the neighbour number is refused
    for kernel in KERNELS:
        for n_ngb in (20.0, 100.0, 200.0, 400.0):
            expected = True if kernel == "cubic" and n_ngb >= 100 else (
                False if kernel.startswith("wendland") else None)
            refused = kernels_own_weight(kernel, 3) >= n_ngb
            known = ("the quintic spline at a quarter of its 83.5 neighbours: too few for its support, the "
                     "energy drifts past the bound over 6.5 sound crossings") if (kernel, n_ngb) == ("quintic", 20.0) else None
            cases.append(Case(f"{kernel}, {n_ngb:g} neighbours at rest",
                              make=lambda k=kernel, m=n_ngb: static_box(k, m, 12, jitter=0.2), t_end=5.0,
                              max_steps=2000, check=pairs(expected),
                              expect="cannot be met" if refused else None, known=known))
    for formulation in FORMULATIONS:
        cases.append(Case(f"formulation {formulation} on Sod", ("sod", 1, 320, (f"formulation={formulation}",)),
                          energy=0.1, check=l1_density_within(3e-2), quick=formulation == "entropy"))
    return cases


CASES = _cases()
QUICK = [c for c in CASES if c.quick]


def run_case(case: Case, backend: str, device: str = "cpu", precision: str = "f64") -> dict:
    """Run one case and judge it; returns its record (``passed`` and every check's value)."""
    precision = case.precision or precision
    record = {"case": case.name, "backend": backend, "device": device, "precision": precision}
    started = wallclock.perf_counter()
    compare, density_scale, sim = None, 1.0, None
    try:
        if case.scene is not None:
            scene, dim, n, settings = case.scene
            setup = build_scene(scene, dim, n, list(settings) + list(case.settings))[0]
            particles, domain, parameters, t_end = setup.particles, setup.domain, setup.parameters, setup.t_end
            compare = setup.compare
            density_scale = float((setup.settings or {}).get("rho_l", 1.0))
        else:
            particles, domain, parameters = case.make()
            t_end = None
        t_end = case.t_end if case.t_end is not None else t_end
        n = len(particles)
        sim = Simulation(particles, domain, parameters, backend=backend, device=device, precision=precision)
        sim.run(t_end, max_steps=case.max_steps)
        outcome, message = "finished", ""
    except (SimulationError, UserError) as error:
        outcome, message = "stopped", str(error)
    record["wall_s"] = wallclock.perf_counter() - started
    record["outcome"], record["message"] = outcome, message
    checks = {}
    if case.expect is None:
        checks["outcome"] = (outcome == "finished", outcome if not message else f"{outcome}: {message[:120]}")
    else:
        checks["outcome"] = (outcome == "stopped" and re.search(case.expect, message) is not None,
                             f"{outcome}: {message[:120]}")
    if sim is not None and outcome == "finished":
        data = sim.particles()
        finite = all(np.all(np.isfinite(data[k])) for k in ("pos", "vel", "rho", "h", "internal_energy"))
        checks["finite"] = (finite, finite)
        kept = len(np.unique(data["ids"]))
        checks["kept"] = (len(data["ids"]) == n and kept == n, kept)
        first, last = sim.initial, sim.last
        scale = max(abs(first.e_tot), 1e-300)
        energy = abs(last.e_tot - first.e_tot) / scale
        checks["energy"] = (energy <= case.energy, energy)
        momentum = float(np.linalg.norm(np.subtract(last.momentum, first.momentum)))
        momentum /= math.sqrt(2.0 * first.mass * scale)
        checks["momentum"] = (momentum <= case.momentum, momentum)
        reach = domain.reach
        h_ok = bool(np.all(data["h"] > 0) and np.all(data["h"] <= reach))
        checks["h"] = (h_ok, [float(np.min(data["h"])), float(np.max(data["h"]))])
        if case.check is not None:
            metrics = {**(compare(data, sim.time) if compare is not None else {}), "density_scale": density_scale}
            passed, value = case.check(data, sim, metrics)
            checks["physics"] = (bool(passed), value)
        record["steps"], record["time"] = sim.step_count, sim.time
    record["checks"] = {k: {"passed": bool(p), "value": v} for k, (p, v) in checks.items()}
    record["passed"] = all(p for p, _ in checks.values())
    record["result"] = "pass" if record["passed"] else ("known failure" if case.known else "FAIL")
    if case.known:
        record["known"] = case.known
    return record


def run_stress(backends, devices=("cpu",), precisions=("f64",), quick: bool = False, only=None,
               log=print) -> list[dict]:
    cases = QUICK if quick else CASES
    if only:
        names = {c.name for c in CASES}
        unknown = [o for o in only if o not in names]
        if unknown:
            raise UserError(f"stress: no case named {', '.join(repr(u) for u in unknown)} (see gpusph stress --list)")
        cases = [c for c in CASES if c.name in only]
    records = []
    for backend in backends:
        for device in devices:
            for precision in precisions:
                for case in cases:
                    if case.precision is not None and case.precision != precision and len(precisions) > 1:
                        continue  # a case of fixed precision runs once
                    record = run_case(case, backend, device, precision)
                    records.append(record)
                    failed = [k for k, c in record["checks"].items() if not c["passed"]]
                    log(f"{record['result']}  {case.name} ({backend}/{device}/"
                        f"{record['precision']}, {record['wall_s']:.1f} s){'' if not failed else ': ' + ', '.join(failed)}")
    return records


def record_result(record: dict) -> str:
    return {"FAIL": "**FAIL**"}.get(record["result"], record["result"])


def failures(records: list[dict]) -> list[dict]:
    """The records that fail the battery (a known failure does not)."""
    return [r for r in records if r["result"] == "FAIL"]


def table(records: list[dict]) -> str:
    lines = ["| case | backend | precision | result | outcome | energy | momentum | h range | physics | wall |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in records:
        c = r["checks"]

        def value(key, fmt="{:.2e}"):
            if key not in c:
                return "-"
            v = c[key]["value"]
            text = fmt.format(v) if isinstance(v, float) else (
                f"{v[0]:.3g}-{v[1]:.3g}" if isinstance(v, list) else str(v))
            return text if c[key]["passed"] else f"**{text}**"

        outcome = r["outcome"] if not r["message"] else f"{r['outcome']}: {r['message'][:60]}"
        lines.append(f"| {r['case']} | {r['backend']}/{r['device']} | {r['precision']} | "
                     f"{record_result(r)} | {outcome} | {value('energy')} | "
                     f"{value('momentum')} | {value('h')} | {value('physics', '{:.3g}')} | {r['wall_s']:.1f} s |")
    return "\n".join(lines)
