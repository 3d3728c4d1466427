"""Tests of the GADGET-layout HDF5 snapshot writer/reader."""

import os

import h5py
import numpy as np
import pytest

from gpusph.io import snapshot
from gpusph.io.snapshot import read_snapshot, snapshot_name, write_snapshot

FIELDS = {  # keyword -> dataset name
    "coordinates": "Coordinates",
    "velocities": "Velocities",
    "masses": "Masses",
    "internal_energy": "InternalEnergy",
    "density": "Density",
    "smoothing_length": "SmoothingLength",
    "entropy": "Entropy",
    "pressure": "Pressure",
}


def make_data(n=50, dtype=np.float64, seed=0):
    rng = np.random.default_rng(seed)
    coords = np.zeros((n, 3), dtype=dtype)
    coords[:, :2] = rng.random((n, 2))  # a 2D run: zeros in z
    vel = np.zeros((n, 3), dtype=dtype)
    vel[:, :2] = rng.standard_normal((n, 2))
    data = dict(coordinates=coords, velocities=vel, ids=np.arange(n, dtype=np.int64) + 1)
    for key in ("masses", "internal_energy", "density", "smoothing_length", "entropy", "pressure"):
        data[key] = rng.random(n).astype(dtype) + 0.1
    return data


def write(path, data, **kw):
    kw.setdefault("time", 0.125)
    kw.setdefault("box_size", (1.0, 0.5, 0.0))
    kw.setdefault("dim", 2)
    datasets = {FIELDS.get(key, key): value for key, value in data.items() if key != "ids"}
    datasets["ParticleIDs"] = data["ids"]
    write_snapshot(path, datasets=datasets, **kw)


def test_snapshot_name():
    assert snapshot_name(0) == "snapshot_0000.hdf5"
    assert snapshot_name(42) == "snapshot_0042.hdf5"
    assert snapshot_name(12345) == "snapshot_12345.hdf5"


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_round_trip(tmp_path, dtype):
    data = make_data(dtype=dtype)
    extra = {"Acceleration": np.ones((50, 3), dtype=dtype), "Flag": np.arange(50, dtype=np.int32)}
    attrs = {"Code": "gpusph", "Kernel": "wendland_c2", "Steps": 17, "CFL": 0.3}
    params = {"gamma": 1.4, "n_neighbours": 64, "scheme": "tsph", "periodic": True}
    path = tmp_path / snapshot_name(3)
    write(path, data, extra_datasets=extra, attributes=attrs, parameters=params)

    snap = read_snapshot(path)
    for key, name in FIELDS.items():
        assert snap[name].dtype == dtype
        np.testing.assert_array_equal(snap[name], data[key])
    assert snap["ParticleIDs"].dtype == np.uint64
    np.testing.assert_array_equal(snap["ParticleIDs"], data["ids"])
    for name, arr in extra.items():
        assert snap[name].dtype == arr.dtype
        np.testing.assert_array_equal(snap[name], arr)

    hdr = snap["header"]
    for key, value in attrs.items():
        assert hdr[key] == value
    assert isinstance(hdr["Code"], str)
    with h5py.File(path, "r") as f:  # GADGET-style fixed-length strings; yt .decode()s Code
        assert f["Header"].attrs["Code"].decode("utf-8") == "gpusph"
    assert snap["parameters"] == params
    assert hdr["Time"] == 0.125
    assert hdr["Dimension"] == 2
    assert hdr["Flag_DoublePrecision"] == (1 if dtype == np.float64 else 0)
    np.testing.assert_array_equal(hdr["BoxSizeVector"], [1.0, 0.5, 0.0])
    assert hdr["BoxSize"] == 1.0


def test_header_types_and_shapes(tmp_path):
    n = 20
    path = tmp_path / "s.hdf5"
    write(path, make_data(n))
    with h5py.File(path, "r") as f:
        hdr = f["Header"].attrs
        expected_arrays = {
            "NumPart_ThisFile": np.uint32,
            "NumPart_Total": np.uint64,
            "NumPart_Total_HighWord": np.uint32,
            "MassTable": np.float64,
        }
        for key, dtype in expected_arrays.items():
            assert hdr[key].shape == (6,) and hdr[key].dtype == dtype, key
        assert list(hdr["NumPart_ThisFile"]) == [n, 0, 0, 0, 0, 0]
        assert list(hdr["NumPart_Total"]) == [n, 0, 0, 0, 0, 0]
        assert not hdr["NumPart_Total_HighWord"].any()
        assert not hdr["MassTable"].any()

        for key in ("Time", "Redshift", "BoxSize", "Omega0", "OmegaLambda", "HubbleParam"):
            assert np.shape(hdr[key]) == () and hdr[key].dtype == np.float64, key
        assert hdr["Redshift"] == 0.0 and hdr["Omega0"] == 0.0
        assert hdr["OmegaLambda"] == 0.0 and hdr["HubbleParam"] == 1.0
        assert hdr["BoxSizeVector"].shape == (3,) and hdr["BoxSizeVector"].dtype == np.float64

        ints = ["NumFilesPerSnapshot", "Dimension", "Flag_Sfr", "Flag_Cooling", "Flag_StellarAge",
                "Flag_Metals", "Flag_Feedback", "Flag_DoublePrecision", "Flag_IC_Info"]
        for key in ints:
            assert np.shape(hdr[key]) == () and np.issubdtype(hdr[key].dtype, np.integer), key
        assert hdr["NumFilesPerSnapshot"] == 1
        for key in ("Flag_Sfr", "Flag_Cooling", "Flag_StellarAge", "Flag_Metals",
                    "Flag_Feedback", "Flag_IC_Info"):
            assert hdr[key] == 0, key

        part = f["PartType0"]
        assert part["Coordinates"].shape == (n, 3) and part["Velocities"].shape == (n, 3)
        for name in ("ParticleIDs", "Masses", "InternalEnergy", "Density",
                     "SmoothingLength", "Entropy", "Pressure"):
            assert part[name].shape == (n,), name
        convention = part["SmoothingLength"].attrs["convention"]
        assert convention.decode("utf-8") == snapshot.SMOOTHING_LENGTH_CONVENTION
        assert "Parameters" not in f  # only written when parameters are given
    assert read_snapshot(path)["parameters"] == {}


