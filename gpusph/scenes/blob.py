"""The blob test (Agertz et al. 2007, MNRAS 380, 963, section 5): a dense cloud struck by a supersonic wind, 3D.

Units: lengths in cloud radii R (``radius`` = 1), ambient density ``rho_ambient`` = 1 and pressure
``pressure`` = 1, so the ambient sound speed is c = sqrt(gamma P / rho) = 1.291 for gamma = 5/3. A sphere of
radius R and density chi rho_ambient (``chi`` = 10) sits in pressure balance with the ambient gas (so its
temperature, u = P / ((gamma - 1) rho), is 1/chi of the ambient one), at rest, in a periodic box of
``box_x`` x ``box_y`` x ``box_z`` = 10 R x 10 R x 30 R (Agertz's box), centred in x and y, its centre
``cloud_z`` = 5 R from the upstream face z = 0. The ambient gas moves along +z at v_wind = ``mach`` c
(Agertz: Mach 2.7; ``--set mach=10`` is the "Mach number 10 shock that strikes an overdense cloud" of
Springel's lecture notes).
gamma = 5/3.

Particles have equal masses, so the cloud's spacing is chi^(1/3) = 2.15 times smaller than the ambient one.
``--n`` is the number of cloud particles per cloud radius, R / dx_cloud; the ambient spacing is
chi^(1/3) R / n. ``ic=glass`` (default) tiles a cached relaxed periodic glass of p^3 particles: the box with
ambient-scale tiles, the particles inside the sphere removed, and the sphere filled from the same glass scaled
down by chi^(1/3) (cut out of a block of whole tiles centred on the cloud). The box must hold whole tiles, so
p is picked from ``glass_tile`` - 4 .. ``glass_tile`` + 4 (default 8; each new size is relaxed once, seconds,
and cached) and the spacing is rounded so that the x axis holds whole tiles: the run's own resolution,
``info["n_effective"]``, is within a few percent of ``--n`` (n = 6 gives 6.03 with p = 7 in the default box).
``ic=lattice`` uses cubic lattices instead. The particle mass is m = rho_ambient V_box / N_box (the ambient
particles before the hole is cut), so the mean ambient density is exact, and the cloud's spacing is
(m / rho_cloud)^(1/3); the cloud holds N_cloud ~ (4 pi / 3) n^3 particles, and its initial mass is
M_cloud = N_cloud m.

Time scales (Agertz et al. 2007, section 5; the same definitions as Spheral's BlobTest script): the cloud
crushing time t_cs = 2 R chi^(1/2) / v_wind and the Kelvin-Helmholtz time tau_KH = 1.6 t_cs (for the
defaults, t_cs = 1.814 and tau_KH = 2.903). The end time is ``t_end_kh`` = 4 tau_KH (the range of Agertz's
fig. 6) unless ``--t-end`` says otherwise.
The wind crosses the 30 R box in 8.6 = 3.0 tau_KH, after which the cloud's wake re-enters upstream, as in
Agertz's periodic wind tunnel.

Metrics (``compare``), with Agertz's definition of cloud material: gas (any particle, not only the cloud's own)
with rho > ``rho_threshold`` chi rho_ambient = 0.64 rho_cloud and T < ``u_threshold`` T_ambient = 0.9 T_ambient,
where T is proportional to the specific internal energy u (one species):

* ``surviving_fraction``: the mass of such gas over the initial cloud mass M_cloud (Agertz's fig. 6). At t = 0
  it is below 1 in SPH: the density of the cloud's outermost particles is smoothed across the contact
  (density between rho_ambient and rho_cloud) and part of them fall below 0.64 rho_cloud;
* ``surviving_fraction_relative``: the same mass over its t = 0 value (computed in the build by the engine's
  density pass on the region around the cloud, see ``initial_cloud_gas_mass``), which starts at 1 (up to the round-off
  of another device or precision deciding a particle that sits exactly on the threshold);
* ``surviving_fraction_cloud_particles``: only the original cloud particles counted (as Spheral does);
* ``cloud_velocity``: the original cloud particles' mean velocity along the wind over v_wind (0 at rest, 1
  when the cloud moves with the wind); ``t_over_tau_kh``, ``t_cs``, ``tau_kh``.

There is no analytic solution. Agertz et al. report that the mesh codes lose most of the cloud by ~2 tau_KH,
while standard SPH keeps a large part of it to 4 tau_KH (the cloud's surface is held together by the spurious
surface tension of the density-entropy formulation); artificial conduction (Price 2008: ``--set
conduction=true``) lets the phases mix. Without conduction the surviving fraction rises again late in the run,
as the periodic wind, having crossed the box, compresses the remaining cloud again; at the default n = 6 the
cloud radius is only a few kernel support radii, so the results are not converged (measured surviving
fractions: docs/results.md, "Blob").
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import UserError
from ..grid import Domain
from ..host import host_physics
from ..simulation import Parameters, Particles
from .base import Setup
from . import glass
from .common import check_dim, check_ic, initial_state, smoothing_length_guess
from .lattice import cubic_lattice

NAME = "blob"
DESCRIPTION = ("Blob test (Agertz et al. 2007): a cloud of density contrast 10 in pressure balance, hit by a Mach 2.7 "
               "wind, 3D periodic box of 10 x 10 x 30 cloud radii (t_end = 4 tau_KH = 11.6)")
RESOLUTION_HELP = ("cloud particles per cloud radius (default 6: 912 cloud and 65,761 ambient particles in Agertz's "
                   "box; the ambient spacing is chi^(1/3) times larger; particles scale as n^3)")
DIMS = (3,)
DEFAULT_N = {3: 6}
SETTINGS = {"radius": 1.0, "chi": 10.0, "mach": 2.7, "rho_ambient": 1.0, "pressure": 1.0, "box_x": 10.0,
            "box_y": 10.0, "box_z": 30.0, "cloud_z": 5.0, "ic": "glass", "glass_tile": 8, "rho_threshold": 0.64,
            "u_threshold": 0.9, "t_end_kh": 4.0}
DEFAULT_PARAMETERS = {"gamma": 5.0 / 3.0}

# Agertz et al. (2007), section 5: tau_KH ~ 1.6 t_cs for chi = 10 and the cloud-sized KH mode
TAU_KH_OVER_T_CS = 1.6
# a glass tile may be stretched along an axis by at most this much so that the box holds whole tiles
MAX_TILE_STRETCH = 0.1


def time_scales(settings: dict, gamma: float) -> dict:
    """v_wind, the cloud crushing time t_cs = 2 R chi^(1/2) / v_wind and tau_KH = 1.6 t_cs (Agertz et al. 2007)."""
    s = settings
    c_ambient = math.sqrt(gamma * s["pressure"] / s["rho_ambient"])
    v_wind = s["mach"] * c_ambient
    t_cs = 2.0 * s["radius"] * math.sqrt(s["chi"]) / v_wind
    return {"c_ambient": c_ambient, "v_wind": v_wind, "t_cs": t_cs, "tau_kh": TAU_KH_OVER_T_CS * t_cs}


def check_settings(s: dict) -> None:
    if not s["chi"] > 1:
        raise UserError(f"blob: chi (cloud / ambient density) must be > 1 (got {s['chi']})")
    if not s["mach"] > 0:
        raise UserError(f"blob: mach must be > 0 (got {s['mach']})")
    if not (s["radius"] > 0 and s["rho_ambient"] > 0 and s["pressure"] > 0):
        raise UserError("blob: radius, rho_ambient and pressure must be positive")
    if not (s["box_x"] > 2 and s["box_y"] > 2):
        raise UserError("blob: box_x and box_y (in cloud radii) must be > 2 so that the cloud fits")
    if not 1 < s["cloud_z"] < s["box_z"] - 1:
        raise UserError(f"blob: cloud_z must be in (1, box_z - 1) cloud radii (got {s['cloud_z']}, box_z "
                        f"{s['box_z']})")
    if not (s["rho_threshold"] > 0 and s["u_threshold"] > 0):
        raise UserError("blob: rho_threshold and u_threshold must be positive")
    if not s["t_end_kh"] >= 0:
        raise UserError(f"blob: t_end_kh must be >= 0 (got {s['t_end_kh']})")
    check_ic(NAME, s["ic"])
    if s["ic"] == "glass" and s["glass_tile"] < 4:
        raise UserError(f"blob: glass_tile must be >= 4 (got {s['glass_tile']})")


def axis_counts(box: np.ndarray, cell: float, what: str) -> np.ndarray:
    """Cells of size ``cell`` per box axis, rounded to whole numbers (an axis stretched by at most 10%)."""
    counts = np.maximum(np.round(box / cell), 1).astype(int)
    stretch = np.max(np.abs(box / counts / cell - 1.0))
    if stretch > MAX_TILE_STRETCH:
        raise UserError(f"blob: the box is not close to a whole number of {what} at this --n (a {stretch:.0%} "
                        "stretch of an axis); change --n or the box dimensions")
    return counts


def glass_tiling(box_x: float, spacing: float, preferred: int) -> tuple[int, float]:
    """(particles per glass-tile side, tile size): whole tiles along x as close as possible to ``spacing``.

    The x axis holds k tiles of p particles per side; p is taken from preferred - 4 .. preferred + 4 (each size
    relaxed once and cached), so that p k is within a few percent of box_x / spacing at any --n; among
    equally close ones the preferred size wins."""
    nominal = box_x / spacing
    best = None
    for p in range(max(4, preferred - 4), preferred + 5):
        for k in {max(1, int(math.floor(nominal / p))), int(math.ceil(nominal / p))}:
            cost = abs(p * k - nominal) / nominal + 0.01 * abs(p - preferred)
            if best is None or cost < best[0]:
                best = (cost, p, k)
    _, p, k = best
    return p, box_x / k


def ambient_positions(box: np.ndarray, spacing: float, s: dict) -> tuple[np.ndarray, int]:
    """The ambient particles filling the box [0, box) (before the hole is cut), and the glass tile size (or 0)."""
    if s["ic"] == "lattice":
        count_x = max(1, int(round(box[0] / spacing)))
        counts = axis_counts(box, box[0] / count_x, "lattice cells")
        axes = [(np.arange(c) + 0.5) * (b / c) for c, b in zip(counts, box)]
        grid = np.meshgrid(*axes, indexing="ij")
        return np.stack([g.ravel() for g in grid], axis=1), 0
    per_side, tile_size = glass_tiling(float(box[0]), spacing, s["glass_tile"])
    counts = axis_counts(box, tile_size, f"glass tiles of {per_side}^3 particles")
    unit = glass.glass(3, per_side)
    pos = glass.tile(unit, 1.0, (0.0, 0.0, 0.0), tuple(float(c) for c in counts), 3)
    return pos * (box / counts), per_side  # whole tiles on each axis (y and z stretched by < 10%, default 0)


def cloud_positions(centre: np.ndarray, radius: float, spacing: float, per_side: int, s: dict) -> np.ndarray:
    """The cloud particles: a lattice or glass of the cloud's spacing, cut to the sphere."""
    if s["ic"] == "lattice":
        cells = 2 * int(math.ceil(radius / spacing))
        pos = cubic_lattice(tuple(centre - 0.5 * cells * spacing), tuple(centre + 0.5 * cells * spacing), spacing, 3)
    else:
        size = per_side * spacing
        tiles = int(math.ceil(2.0 * radius / size))
        lower = centre - 0.5 * tiles * size
        pos = glass.tile(glass.glass(3, per_side), size, tuple(lower), tuple(lower + tiles * size), 3)
    return pos[np.sum((pos - centre) ** 2, axis=1) < radius * radius]


