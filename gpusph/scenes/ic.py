"""Your own initial conditions: a GADGET- or SWIFT-style HDF5 file (``gpusph run --ic FILE.hdf5``).

The file's gas, group ``PartType0``: ``Coordinates`` (N x 3, or N x dim), ``Velocities``, ``Masses`` (or the
header's ``MassTable[0]``), ``InternalEnergy`` (the specific internal energy u), optionally ``ParticleIDs`` and
``SmoothingLength`` (the initial guess of h, which the density pass iterates to the neighbour-number
constraint whatever its convention; without it h starts from the mean spacing). Group ``Header``:
``BoxSize`` (a number, or one per axis for a non-cubic box) and optionally ``Dimension`` (SWIFT's; 3 when
absent). As in GADGET and SWIFT, coordinates lie in [0, BoxSize) (periodic ones are wrapped into it) and the
box is periodic unless ``--set periodic=false`` (then the grid spans the particles, and ``BoxSize`` may be 0).
Units are the file's own (code units): gpusph does not convert them.

Other particle types (dark matter, stars) are refused: gpusph simulates gas, with its own self-gravity where
``--set gravity=true``. The file has no end time: ``--t-end`` is needed (snapshots every tenth of it unless
``--snap-every``). u is turned into the formulation's thermal variable with each particle's SPH density of
the first density pass, as GADGET-2 turns u into A.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ..errors import UserError
from ..grid import Domain
from ..simulation import Parameters, Particles
from .base import Setup
from .common import smoothing_length_guess

NAME = "ic"
DESCRIPTION = ("initial conditions from a GADGET/SWIFT-style HDF5 file (--ic FILE.hdf5; gas in PartType0, "
               "BoxSize in the header; periodic unless --set periodic=false; needs --t-end)")
RESOLUTION_HELP = "unused (the file's particles)"
DIMS = (3, 2, 1)
DEFAULT_N = {3: 1, 2: 1, 1: 1}
SETTINGS = {"file": "", "periodic": True}
DEFAULT_PARAMETERS = {}


def _dataset(group, name: str, path: str, n: int | None = None) -> np.ndarray:
    if name not in group:
        raise UserError(f"{path}: PartType0/{name} is missing")
    values = np.asarray(group[name][()], dtype=np.float64 if name != "ParticleIDs" else np.int64)
    if n is not None and len(values) != n:
        raise UserError(f"{path}: PartType0/{name} has {len(values)} entries for {n} particles")
    return values


def _vectors(group, name: str, path: str, n: int, dim: int) -> np.ndarray:
    values = _dataset(group, name, path, n)
    if values.ndim != 2 or values.shape[1] not in (dim, 3):
        raise UserError(f"{path}: PartType0/{name} must be N x 3 or N x {dim} (got shape {values.shape})")
    out = np.zeros((n, 3))
    out[:, :values.shape[1]] = values
    if np.any(out[:, dim:] != 0):
        raise UserError(f"{path}: a {dim}D run needs PartType0/{name} = 0 beyond axis {dim - 1}")
    return out


def _declared_dimension(f) -> int:
    """The dimension an open IC file declares: SWIFT's Header/Dimension, 3 without it."""
    return int(np.asarray(f["Header"].attrs.get("Dimension", 3)).ravel()[0]) if "Header" in f else 3


def file_dimension(path: str) -> int:
    """The dimension an IC file declares, 3 where it says none or is unreadable (``read_ic`` then says why)."""
    import h5py

    try:
        with h5py.File(path, "r") as f:
            return _declared_dimension(f)
    except (OSError, ValueError, TypeError):
        return 3