def test_bad_shapes_rejected_without_files(tmp_path):
    data = make_data(10)
    data["density"] = data["density"][:5]
    with pytest.raises(ValueError):
        write(tmp_path / "s.hdf5", data)
    data = make_data(10)
    data["coordinates"] = data["coordinates"][:, :2]
    with pytest.raises(ValueError):
        write(tmp_path / "s.hdf5", data)
    with pytest.raises(ValueError):
        write(tmp_path / "s.hdf5", make_data(10), attributes={"Time": 3.0})
    with pytest.raises(ValueError):  # yt would let it override Header/BoxSize
        write(tmp_path / "s.hdf5", make_data(10), parameters={"BoxSize": 3.0})
    with pytest.raises(TypeError):
        write(tmp_path / "s.hdf5", make_data(10), parameters={"list": [1, 2]})
    assert os.listdir(tmp_path) == []


def _fail_on_nth_dataset(monkeypatch, nth):
    """Make h5py raise after ``nth - 1`` datasets have been written."""
    original = h5py.Group.create_dataset
    calls = {"n": 0}

    def failing(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] >= nth:
            raise OSError("simulated disk failure")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(h5py.Group, "create_dataset", failing)
    return calls


def test_failed_write_leaves_nothing(tmp_path, monkeypatch):
    calls = _fail_on_nth_dataset(monkeypatch, 4)
    path = tmp_path / snapshot_name(0)
    with pytest.raises(OSError, match="simulated"):
        write(path, make_data())
    assert calls["n"] == 4  # it really failed halfway through
    assert os.listdir(tmp_path) == []


def test_failed_rename_leaves_nothing(tmp_path, monkeypatch):
    def failing_replace(src, dst):
        assert os.path.dirname(os.path.abspath(src)) == str(tmp_path)  # temp in same directory
        raise OSError("simulated rename failure")

    monkeypatch.setattr(snapshot.os, "replace", failing_replace)
    with pytest.raises(OSError, match="simulated"):
        write(tmp_path / "s.hdf5", make_data())
    assert os.listdir(tmp_path) == []


def test_failed_rewrite_keeps_existing_snapshot(tmp_path, monkeypatch):
    path = tmp_path / snapshot_name(1)
    old = make_data(seed=1)
    write(path, old, time=1.0)
    before = path.read_bytes()

    _fail_on_nth_dataset(monkeypatch, 2)
    with pytest.raises(OSError, match="simulated"):
        write(path, make_data(seed=2), time=2.0)
    monkeypatch.undo()

    assert os.listdir(tmp_path) == [path.name]
    assert path.read_bytes() == before
    snap = read_snapshot(path)
    assert snap["header"]["Time"] == 1.0
    np.testing.assert_array_equal(snap["Density"], old["density"])


def test_interrupt_cleans_up(tmp_path, monkeypatch):
    """Even KeyboardInterrupt mid-write removes the temporary."""
    original = h5py.Group.create_dataset

    def interrupted(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(h5py.Group, "create_dataset", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write(tmp_path / "s.hdf5", make_data())
    monkeypatch.setattr(h5py.Group, "create_dataset", original)
    assert os.listdir(tmp_path) == []


def test_the_python_api_takes_short_boxes_and_writes_snapshots(tmp_path):
    """A 1D box given by its one axis; ``Simulation.write_snapshot`` writes what ``gpusph run`` would."""
    from gpusph.grid import Domain
    from gpusph.io.snapshot import read_snapshot
    from gpusph.simulation import Particles, Simulation

    domain = Domain(1, (0.0,), (1.0,), (True,))
    assert domain.lower == (0.0, 0.0, 0.0) and domain.size == (1.0, 0.0, 0.0)
    assert domain.periodic == (True, False, False)
    with pytest.raises(ValueError, match="lower needs 2 to 3 entries"):
        Domain(2, (0.0,), (1.0, 1.0), (True, True))
    n = 64
    pos = np.zeros((n, 3))
    pos[:, 0] = (np.arange(n) + 0.5) / n
    particles = Particles(pos=pos, vel=np.zeros((n, 3)), mass=np.full(n, 1.0 / n), entropy=np.ones(n),
                          h=np.full(n, 2.0 / n))
    sim = Simulation(particles, domain, backend="warp", precision="f64")
    path = sim.write_snapshot(str(tmp_path / "state.hdf5"), {"Note": "api"})
    snap = read_snapshot(path)
    assert len(snap["Coordinates"]) == n and np.allclose(snap["Density"], 1.0, rtol=1e-6)
