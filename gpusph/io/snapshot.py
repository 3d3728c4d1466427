"""HDF5 particle snapshots in the GADGET-2/GADGET-4 layout.

The layout (``/Header`` attributes + ``/PartType0`` datasets) is what yt's
Gadget HDF5 frontend recognises, so snapshots can be opened with
``yt.load``.  Only gas particles (type 0) are written; masses are stored
per particle, hence ``MassTable`` is all zeros.

GADGET only knows a scalar ``BoxSize``; our boxes may be non-cubic, so the
scalar is the largest edge (the cube yt assumes then encloses the box) and
the true edges are written to the extra attribute ``BoxSizeVector``.

Every snapshot also carries SWIFT's unit metadata: a ``/Units`` group (the code's unit of mass, length, time,
current and temperature in cgs) and, on each dataset, the exponents of those units (``U_M exponent``, ...)
and its conversion factor, so readers that take units from the file (swiftsimio) give every quantity its
dimension. The ``swift`` convention (``write_snapshot(..., convention="swift")``) writes the header as SWIFT
does, which swiftsimio needs and GADGET readers (yt's GADGET frontend) refuse: ``BoxSize`` per axis, ``Time``,
``Redshift``, ``Scale-factor`` and ``Dimension`` as one-element arrays, and SWIFT's dataset names (Densities,
SmoothingLengths, InternalEnergies, Pressures, Entropies) as links to GADGET's.

String attributes are stored as fixed-length byte strings, as GADGET does
(yt calls ``.decode()`` on ``Header/Code``); ``read_snapshot`` decodes them
back to ``str``.  yt merges the ``/Parameters`` attributes into the header
dict, so parameter names may not shadow Header attributes.

Writes are atomic: the file is written to a hidden temporary in the target
directory and moved into place with ``os.replace`` (``io.diagnostics.atomic_path``), so a reader never sees
a half-written snapshot and a failed rewrite leaves the old file intact.
"""

import io
import os
import re

import h5py
import numpy as np

from .diagnostics import atomic_path

__all__ = ["write_snapshot", "read_snapshot", "snapshot_name", "yt_load"]

SMOOTHING_LENGTH_CONVENTION = (
    "kernel support radius h: W(r, h) = 0 for r >= h (GADGET/yt convention)"
)

# the datasets every gas snapshot holds, with their rank: (N, 3) or (N,)
STANDARD_DATASETS = {"Coordinates": 2, "Velocities": 2, "Masses": 1, "InternalEnergy": 1, "Density": 1,
                     "SmoothingLength": 1, "Entropy": 1, "Pressure": 1}
CONVENTIONS = ("gadget", "swift")
# SWIFT's names for the GADGET datasets whose names differ (the swift convention links them)
SWIFT_NAMES = {"Density": "Densities", "SmoothingLength": "SmoothingLengths", "InternalEnergy": "InternalEnergies",
               "Pressure": "Pressures", "Entropy": "Entropies"}
# SWIFT's /Units: the code units in cgs (gpusph's code units are written as they are: 1)
UNIT_NAMES = ("Unit mass in cgs (U_M)", "Unit length in cgs (U_L)", "Unit time in cgs (U_t)",
              "Unit current in cgs (U_I)", "Unit temperature in cgs (U_T)")
# the header attributes SWIFT stores as one-element arrays
SWIFT_ARRAYS = ("Time", "Redshift", "Scale-factor", "Dimension")


def unit_exponents(name: str, dim: int, gamma: float):
    """The exponents of mass, length and time of dataset ``name`` in a ``dim``-dimensional run (a density is a
    mass per length^dim); None for a dataset of no known dimension. Entropy A = P / rho^gamma."""
    pressure = (1.0, 2.0 - dim, -2.0)
    table = {"Coordinates": (0.0, 1.0, 0.0), "SmoothingLength": (0.0, 1.0, 0.0), "Velocities": (0.0, 1.0, -1.0),
             "Masses": (1.0, 0.0, 0.0), "Density": (1.0, -float(dim), 0.0), "InternalEnergy": (0.0, 2.0, -2.0),
             "Pressure": pressure, "Entropy": (1.0 - gamma, 2.0 - dim + dim * gamma, -2.0),
             "Acceleration": (0.0, 1.0, -2.0), "Potential": (0.0, 2.0, -2.0), "ParticleIDs": (0.0, 0.0, 0.0),
             "ViscosityParameters": (0.0, 0.0, 0.0), "DiffusionParameters": (0.0, 0.0, 0.0)}
    return table.get(name)