def build(dim: int, n: int, settings: dict, parameters: Parameters) -> Setup:
    s = settings
    check_dim(NAME, dim, DIMS)
    check_settings(s)
    gamma = parameters.gamma
    radius, chi = s["radius"], s["chi"]
    rho_ambient, rho_cloud = s["rho_ambient"], chi * s["rho_ambient"]
    box = np.array([s["box_x"], s["box_y"], s["box_z"]]) * radius
    centre = np.array([0.5 * box[0], 0.5 * box[1], s["cloud_z"] * radius])

    # equal masses: the ambient spacing is chi^(1/3) times the cloud's R / n
    ambient, per_side = ambient_positions(box, chi ** (1.0 / 3.0) * radius / n, s)
    mass = rho_ambient * float(np.prod(box)) / len(ambient)
    spacing_cloud = (mass / rho_cloud) ** (1.0 / 3.0)  # from the actual mass: the cloud's mean density is chi
    ambient = ambient[np.sum((ambient - centre) ** 2, axis=1) >= radius * radius]
    cloud = cloud_positions(centre, radius, spacing_cloud, per_side, s)
    n_cloud = len(cloud)
    pos = np.concatenate([cloud, ambient])  # the cloud's particles have ids 0 .. n_cloud - 1
    pos = np.mod(pos, box)  # a cloud tile block may reach past a face when the cloud is near it
    n_total = len(pos)
    masses = np.full(n_total, mass)
    rho = np.concatenate([np.full(n_cloud, rho_cloud), np.full(len(ambient), rho_ambient)])
    entropy = host_physics(3).entropy_from_pressure(np.full(n_total, s["pressure"]), rho, gamma)
    scales = time_scales(s, gamma)
    vel = np.zeros_like(pos)
    vel[n_cloud:, 2] = scales["v_wind"]  # the wind blows along +z; the cloud starts at rest
    h0 = smoothing_length_guess(parameters.neighbour_number(3), mass, rho, 3)
    particles = Particles(pos=pos, vel=vel, mass=masses, entropy=entropy, h=h0)
    domain = Domain(dim=3, lower=(0.0, 0.0, 0.0), size=tuple(float(b) for b in box), periodic=(True, True, True))

    u_ambient = s["pressure"] / ((gamma - 1.0) * rho_ambient)
    thresholds = {"rho": s["rho_threshold"] * rho_cloud, "u": s["u_threshold"] * u_ambient}
    cloud_mass = n_cloud * mass
    initial_mass = initial_cloud_gas_mass(particles, domain, parameters, n_cloud, thresholds, centre, radius)

    def compare(data: dict, time: float) -> dict:
        return blob_metrics(data, time, n_cloud, cloud_mass, initial_mass, thresholds, scales)

    t_end = s["t_end_kh"] * scales["tau_kh"]
    info = {"n_particles": n_total, "n_cloud": n_cloud, "n_ambient": len(ambient), "mass": mass,
            "spacing_cloud": spacing_cloud, "spacing_ambient": spacing_cloud * chi ** (1.0 / 3.0),
            "n_effective": radius / spacing_cloud, "glass_tile": per_side,
            "cloud_mass": cloud_mass, "initial_cloud_gas_mass": initial_mass, "centre": centre,
            "thresholds": thresholds, **scales}
    return Setup(particles=particles, domain=domain, parameters=parameters, t_end=t_end,
                 snap_every=0.1 * scales["tau_kh"], compare=compare, info=info)


