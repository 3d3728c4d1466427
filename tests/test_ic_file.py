"""Initial conditions from a GADGET/SWIFT-style HDF5 file (``gpusph run --ic FILE.hdf5``): a scene written out
as such a file runs as the scene itself; the command line takes the file's dimension, stops and resumes it to
the bit; a malformed file is one line and exit 2."""

import subprocess
import sys

import h5py
import numpy as np
import pytest

from gpusph.run import build_scene, run_scene
from gpusph.simulation import Simulation

from test_checkpoint import assert_same_run


def gpusph(*args):
    return subprocess.run([sys.executable, "-m", "gpusph", *args], capture_output=True, text=True)


def write_ic(path, data, box, dim, **extra):
    """A GADGET-style IC file of particle data (``Simulation.particles()``) in [0, box)."""
    with h5py.File(path, "w") as f:
        header = f.create_group("Header")
        header.attrs.update({"BoxSize": box, "Dimension": dim, "NumPart_Total": [len(data["pos"]), 0, 0, 0, 0, 0]})
        gas = f.create_group("PartType0")
        for name, key in (("Coordinates", "pos"), ("Velocities", "vel"), ("Masses", "mass"),
                          ("InternalEnergy", "internal_energy"), ("SmoothingLength", "h"), ("ParticleIDs", "ids")):
            if key in data:
                gas[name] = data[key]
        for name, values in extra.items():
            gas[name] = values


def scene_state(scene, dim, n):
    """The scene's particles after the first density pass (u, h), shifted into [0, box)."""
    setup = build_scene(scene, dim, n, [])[0]
    sim = Simulation(setup.particles, setup.domain, setup.parameters, backend="warp", device="cpu", precision="f64")
    data = sim.particles()
    data["pos"] = data["pos"] - np.array(setup.domain.lower)
    return data, setup


def test_a_scene_written_as_an_ic_file_runs_as_the_scene(tmp_path):
    """Sod 1D written as an IC file (positions shifted into [0, BoxSize), u and h of the scene's first density
    pass) ends where the scene ends: the same steps, the densities and velocities to the h iteration's tolerance."""
    data, setup = scene_state("sod", 1, 320)
    path = tmp_path / "sod.hdf5"
    write_ic(path, data, setup.domain.size[0], 1)
    times = dict(t_end=0.05, snap_every=0.01, backend="warp", precision="f64", progress=False)
    scene = run_scene("sod", 1, 320, **times)
    from_file = run_scene("ic", 1, settings=[f"file={path}", "gamma=1.4"], **times)
    assert from_file.summary["steps"] == scene.summary["steps"]
    a, b = scene.particles, from_file.particles
    ra, rb = np.argsort(a["ids"]), np.argsort(b["ids"])
    for name in ("rho", "vel", "internal_energy"):
        scale = np.max(np.abs(a[name]))
        assert np.max(np.abs(a[name][ra] - b[name][rb])) < 1e-4 * scale, name
    # the scene moved its gas: a file read wrongly (masses, u, positions) would not follow it
    assert np.max(np.abs(a["vel"])) > 0.5


def test_the_command_line_runs_stops_and_resumes_an_ic_file(tmp_path):
    """``gpusph run --ic`` takes the file's dimension (2D here), and a run stopped with --max-steps and resumed
    ends to the bit where the uninterrupted one ends."""
    data, setup = scene_state("sedov", 2, 32)
    path = tmp_path / "blast.hdf5"
    write_ic(path, data, np.array(setup.domain.size[:2]), 2)
    args = ["--t-end", "0.004", "--backend", "warp", "--precision", "f64", "--set", "gamma=1.6666666666666667",
            "--set", "time_steps=individual", "--quiet"]
    whole, parts = tmp_path / "whole", tmp_path / "parts"
    done = gpusph("run", "--ic", str(path), *args, "--out", str(whole))
    assert done.returncode == 0, done.stderr
    first = gpusph("run", "--ic", str(path), *args, "--out", str(parts), "--max-steps", "6")
    assert first.returncode == 0, first.stderr
    resumed = gpusph("run", "ic", "--resume", str(parts), "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert_same_run(whole, parts)
    with h5py.File(sorted(whole.glob("snapshot_*.hdf5"))[-1]) as f:
        rho = f["PartType0"]["Density"][()]
    assert rho.max() > 2.0 * rho.min()  # the blast went off


def _uniform(n=512):
    rng = np.random.default_rng(3)
    return {"pos": rng.random((n, 3)), "vel": np.zeros((n, 3)), "mass": np.full(n, 1.0 / n),
            "internal_energy": np.ones(n), "ids": np.arange(n)}


@pytest.mark.parametrize("case, needle", [
    ("missing", "no such file"), ("junk", "not an HDF5 file"), ("no_gas", "PartType0"),
    ("no_u", "InternalEnergy is missing"), ("dark_matter", "PartType1"), ("ids", "not unique"),
    ("negative_u", "InternalEnergy must be"), ("no_box", "BoxSize is missing"), ("shape", "must be N x 3"),
    ("no_mass", "MassTable"), ("no_t_end", "--t-end")])
def test_a_bad_ic_file_is_one_line_and_exit_2(tmp_path, case, needle):
    path = tmp_path / "ic.hdf5"
    data = _uniform()
    if case == "junk":
        path.write_text("not hdf5")
    elif case == "no_gas":
        with h5py.File(path, "w") as f:
            f.create_group("Header").attrs["BoxSize"] = 1.0
    elif case != "missing":
        extra = {}
        if case == "no_u":
            del data["internal_energy"]
        if case == "ids":
            data["ids"] = np.zeros(len(data["mass"]), dtype=np.int64)
        if case == "negative_u":
            data["internal_energy"] = -data["internal_energy"]
        if case == "shape":
            data["vel"] = np.zeros((len(data["mass"]), 4))
        if case == "no_mass":
            del data["mass"]
        write_ic(path, data, 1.0, 3, **extra)
        if case == "dark_matter":
            with h5py.File(path, "a") as f:
                f.create_group("PartType1")["Coordinates"] = np.zeros((4, 3))
        if case == "no_box":
            with h5py.File(path, "a") as f:
                del f["Header"].attrs["BoxSize"]
    t_end = [] if case == "no_t_end" else ["--t-end", "0.01"]
    result = gpusph("run", "--ic", str(path), *t_end, "--backend", "warp", "--out", str(tmp_path / "out"), "--quiet")
    assert result.returncode == 2, result.stderr
    assert needle in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