def _unit_attributes(exponents) -> dict:
    """SWIFT's per-dataset unit attributes for (mass, length, time) exponents, in code units of 1 cgs."""
    mass, length, time = exponents
    one = np.array([1.0])
    return {"U_M exponent": np.array([mass]), "U_L exponent": np.array([length]), "U_t exponent": np.array([time]),
            "U_I exponent": np.array([0.0]), "U_T exponent": np.array([0.0]), "h-scale exponent": np.array([0.0]),
            "a-scale exponent": np.array([0.0]),
            "Conversion factor to CGS (not including cosmological corrections)": one,
            "Conversion factor to physical CGS (including cosmological corrections)": one}


def snapshot_name(index):
    """File name of snapshot number ``index``: ``snapshot_%04d.hdf5``."""
    return "snapshot_%04d.hdf5" % index


def multi_file_name(index, part):
    """File ``part`` of a multi-file snapshot number ``index``, as GADGET names them: ``snapshot_%04d.%d.hdf5``
    (yt loads the set from part 0)."""
    return "snapshot_%04d.%d.hdf5" % (index, part)


SNAPSHOT_NAME = re.compile(r"snapshot_\d{4,}(\.\d+)?\.hdf5")  # every name snapshot_name and multi_file_name give


def _float_array(name, value, ndim, n):
    """Per-particle float array; float32/float64 are kept, anything else -> float64."""
    arr = np.asarray(value)
    if arr.dtype not in (np.float32, np.float64):
        arr = arr.astype(np.float64)
    expected = (n, 3) if ndim == 2 else (n,)
    if arr.shape != expected:
        raise ValueError(f"{name} must have shape {expected}, got {arr.shape}")
    return arr


def _ids_array(ids, n):
    arr = np.asarray(ids)
    if arr.shape != (n,):
        raise ValueError(f"ids must have shape ({n},), got {arr.shape}")
    if not np.issubdtype(arr.dtype, np.integer):
        raise TypeError("ids must be integers")
    if arr.size and arr.min() < 0:
        raise ValueError("ids must be non-negative")
    return arr.astype(np.uint64)


def _header(time, box_size, dim, n, double, files=None):
    box = np.asarray(box_size, dtype=np.float64)
    if box.shape != (3,):
        raise ValueError(f"box_size must have 3 entries, got shape {box.shape}")
    if int(dim) not in (1, 2, 3):
        raise ValueError(f"dim must be 1, 2 or 3, got {dim}")
    npart = np.zeros(6, dtype=np.uint64)
    npart[0] = n
    count, total = files or (1, n)
    npart_total = np.zeros(6, dtype=np.uint64)
    npart_total[0] = total
    zero = np.int32(0)
    return {
        "NumPart_ThisFile": npart.astype(np.uint32),
        "NumPart_Total": npart_total,
        "NumPart_Total_HighWord": np.zeros(6, dtype=np.uint32),
        "MassTable": np.zeros(6, dtype=np.float64),
        "Time": np.float64(time),
        "Redshift": np.float64(0.0),
        "BoxSize": np.float64(box.max()),
        "BoxSizeVector": box,
        "NumFilesPerSnapshot": np.int32(count),
        "Dimension": np.int32(dim),
        "Flag_Sfr": zero,
        "Flag_Cooling": zero,
        "Flag_StellarAge": zero,
        "Flag_Metals": zero,
        "Flag_Feedback": zero,
        "Flag_DoublePrecision": np.int32(1 if double else 0),
        "Flag_IC_Info": zero,
        "Omega0": np.float64(0.0),
        "OmegaLambda": np.float64(0.0),
        "HubbleParam": np.float64(1.0),
    }


def _attr(value):
    """Value as stored in HDF5: str -> fixed-length UTF-8 bytes, rest unchanged."""
    return np.bytes_(value.encode("utf-8")) if isinstance(value, str) else value


