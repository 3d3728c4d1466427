"""Distributed runs (gpusph.parallel) under mpiexec: R ranks give the single process's particles to the bit,
every particle exactly once; bad requests are one line. Each case starts real MPI ranks (oversubscribed on a
small machine); they skip where mpi4py or an MPI launcher is missing."""

import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest

pytest.importorskip("mpi4py")
MPIEXEC = shutil.which("mpiexec", path=os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
pytestmark = pytest.mark.skipif(MPIEXEC is None, reason="no MPI launcher (pip install 'gpusph[mpi]')")


def _run(tmp_path, name, ranks, arguments, device="cpu"):
    out = tmp_path / name
    command = [sys.executable, "-m", "gpusph", "run", *arguments, "--device", device, "--out", str(out), "--quiet",
               "--json"]
    if ranks:
        command = [MPIEXEC, "-n", str(ranks), *command]
    env = {**os.environ, "GPUSPH_THREADS": "1"}
    done = subprocess.run(command, capture_output=True, text=True, timeout=600, env=env)
    return done, out


def _snapshot(out):
    path = sorted(p for p in os.listdir(out) if p.startswith("snapshot_"))[-1]
    with h5py.File(os.path.join(out, path)) as f:
        part = f["PartType0"]
        ids = part["ParticleIDs"][:]
        order = np.argsort(ids)
        return {name: part[name][:][order] for name in part}, f["Header"].attrs["Time"]


CASES = {  # scene arguments: a shock tube across the cut, a blast whose h spans a factor 3, a shear layer
    "sod3d": ["sod", "--dim", "3", "--n", "32", "--t-end", "0.04", "--snap-every", "0.04"],
    "sedov3d": ["sedov", "--dim", "3", "--n", "16", "--t-end", "0.01", "--snap-every", "0.01"],
    "kh2d": ["kh", "--dim", "2", "--n", "32", "--t-end", "0.2", "--snap-every", "0.2"],
    "sedov2d": ["sedov", "--dim", "2", "--n", "48", "--t-end", "0.01", "--snap-every", "0.004"],
    "evrard": ["evrard", "--n", "16", "--t-end", "0.2", "--snap-every", "0.1"],
}


@pytest.mark.parametrize("case,ranks,steps", [("sod3d", 2, "global"), ("sod3d", 4, "global"),
                                              ("sedov3d", 3, "global"), ("kh2d", 2, "global"),
                                              ("sedov3d", 2, "individual"), ("sedov2d", 3, "individual"),
                                              ("evrard", 2, "individual")])
def test_ranks_give_the_single_process_particles(tmp_path, target, case, ranks, steps):
    """With the global step and with individual time steps (the limiter's wake-up across ranks, the grid kept
    over sub-steps, an output between two sub-steps), and with self-gravity (the Evrard collapse: the tree of
    every rank's particles on each rank, the potential too)."""
    backend, device = target
    arguments = [*CASES[case], "--backend", backend, "--set", f"time_steps={steps}"]
    single, single_out = _run(tmp_path, "single", 0, arguments, device)
    assert single.returncode == 0, single.stderr
    spread, spread_out = _run(tmp_path, f"r{ranks}", ranks, arguments, device)
    assert spread.returncode == 0, spread.stderr
    summary = json.loads(spread.stdout)  # rank 0 alone reports
    assert summary["ranks"] == ranks and summary["halo_rows"] > 0
    reference, t_ref = _snapshot(single_out)
    data, t = _snapshot(spread_out)
    assert t == t_ref > 0
    assert np.array_equal(np.sort(data["ParticleIDs"]), np.arange(len(reference["ParticleIDs"])))  # each once
    for name, values in reference.items():
        assert np.array_equal(data[name], values), f"{name} differs on {ranks} ranks"
    steps = json.loads(single.stdout)["steps"]
    assert summary["steps"] == steps > 3
    assert summary["energy_error"] == pytest.approx(json.loads(single.stdout)["energy_error"], rel=1e-6, abs=1e-14)


def test_one_rank_is_the_single_process(tmp_path):
    arguments = [*CASES["sod3d"], "--backend", "warp", "--set", "time_steps=global",
                 "--set", "formulation=pressure-entropy", "--set", "viscosity_switch=cullen-dehnen",
                 "--set", "conduction=true", "--set", "conduction_switch=laplacian"]
    single, single_out = _run(tmp_path, "single", 0, arguments)
    spread, spread_out = _run(tmp_path, "r1", 1, arguments)
    assert single.returncode == 0 and spread.returncode == 0, spread.stderr
    reference, _ = _snapshot(single_out)
    data, _ = _snapshot(spread_out)
    for name, values in reference.items():
        assert np.array_equal(data[name], values), name


@pytest.mark.parametrize("arguments,message,ranks", [
    (["evrard", "--n", "16", "--set", "gravity=direct"], "direct-summation gravity is not distributed", 2),
    (["sod", "--dim", "1", "--n", "64", "--checkpoint-every", "1"], "checkpoints and --resume are not distributed", 2),
    (["sod", "--dim", "1", "--n", "16"], "would hold none", 4),
])
def test_what_is_not_distributed_is_one_line(tmp_path, arguments, message, ranks):
    arguments = [*arguments, "--t-end", "0.01", "--backend", "warp"]
    done, out = _run(tmp_path, "bad", ranks, arguments)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    lines = [line for line in lines if "CUDA" not in line]  # Warp's own note where there is no GPU
    assert len(lines) == 1 and message in lines[0], done.stderr  # one line, from rank 0 alone
    assert not out.exists() or not any(out.iterdir())  # nothing written


def test_one_process_does_not_import_mpi():
    code = ("import sys; from gpusph.run import run_scene; "
            "run_scene('sod', dim=1, n=64, backend='warp', t_end=0.01, progress=False); "
            "print('mpi4py' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "False"


def test_large_snapshots_are_gadget_multi_file(tmp_path):
    """Beyond ``snapshot_gather`` particles each rank writes its own file of GADGET's multi-file snapshot: the
    headers count the set, the files hold every particle once, as the gathered snapshot does, and yt reads
    the set from its first file as one dataset."""
    arguments = [*CASES["sod3d"], "--backend", "warp", "--set", "time_steps=global"]
    gathered, gathered_out = _run(tmp_path, "gathered", 2, arguments)
    split, split_out = _run(tmp_path, "split", 2, [*arguments, "--set", "snapshot_gather=1000"])
    assert gathered.returncode == 0 and split.returncode == 0, split.stderr
    assert json.loads(split.stdout)["snapshots"][-1] == "snapshot_0001.0.hdf5"
    reference, _ = _snapshot(gathered_out)
    parts = []
    for k in range(2):
        with h5py.File(split_out / f"snapshot_0001.{k}.hdf5") as f:
            header = f["Header"].attrs
            assert header["NumFilesPerSnapshot"] == 2
            assert header["NumPart_Total"][0] == len(reference["ParticleIDs"])
            assert header["NumPart_ThisFile"][0] == len(f["PartType0/ParticleIDs"]) > 0
            parts.append({name: f["PartType0"][name][:] for name in f["PartType0"]})
    merged = {name: np.concatenate([p[name] for p in parts]) for name in parts[0]}
    order = np.argsort(merged["ParticleIDs"])
    for name, values in reference.items():
        assert np.array_equal(merged[name][order], values), name
    yt = pytest.importorskip("yt")
    from gpusph.io.snapshot import yt_load

    yt.set_log_level(50)
    ds = yt_load(split_out / "snapshot_0001.0.hdf5")
    ids = ds.all_data()["PartType0", "ParticleIDs"]
    assert np.array_equal(np.sort(np.asarray(ids).astype(np.int64)), np.sort(reference["ParticleIDs"].astype(np.int64)))
