r"""1D spherical Lagrangian hydrodynamics with self-gravity: the reference solution of Evrard's collapse.

A. E. Evrard, "Beyond N-body: 3D cosmological gas dynamics", MNRAS 235, 911-934 (1988): a gas sphere
of mass ``M``, radius ``R``, density ``rho(r) = M / (2 pi R**2 r)`` (so ``M(r) = M (r/R)**2``), specific internal
energy ``u = 0.05 G M / R``, ``gamma = 5/3``, at rest at ``t = 0`` in vacuum, collapses under its own gravity,
bounces and sends a shock out through the infalling envelope.  Time unit ``sqrt(R**3 / (G M))``.  The initial
energies are ``E_int = 0.05 G M**2 / R`` and ``E_pot = -G int M(r) dm / r = -(2/3) G M**2 / R``.

Scheme (R. D. Richtmyer & K. W. Morton, *Difference Methods for Initial-Value Problems*, 2nd ed. (1967),
ch. 12, "von Neumann-Richtmyer" staggered Lagrangian hydrodynamics), in mass-shell form:

* Nodes ``i = 0..N`` (shell boundaries) carry the radius ``r_i`` and velocity ``v_i``; node 0 is the centre,
  held at ``r = 0, v = 0``.  Zones ``k = 0..N-1`` between ``r_k`` and ``r_{k+1}`` carry the fixed mass
  ``dm_k``, the specific internal energy ``e_k`` and (derived) volume, density and pressure::

      V_k = (4 pi / 3)(r_{k+1}**3 - r_k**3),  rho_k = dm_k / V_k,  P_k = (gamma - 1) rho_k e_k.      (1)

* Artificial viscosity (von Neumann & Richtmyer, J. Appl. Phys. 21, 232 (1950), quadratic term, plus the
  linear term of Landshoff, LANL report LA-1930 (1955)) acts only in compressing zones::

      q_k = rho_k (c_Q dv_k**2 + c_L c_k |dv_k|)   if dv_k = v_{k+1} - v_k < 0,  else 0.          (2)

* Momentum for the node mass ``m_i = (dm_{i-1} + dm_i) / 2``, with ``A_i = 4 pi r_i**2`` and a zero-pressure
  (vacuum) exterior, ``P_N + q_N = 0``::

      m_i dv_i/dt = A_i [(P + q)_{i-1} - (P + q)_i] + F^grav_i.                                   (3)

* Gravity is exact for spherical symmetry: ``g(r) = -G M(<r) / r**2``.  Its nodal force is taken as minus the
  gradient of the exact potential energy of the zoned sphere (each zone of uniform density)::

      W = sum_k W_k,  W_k = -G int_{r_k}^{r_{k+1}} M(r) dm / r
        = -G [ (3/2) dm_k M_k f1 + 3 dm_k**2 f2 ],                                                (4)
      f1 = (2x + h) / Q,  f2 = (3/2 x**3 + 2 x**2 h + x h**2 + h**3 / 5) / Q**2,
      Q = 3 x**2 + 3 x h + h**2,   x = r_k,  h = r_{k+1} - r_k,  M_k = sum_{j<k} dm_j,

  written in ``h`` so that thin shells lose no digits; ``F^grav_i = -dW/dr_i``.  For a thin zone
  ``W_k -> -G dm_k (M_k + dm_k/2) / r_k``: the force is ``m g`` with the enclosed mass, and (4) makes the
  gravitational work exactly the change of ``W`` in the time-continuous limit.  ``W`` is also the
  ``e_pot`` reported; at ``t = 0`` it converges to ``-(2/3) G M**2 / R`` as the zones shrink.

* Energy (first law, ``de = -(P + q) dV / dm``) is written with the same face areas and velocities as (3)::

      dm_k de_k/dt = -(P + q)_k (A_{k+1} v_{k+1} - A_k v_k),                                      (5)

  so the pressure and viscous work in (3) and (5) cancel term by term (the "compatible" discretisation of
  Caramana, Burton, Shashkov & Whalen, J. Comput. Phys. 146, 227 (1998)): kinetic + thermal energy is
  conserved to round-off by the pressure forces, and the total, with (4), to the time-integration error.

* Time integration: predictor-corrector (second order).  The predictor advances ``r, v, e`` by ``dt/2`` with
  the rates at ``t^n``; the corrector uses the rates at the half step for ``v^{n+1}``, then the mean velocity
  ``vbar = (v^n + v^{n+1}) / 2`` both for ``r^{n+1} = r^n + dt vbar`` and in (5): with these choices
  ``sum m (v^{n+1}**2 - v^n**2) / 2`` equals the discrete pressure work exactly.
* Time step: ``dt = C / max(s_k / h_k, |dv_k| / h_k, sqrt(|a_i| / h_i))`` with the signal speed
  ``s_k = c_k (1 + c_L) + 2 c_Q |dv_k|`` (Courant condition including the viscous term), no zone crushed within
  a step, and an acceleration limit (``h_i`` the thinner neighbouring zone); growth at most 20 % a step, and
  output times are hit exactly.
* The surface is a free boundary: the outermost node feels only the pressure of the last zone and gravity, so
  the edge expands as a rarefaction into the vacuum, and a shock reaching it accelerates the last, light zones.

Result (:class:`SphereResult`; attribute or ``result["..."]`` access): ``profiles`` maps each requested output
time to a dict of zone arrays ``r`` (mass-midpoint radius of the zone), ``rho``, ``v_r`` (mean of the two
boundary velocities), ``u``, ``pressure``, ``entropy`` (``A = P / rho**gamma``), ``q`` (viscous pressure),
``mass`` (enclosed mass at ``r``), plus ``r_edges`` and ``v_edges`` (nodes); ``energy`` holds arrays ``t``,
``e_kin``, ``e_int``, ``e_pot``, ``e_tot`` sampled during the run; ``n_steps`` the number of steps.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "SphereResult", "lagrangian_sphere", "evrard_initial_conditions", "evrard_collapse", "evrard_reference",
    "shell_potential_energy", "shell_gravity_force", "shock_radius", "radial_profile_l1",
]

FOUR_PI = 4.0 * np.pi


@dataclass
class SphereResult:
    """Output of :func:`lagrangian_sphere` (see the module docstring); ``result[key]`` works like attributes."""

    profiles: dict
    energy: dict
    n_steps: int
    dm: np.ndarray = field(repr=False)
    gamma: float = 5.0 / 3.0

    def __getitem__(self, key):
        return getattr(self, key)

    def keys(self):
        return ("profiles", "energy", "n_steps", "dm", "gamma")


def _zone_geometry(r):
    """``x = r_k``, ``h = r_{k+1} - r_k`` and ``Q = 3x^2 + 3xh + h^2`` (so ``V = 4 pi h Q / 3``, eq. 1/4)."""
    x = r[:-1]
    h = r[1:] - x
    return x, h, 3.0 * x * x + 3.0 * x * h + h * h


def shell_potential_energy(r_edges, dm, G=1.0) -> float:
    """Exact gravitational energy ``W`` (eq. 4) of spherical zones of uniform density between ``r_edges``."""
    r = np.asarray(r_edges, dtype=np.float64)
    dm = np.asarray(dm, dtype=np.float64)
    x, h, Q = _zone_geometry(r)
    M_in = np.concatenate(([0.0], np.cumsum(dm)[:-1]))
    f1 = (2.0 * x + h) / Q
    f2 = (1.5 * x ** 3 + 2.0 * x * x * h + x * h * h + 0.2 * h ** 3) / (Q * Q)
    return float(-G * np.sum(1.5 * dm * M_in * f1 + 3.0 * dm * dm * f2))


def _gravity_derivatives(x, h, Q, a, b):
    """``dW_k/dh`` and ``dW_k/dx|_y`` of eq. (4) for ``W_k = -(a f1 + b f2)`` (``a = 3/2 G dm M_k``,
    ``b = 3 G dm^2``).

    Quotient rule on ``f1, f2`` gives (with ``y = x + h``, so ``d/dy = d/dh`` and ``d/dx|_y = d/dx|_h - d/dh``)::

        Q^3 dW/dh   = a Q (3x + h)(x + h)         + b (3x^4 + 6x^3 h + 4.2x^2 h^2 + 1.4x h^3 + 0.2h^4)
        Q^3 dW/dx|h = a Q (6x^2 + 6x h + h^2)     + b (4.5x^4 + 7.5x^3 h + 4.5x^2 h^2 + 1.4x h^3 + 0.2h^4)

    (polynomials written in Horner form in ``h``).
    """
    x2 = x * x
    iQ3 = 1.0 / (Q * Q * Q)
    tail = h * h * (1.4 * x + 0.2 * h)
    p_h = x2 * (3.0 * x2 + h * (6.0 * x + 4.2 * h)) + h * tail
    p_x = x2 * (4.5 * x2 + h * (7.5 * x + 4.5 * h)) + h * tail
    aQ = a * Q
    dW_dh = (aQ * (3.0 * x + h) * (x + h) + b * p_h) * iQ3
    dW_dx = (aQ * (6.0 * x2 + h * (6.0 * x + h)) + b * p_x) * iQ3 - dW_dh
    return dW_dh, dW_dx


def shell_gravity_force(r_edges, dm, G=1.0):
    """Nodal gravity ``F_i = -dW/dr_i`` of eq. (4) (length ``N + 1``; entry 0, the fixed centre, is unused).

    Zone ``k`` touches nodes ``k`` (inner) and ``k + 1`` (outer): ``F_i = -(dW_{i-1}/dy + dW_i/dx)``.
    """
    r = np.asarray(r_edges, dtype=np.float64)
    dm = np.asarray(dm, dtype=np.float64)
    M_in = np.concatenate(([0.0], np.cumsum(dm)[:-1]))
    x, h, Q = _zone_geometry(r)
    dW_dh, dW_dx = _gravity_derivatives(x, h, Q, 1.5 * G * dm * M_in, 3.0 * G * dm * dm)
    return _assemble(dW_dh, dW_dx)


def _assemble(dW_dh, dW_dx):
    F = np.empty(dW_dh.size + 1)
    F[0] = -dW_dx[0]
    F[1:-1] = -(dW_dh[:-1] + dW_dx[1:])
    F[-1] = -dW_dh[-1]
    return F


class _Lagrangian:
    """State and rates of the staggered scheme (eqs. 1-5) for fixed zone masses."""

    def __init__(self, dm, gamma, G, q_quad, q_lin):
        self.dm = dm
        self.gamma = gamma
        self.G = G
        self.q_quad = q_quad
        self.q_lin = q_lin
        self.M_in = np.concatenate(([0.0], np.cumsum(dm)[:-1]))
        self.dm_over_vol = dm / (FOUR_PI / 3.0)          # rho = dm_over_vol / (h Q), eq. (1)
        self.grav_a = 1.5 * G * dm * self.M_in           # coefficients of eq. (4)
        self.grav_b = 3.0 * G * dm * dm
        # Node masses: half of each neighbouring zone; the centre node (index 0) never moves.
        self.m_node = 0.5 * (np.concatenate((dm, [0.0])) + np.concatenate(([0.0], dm)))
        self.inv_m_node = np.concatenate(([0.0], 1.0 / self.m_node[1:]))

    def rates(self, r, v, e):
        """Accelerations and the pieces of eq. (5) at one state (vectorised over zones)."""
        g = self.gamma
        x, h, Q = _zone_geometry(r)
        rho = self.dm_over_vol / (h * Q)
        cs2 = (g * (g - 1.0)) * np.maximum(e, 0.0)
        cs = np.sqrt(cs2)
        comp = np.minimum(v[1:] - v[:-1], 0.0)                               # compressive velocity jump
        Ptot = rho * (cs2 * (1.0 / g) + comp * (self.q_quad * comp - self.q_lin * cs))   # P + q, eqs. (1, 2)
        A = FOUR_PI * r * r
        dW_dh, dW_dx = _gravity_derivatives(x, h, Q, self.grav_a, self.grav_b)
        F = _assemble(dW_dh, dW_dx)
        F[1:-1] += A[1:-1] * (Ptot[:-1] - Ptot[1:])                           # eq. (3)
        F[-1] += A[-1] * Ptot[-1]                                             # vacuum outside: P_N + q_N = 0
        acc = F * self.inv_m_node                                             # eq. (3); centre stays fixed
        return acc, Ptot, A, h, cs, comp

    def work(self, Ptot, A, v):
        """``de/dt`` of eq. (5) for face areas ``A`` and velocities ``v``."""
        Av = A * v
        return -Ptot * (Av[1:] - Av[:-1]) / self.dm

    def timestep(self, acc, h, cs, comp, courant):
        """Courant, no-crushing and acceleration limits (module docstring)."""
        speed = np.abs(comp)
        signal = cs * (1.0 + self.q_lin) + (2.0 * self.q_quad) * speed
        rate = max(np.max(signal / h), np.max(speed / h))
        h_node = np.minimum(np.concatenate((h[:1], h)), np.concatenate((h, h[-1:])))
        rate = max(rate, np.sqrt(np.max(np.abs(acc) / h_node)))
        return courant / rate

    def energies(self, r, v, e):
        e_kin = 0.5 * float(np.sum(self.m_node * v * v))
        e_int = float(np.sum(self.dm * e))
        e_pot = shell_potential_energy(r, self.dm, self.G)
        return e_kin, e_int, e_pot

    def profile(self, r, v, e):
        x, h, Q = _zone_geometry(r)
        rho = self.dm_over_vol / (h * Q)
        P = (self.gamma - 1.0) * rho * e
        comp = np.minimum(v[1:] - v[:-1], 0.0)
        cs = np.sqrt(self.gamma * (self.gamma - 1.0) * np.maximum(e, 0.0))
        q = rho * comp * (self.q_quad * comp - self.q_lin * cs) + 0.0      # + 0.0: no -0.0 where comp = 0
        return dict(
            r=np.cbrt(x ** 3 + 0.5 * h * Q),            # radius of the zone's mass midpoint
            rho=rho, v_r=0.5 * (v[1:] + v[:-1]), u=e.copy(), pressure=P, entropy=P / rho ** self.gamma, q=q,
            mass=self.M_in + 0.5 * self.dm, r_edges=r.copy(), v_edges=v.copy(),
        )


def lagrangian_sphere(r_edges, dm, u, v=None, *, gamma=5.0 / 3.0, G=1.0, t_end=1.0, t_out=(), energy_every=0.01,
                      courant=0.5, q_quad=2.0, q_lin=0.3, max_steps=5_000_000) -> SphereResult:
    """Evolve a self-gravitating gas sphere with the 1D Lagrangian scheme of the module docstring.

    ``r_edges`` (N + 1, increasing, ``r_edges[0] = 0``): zone boundaries; ``dm`` (N): zone masses; ``u`` (N):
    specific internal energies; ``v`` (N + 1): boundary velocities (default at rest).  Profiles are stored at
    the times in ``t_out`` (hit exactly); energies at ``t = 0``, at the first step past each multiple of
    ``energy_every``, and at every output time and ``t_end``.
    ``c_Q = q_quad`` and ``c_L = q_lin`` are the viscosity coefficients of eq. (2).
    """
    r = np.array(r_edges, dtype=np.float64)
    dm = np.array(dm, dtype=np.float64)
    e = np.array(u, dtype=np.float64) * np.ones(dm.size)
    v = np.zeros(r.size) if v is None else np.array(v, dtype=np.float64)
    if r.ndim != 1 or r.size != dm.size + 1 or v.shape != r.shape:
        raise ValueError("need len(r_edges) == len(v) == len(dm) + 1")
    if r[0] != 0.0 or np.any(np.diff(r) <= 0.0) or np.any(dm <= 0.0) or np.any(e < 0.0):
        raise ValueError("r_edges must start at 0 and increase; dm > 0; u >= 0")
    if not gamma > 1.0:
        raise ValueError("gamma must be > 1")
    v[0] = 0.0
    t_end = float(t_end)
    outs = sorted({float(t) for t in t_out if 0.0 <= float(t) <= t_end})
    model = _Lagrangian(dm, float(gamma), float(G), float(q_quad), float(q_lin))

    profiles = {}
    log = {k: [] for k in ("t", "e_kin", "e_int", "e_pot")}

    def record_energy(t):
        ek, ei, ep = model.energies(r, v, e)
        for k, val in zip(("t", "e_kin", "e_int", "e_pot"), (t, ek, ei, ep)):
            log[k].append(val)

    t = 0.0
    record_energy(t)
    if outs and outs[0] == 0.0:
        profiles[0.0] = model.profile(r, v, e)
        outs.pop(0)
    stops = outs + ([t_end] if not outs or outs[-1] < t_end else [])
    every = float(energy_every) if energy_every else np.inf
    k_energy = 1
    n_steps = 0
    dt_prev = np.inf
    while stops:
        acc, Ptot, A, h, cs, comp = model.rates(r, v, e)
        if not h.min() > 0.0:
            raise RuntimeError(f"zone inversion at t = {t:.6g}; lower courant")
        dt = min(model.timestep(acc, h, cs, comp, courant), 1.2 * dt_prev)
        stop = stops[0]
        hit = t + dt >= stop * (1.0 - 1e-14)
        if hit:
            dt = stop - t
        elif t + 2.0 * dt > stop:
            dt = 0.5 * (stop - t)                 # approach the output time in two equal steps
        # Predictor: half step with the rates at t^n.
        r_h = r + (0.5 * dt) * v
        v_h = v + (0.5 * dt) * acc
        e_h = e + (0.5 * dt) * model.work(Ptot, A, v)
        acc_h, Ptot_h, A_h = model.rates(r_h, v_h, e_h)[:3]
        # Corrector: half-step forces; mean velocity for the motion and the work (exact KE + IE balance).
        v_new = v + dt * acc_h
        v_bar = 0.5 * (v + v_new)
        e = e + dt * model.work(Ptot_h, A_h, v_bar)
        r = r + dt * v_bar
        v = v_new
        t = stop if hit else t + dt
        dt_prev = dt
        n_steps += 1
        if n_steps > max_steps:
            raise RuntimeError("max_steps exceeded")
        if hit:
            stops.pop(0)
            if stop in outs:
                profiles[stop] = model.profile(r, v, e)
        if hit or t >= k_energy * every:
            record_energy(t)
            while k_energy * every <= t:
                k_energy += 1

    energy = {k: np.asarray(val) for k, val in log.items()}
    energy["e_tot"] = energy["e_kin"] + energy["e_int"] + energy["e_pot"]
    return SphereResult(profiles=profiles, energy=energy, n_steps=n_steps, dm=dm, gamma=float(gamma))


def evrard_initial_conditions(n_zones=2000, u0=0.05, mass=1.0, radius=1.0, G=1.0):
    """Equal-mass zones of Evrard's sphere: ``M(r) = M (r/R)^2`` gives ``r_i = R sqrt(i / N)``.

    Returns ``(r_edges, dm, u)`` with ``u = u0 G M / R`` in every zone.
    """
    n = int(n_zones)
    if n < 2:
        raise ValueError("n_zones must be >= 2")
    r_edges = radius * np.sqrt(np.arange(n + 1) / n)
    dm = np.full(n, mass / n)
    u = np.full(n, u0 * G * mass / radius)
    return r_edges, dm, u


def evrard_collapse(n_zones=2000, t_out=(0.8,), t_end=3.0, energy_every=0.01, gamma=5.0 / 3.0, u0=0.05,
                    courant=0.5, q_quad=2.0, q_lin=0.3, mass=1.0, radius=1.0, G=1.0) -> SphereResult:
    """Evrard (1988) adiabatic collapse with ``n_zones`` equal-mass shells (see the module docstring)."""
    r_edges, dm, u = evrard_initial_conditions(n_zones, u0, mass, radius, G)
    return lagrangian_sphere(r_edges, dm, u, gamma=gamma, G=G, t_end=t_end, t_out=t_out,
                             energy_every=energy_every, courant=courant, q_quad=q_quad, q_lin=q_lin)


@functools.lru_cache(maxsize=4)
def evrard_reference(n_zones=4000, t_out=(0.5, 0.8, 1.2, 2.0, 3.0), t_end=3.0) -> SphereResult:
    """Memoised high-resolution :func:`evrard_collapse` (treat the returned arrays as read-only)."""
    return evrard_collapse(n_zones=n_zones, t_out=tuple(t_out), t_end=t_end)


def shock_radius(profile, r_range=(0.0, np.inf)) -> float:
    """Radius of the zone with the largest viscous pressure ``q`` within ``r_range`` of a profile dict.

    While a single strong shock is present (e.g. the outgoing accretion shock at ``t = 0.8``) this is its
    position to within a zone; later, weaker waves can compete, hence ``r_range``.
    """
    r = np.asarray(profile["r"])
    q = np.where((r >= r_range[0]) & (r <= r_range[1]), np.asarray(profile["q"]), -np.inf)
    return float(r[int(np.argmax(q))])


def radial_profile_l1(r, values, ref_r, ref_values, r_range=(0.01, 1.0), relative=False) -> float:
    """Mean ``|values - ref(r)|`` over the points with ``r_range[0] <= r <= r_range[1]``.

    The reference (``ref_r`` increasing, e.g. a profile's zone radii) is interpolated linearly in ``log r``.
    With ``relative=True`` the result is divided by the mean ``|ref(r)|`` over the same points.
    """
    r = np.asarray(r, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    ref_r = np.asarray(ref_r, dtype=np.float64)
    ref_values = np.asarray(ref_values, dtype=np.float64)
    if r.shape != values.shape or ref_r.shape != ref_values.shape:
        raise ValueError("r/values and ref_r/ref_values must have matching shapes")
    if np.any(np.diff(ref_r) <= 0.0) or ref_r[0] <= 0.0:
        raise ValueError("ref_r must be positive and increasing")
    sel = (r >= r_range[0]) & (r <= r_range[1]) & np.isfinite(values)
    if not np.any(sel):
        raise ValueError("no points inside r_range")
    ref = np.interp(np.log(r[sel]), np.log(ref_r), ref_values)
    l1 = float(np.mean(np.abs(values[sel] - ref)))
    if relative:
        l1 /= float(np.mean(np.abs(ref)))
    return l1