def _check_parameter(key, value, header):
    if key in header or key in ("NumFiles", "Massarr"):  # yt merges Parameters into Header
        raise ValueError(f"parameter {key!r} would shadow a Header attribute in yt")
    if not isinstance(value, (str, bool, int, float, np.bool_, np.integer, np.floating)):
        raise TypeError(f"parameter {key!r} must be str/int/float/bool, got {type(value).__name__}")


def write_snapshot(path, *, time, box_size, dim, datasets, extra_datasets=None, attributes=None, parameters=None,
                   gamma=5.0 / 3.0, convention="gadget", files=None):
    """Write one gas-particle snapshot atomically to ``path``.

    ``datasets`` maps GADGET dataset names to arrays: every name of ``STANDARD_DATASETS`` (Coordinates and
    Velocities (N, 3), zeros in unused dimensions; the others (N,)) and ``ParticleIDs``. Float arrays keep
    their float32/float64 dtype; ids are stored as uint64. ``extra_datasets`` (name -> (N, ...) array) go to
    ``/PartType0`` as well, ``attributes`` are extra ``/Header`` attributes and ``parameters`` become
    attributes of a ``/Parameters`` group (values str/int/float/bool). ``gamma`` gives the entropy's units;
    ``convention`` is gadget (the default) or swift (the header as SWIFT writes it: see the module's text).
    ``files`` = (files of the snapshot, particles in all of them): this file is one of GADGET's multi-file
    snapshot (``multi_file_name``), which the readers (yt) take as one dataset.
    """
    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be one of {CONVENTIONS}, got {convention!r}")
    # Validate everything before touching the file system.
    missing = [name for name in (*STANDARD_DATASETS, "ParticleIDs") if name not in datasets]
    unknown = [name for name in datasets if name not in STANDARD_DATASETS and name != "ParticleIDs"]
    if missing or unknown:
        raise ValueError(f"snapshot datasets: missing {missing}, unknown {unknown}")
    coordinates = np.asarray(datasets["Coordinates"])
    if coordinates.ndim != 2:
        raise ValueError(f"Coordinates must have shape (N, 3), got {coordinates.shape}")
    n = coordinates.shape[0]
    written = {name: _float_array(name, datasets[name], ndim, n) for name, ndim in STANDARD_DATASETS.items()}
    written["ParticleIDs"] = _ids_array(datasets["ParticleIDs"], n)
    for name, value in (extra_datasets or {}).items():
        if name in written or name in ("header", "parameters"):
            raise ValueError(f"extra dataset name {name!r} is reserved")
        arr = np.asarray(value)
        if arr.ndim == 0 or arr.shape[0] != n:
            raise ValueError(f"extra dataset {name!r} must have length {n} along axis 0")
        written[name] = arr

    header = _header(time, box_size, dim, n, written["Coordinates"].dtype == np.float64, files)
    if convention == "swift":
        header["BoxSize"] = np.asarray(box_size, dtype=np.float64)
        header["Scale-factor"] = np.float64(1.0)
        for key in SWIFT_ARRAYS:
            header[key] = np.array([header[key]])
    for key, value in (attributes or {}).items():
        if key in header:
            raise ValueError(f"attribute {key!r} clashes with a standard Header attribute")
        if value is None:
            raise TypeError(f"attribute {key!r} is None")
        header[key] = value
    parameters = dict(parameters or {})
    for key, value in parameters.items():
        _check_parameter(key, value, header)

    path = os.fspath(path)
    # the file is made in memory and its bytes written by us: a full disk is then an OSError here, not a
    # failure inside HDF5's close (which h5py 3.16 / HDF5 2.0 turn into a crash)
    image = io.BytesIO()
    with h5py.File(image, "w") as f:
        hdr = f.create_group("Header")
        for key, value in header.items():
            hdr.attrs[key] = _attr(value)
        if parameters:
            par = f.create_group("Parameters")
            for key, value in parameters.items():
                par.attrs[key] = _attr(value)
        units = f.create_group("Units")
        for key in UNIT_NAMES:
            units.attrs[key] = np.array([1.0])
        part = f.create_group("PartType0")
        for key, arr in written.items():
            dataset = part.create_dataset(key, data=arr)
            exponents = unit_exponents(key, int(dim), gamma)
            if exponents is not None:
                for name, value in _unit_attributes(exponents).items():
                    dataset.attrs[name] = value
        part["SmoothingLength"].attrs["convention"] = _attr(SMOOTHING_LENGTH_CONVENTION)
        if convention == "swift":
            for gadget, swift in SWIFT_NAMES.items():
                part[swift] = h5py.SoftLink(f"/PartType0/{gadget}")
    with atomic_path(path) as tmp, open(tmp, "wb") as handle:
        handle.write(image.getbuffer())