def cloud_gas(data: dict, thresholds: dict) -> np.ndarray:
    """Agertz et al. (2007): cloud material is gas with rho > 0.64 rho_cloud and T < 0.9 T_ambient."""
    return (data["rho"] > thresholds["rho"]) & (data["internal_energy"] < thresholds["u"])


def blob_metrics(data: dict, time: float, n_cloud: int, cloud_mass: float, initial_mass: float, thresholds: dict,
                 scales: dict) -> dict:
    selected = cloud_gas(data, thresholds)
    own = data["ids"] < n_cloud
    mass = data["mass"]
    surviving = float(np.sum(mass[selected]))
    cloud_vz = float(np.sum(mass[own] * data["vel"][own, 2]) / np.sum(mass[own]))
    return {
        "surviving_fraction": surviving / cloud_mass,
        "surviving_fraction_relative": surviving / initial_mass if initial_mass > 0 else float("nan"),
        "surviving_fraction_cloud_particles": float(np.sum(mass[selected & own])) / cloud_mass,
        "cloud_velocity": cloud_vz / scales["v_wind"],
        "t_over_tau_kh": time / scales["tau_kh"],
        "t_cs": scales["t_cs"], "tau_kh": scales["tau_kh"],
    }


def initial_cloud_gas_mass(particles: Particles, domain: Domain, parameters: Parameters, n_cloud: int,
                           thresholds: dict, centre: np.ndarray, radius: float) -> float:
    """Mass of Agertz's cloud gas in the initial state, from the engine's own SPH density of the cloud.

    Only cloud particles can pass the criterion at t = 0 (the ambient gas is hotter than 0.9 T_ambient
    wherever it is denser than 0.64 rho_cloud, at its entropy). A cloud particle's density involves only the
    particles within its h, which is below the ambient h, so the density pass runs (a set-up run:
    ``backends.SETUP``) on the ball of radius R + 1.5 h_ambient around the cloud (periodic nearest images), in an
    open box: the same kernel sum and h constraint as the run, on a small part of the box.
    """
    mass = float(np.mean(particles.mass))
    rho_ambient_mean = float(np.sum(particles.mass)) / float(np.prod(domain.size))
    h_ambient = smoothing_length_guess(parameters.neighbour_number(3), mass, rho_ambient_mean, 3)
    box = np.asarray(domain.size, dtype=float)
    offset = particles.pos - centre
    offset -= box * np.round(offset / box)  # nearest periodic image
    near = np.flatnonzero(np.sum(offset * offset, axis=1) < (radius + 1.5 * h_ambient) ** 2)
    near = np.concatenate([np.arange(n_cloud), near[near >= n_cloud]])  # the cloud first, in id order
    region = Particles(pos=offset[near], vel=np.zeros((len(near), 3)), mass=particles.mass[near],
                       entropy=particles.entropy[near], h=particles.h[near])
    open_box = Domain(dim=3, lower=(0.0, 0.0, 0.0), size=(0.0, 0.0, 0.0), periodic=(False, False, False))
    data = initial_state(region, open_box, parameters)
    order = np.argsort(data["ids"])
    rho, u_int = data["rho"][order][:n_cloud], data["internal_energy"][order][:n_cloud]
    passed = (rho > thresholds["rho"]) & (u_int < thresholds["u"])
    return float(np.sum(particles.mass[:n_cloud][passed]))