def read_ic(path: str, dim: int) -> dict:
    """The gas of an IC file as arrays (float64, 3-vectors) and its header's box and dimension, checked."""
    import h5py

    if not os.path.isfile(path):
        raise UserError(f"--ic {path}: no such file")
    try:
        handle = h5py.File(path, "r")
    except OSError as error:
        raise UserError(f"--ic {path}: not an HDF5 file ({error})") from None
    with handle as f:
        if "PartType0" not in f:
            raise UserError(f"{path}: no gas (group PartType0)")
        others = [name for name in f if name.startswith("PartType") and name != "PartType0" and len(f[name])]
        if others:
            raise UserError(f"{path}: holds {', '.join(sorted(others))}: gpusph simulates gas (PartType0) only")
        header = dict(f["Header"].attrs) if "Header" in f else {}
        file_dim = _declared_dimension(f)
        if file_dim != dim:
            raise UserError(f"{path} is {file_dim}D (Header/Dimension): run it with --dim {file_dim}")
        gas = f["PartType0"]
        n = len(_dataset(gas, "Coordinates", path))
        if n == 0:
            raise UserError(f"{path}: PartType0 holds no particles")
        data = {"pos": _vectors(gas, "Coordinates", path, n, dim), "vel": _vectors(gas, "Velocities", path, n, dim),
                "u": _dataset(gas, "InternalEnergy", path, n)}
        if "Masses" in gas:
            data["mass"] = _dataset(gas, "Masses", path, n)
        else:
            table = np.asarray(header.get("MassTable", [0.0]), dtype=np.float64).ravel()
            if not (len(table) and table[0] > 0):
                raise UserError(f"{path}: no PartType0/Masses and no positive Header/MassTable[0]")
            data["mass"] = np.full(n, float(table[0]))
        data["ids"] = _dataset(gas, "ParticleIDs", path, n) if "ParticleIDs" in gas else np.arange(n)
        if len(np.unique(data["ids"])) != n:
            raise UserError(f"{path}: PartType0/ParticleIDs are not unique")
        data["h"] = _dataset(gas, "SmoothingLength", path, n) if "SmoothingLength" in gas else None
        if "BoxSize" not in header:
            raise UserError(f"{path}: Header/BoxSize is missing")
        box = np.asarray(header["BoxSize"], dtype=np.float64).ravel()
        if len(box) not in (1, dim, 3):
            raise UserError(f"{path}: Header/BoxSize has {len(box)} entries (1, {dim} or 3)")
        data["box"] = np.resize(box, 3)[:3] if len(box) > 1 else np.full(3, box[0])
    return data


def build(dim: int, n: int, settings: dict, parameters: Parameters) -> Setup:
    path = settings["file"]
    if not path:
        raise UserError("ic: name the file: gpusph run --ic FILE.hdf5 (or --set file=FILE.hdf5)")
    data = read_ic(path, dim)
    periodic = bool(settings["periodic"])
    box = data["box"]
    pos = data["pos"]
    if periodic:
        if not np.all(box[:dim] > 0) or not np.all(np.isfinite(box[:dim])):
            raise UserError(f"{path}: a periodic box needs a positive Header/BoxSize (got {box[:dim]}); "
                            "--set periodic=false for an open one")
        if not np.all(np.isfinite(pos)):
            raise UserError(f"{path}: non-finite PartType0/Coordinates")
        pos[:, :dim] = np.mod(pos[:, :dim], box[:dim])  # GADGET's [0, BoxSize); np.mod can round up to the edge
        pos[:, :dim] = np.where(pos[:, :dim] >= box[:dim], 0.0, pos[:, :dim])
        domain = Domain(dim, (0.0,) * dim, tuple(box[:dim]), (True,) * dim)
        volume = float(np.prod(box[:dim]))
    else:
        domain = Domain(dim, (0.0,) * dim, (0.0,) * dim, (False,) * dim)
        extent = np.ptp(pos[:, :dim], axis=0) if len(pos) > 1 else np.ones(dim)
        volume = float(np.prod(np.where(extent > 0, extent, 1.0)))
    mass, u = data["mass"], data["u"]
    if np.any(~np.isfinite(u)) or np.any(u < 0):
        raise UserError(f"{path}: PartType0/InternalEnergy must be finite and >= 0")
    rho_mean = float(np.sum(mass)) / volume
    h = data["h"]
    if h is None or not np.all(h > 0):
        h = np.full(len(mass), smoothing_length_guess(parameters.neighbour_number(dim), float(np.mean(mass)),
                                                      rho_mean, dim))
    gamma = parameters.gamma
    entropy = (gamma - 1.0) * u / rho_mean ** (gamma - 1.0)  # serves the first density pass only (u is kept)
    particles = Particles(pos=pos, vel=data["vel"], mass=mass, entropy=entropy, h=h, ids=data["ids"],
                          internal_energy=u)
    return Setup(particles=particles, domain=domain, parameters=parameters, t_end=math.nan, snap_every=math.nan,
                 info={"file": os.path.abspath(path), "n_particles": len(mass)})