def _attr_value(value, key=None):
    """h5py attribute -> python/numpy value (byte strings are decoded to str, SWIFT's one-element header
    arrays to their value)."""
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if key in SWIFT_ARRAYS and np.ndim(value) == 1 and len(value) == 1:
        return value[0]
    return value


def read_snapshot(path):
    """Read a snapshot written by ``write_snapshot`` (or any GADGET HDF5 gas file).

    Returns a dict with ``header`` (Header attributes), ``parameters``
    (``/Parameters`` attributes, empty if absent) and one numpy array per
    ``/PartType0`` dataset, keyed by dataset name. ``Coordinates`` are in the
    run's own frame: the file's (periodic axes in [0, BoxSize), as GADGET
    writes them) plus ``Header/BoxOrigin``.
    """
    with h5py.File(os.fspath(path), "r") as f:
        out = {
            "header": {k: _attr_value(v, k) for k, v in f["Header"].attrs.items()},
            "parameters": ({k: _attr_value(v) for k, v in f["Parameters"].attrs.items()}
                           if "Parameters" in f else {}),
        }
        part = f["PartType0"]
        for key in part:
            if not isinstance(part.get(key, getlink=True), h5py.SoftLink):  # SWIFT's names for GADGET's datasets
                out[key] = part[key][()]
    origin = out["header"].get("BoxOrigin")
    if origin is not None and "Coordinates" in out and np.any(np.asarray(origin) != 0):
        out["Coordinates"] = out["Coordinates"] + np.asarray(origin, dtype=out["Coordinates"].dtype)
    return out


def yt_load(path, **kwargs):
    """The snapshot in yt (its GADGET HDF5 frontend) with the run's box and units: the bounding box of
    ``Header/BoxSizeVector`` on periodic axes (GADGET's one ``BoxSize`` is the largest edge: a non-cubic box
    would sit in a corner of that cube) and the particles' extent on open ones, periodic again where every axis
    is (yt turns periodicity off when given a box), and the code units as they are (yt's default assumes kpc,
    1e10 solar masses and km/s). yt computes its ``temperature`` with gamma = 5/3 whatever the run's
    (``/Parameters/Gamma``). ``kwargs`` go to ``yt.load``."""
    import yt

    with h5py.File(os.fspath(path), "r") as f:
        header = dict(f["Header"].attrs)
        box = np.asarray(header.get("BoxSizeVector", [header["BoxSize"]] * 3), dtype=np.float64)
        periodic = np.asarray(header.get("Periodic", [1, 1, 1]), dtype=bool)
        dim = int(header.get("Dimension", 3))
        boxed = [axis < dim and periodic[axis] and box[axis] > 0 for axis in range(3)]
        # the particles' extent is needed only on open axes (and those beyond the run's dimension)
        coordinates = None if all(boxed) else f["PartType0"]["Coordinates"][()]
    bounds = []
    for axis in range(3):
        if boxed[axis]:
            bounds.append([0.0, float(box[axis])])
        else:  # an open axis (or one beyond the run's dimension): the particles' extent, padded
            lo, hi = float(coordinates[:, axis].min()), float(coordinates[:, axis].max())
            pad = max(1e-3 * (hi - lo), 1e-6 * max(abs(lo), abs(hi), 1.0))
            bounds.append([lo - pad, hi + pad])
    kwargs.setdefault("unit_base", {"length": (1.0, "cm"), "mass": (1.0, "g"), "velocity": (1.0, "cm/s")})
    ds = yt.load(os.fspath(path), bounding_box=bounds, **kwargs)
    if dim == 3 and np.all(periodic):
        ds.force_periodicity()
    return ds
