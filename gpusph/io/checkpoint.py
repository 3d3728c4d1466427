"""Checkpoints: a run's whole state between two steps in one HDF5 file, from which ``--resume`` continues to the
bit as the uninterrupted run would (same backend, device and precision).

``/Arrays`` holds every device array as it is (the run's precision, the particles in their current cell order,
the grid's cells, the parameter rows); the root attribute ``Host`` the host side (``Simulation.HOST_STATE``,
the last and first diagnostics, the grid's plan) as JSON, whose floats are Python's shortest round-trip form, so
they come back to the bit; ``Run`` the run record it belongs to (scene, settings, backend, precision, the
snapshots written). The file is written whole in memory and moved into place (``atomic_path``): a kill at any
instant leaves the previous checkpoint as it was.
"""

from __future__ import annotations

import io
import json
import os

import h5py
import numpy as np

from ..errors import UserError
from .diagnostics import atomic_path

CHECKPOINT_NAME = "checkpoint.hdf5"


def _jsonable(value):
    if isinstance(value, np.ndarray):
        return {"__array__": value.tolist(), "dtype": str(value.dtype)}
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


def _from_json(value):
    if isinstance(value, dict):
        if "__array__" in value:
            return np.array(value["__array__"], dtype=value["dtype"])
        return {k: _from_json(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_from_json(v) for v in value]
    return value


def write_checkpoint(directory: str, arrays: dict, host: dict, run: dict) -> str:
    path = os.path.join(directory, CHECKPOINT_NAME)
    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as f:
        group = f.create_group("Arrays")
        for name, values in arrays.items():
            group.create_dataset(name, data=values)
        f.attrs["Host"] = json.dumps(_jsonable(host))
        f.attrs["Run"] = json.dumps(_jsonable(run))
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as out:
            out.write(buffer.getvalue())
    return path


def read_checkpoint(directory: str) -> tuple[dict, dict, dict]:
    """(arrays, host state, run record) of the checkpoint in ``directory``."""
    path = os.path.join(directory, CHECKPOINT_NAME)
    if not os.path.exists(path):
        raise UserError(f"--resume {directory}: no {CHECKPOINT_NAME} there (a run writes one at every snapshot "
                        "and when it is stopped)")
    try:
        with h5py.File(path, "r") as f:
            arrays = {name: f["Arrays"][name][()] for name in f["Arrays"]}
            host = _from_json(json.loads(f.attrs["Host"]))
            run = _from_json(json.loads(f.attrs["Run"]))
    except (OSError, KeyError, ValueError) as error:
        raise UserError(f"--resume {directory}: {CHECKPOINT_NAME} cannot be read ({error})") from None
    return arrays, host, run
