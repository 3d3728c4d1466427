"""The command line: snapshots in the GADGET layout, the run log, and one-line errors with exit status 2."""

import csv
import os
import subprocess
import sys

import h5py
import numpy as np
import pytest

from gpusph.io.snapshot import read_snapshot


def gpusph(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "gpusph", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize("backend", ["warp", "taichi"])
def test_run_sod_writes_snapshots_and_diagnostics(tmp_path, backend):
    out = tmp_path / "sod"
    result = gpusph("run", "sod", "--dim", "1", "--n", "160", "--backend", backend, "--out", str(out),
                    "--snap-every", "0.1", "--quiet")
    assert result.returncode == 0, result.stderr
    assert "L1_density" in result.stdout
    names = sorted(os.listdir(out))
    assert [n for n in names if n.startswith("snapshot_")] == [f"snapshot_{k:04d}.hdf5" for k in range(3)]
    last = read_snapshot(out / "snapshot_0002.hdf5")
    header = last["header"]
    assert header["Time"] == pytest.approx(0.2, abs=1e-15)
    assert header["Dimension"] == 1 and header["NumFilesPerSnapshot"] == 1
    n = int(header["NumPart_ThisFile"][0])
    assert n == 180 and int(header["NumPart_Total"][0]) == n
    for key in ("Coordinates", "Velocities", "ParticleIDs", "Masses", "InternalEnergy", "Density",
                "SmoothingLength", "Entropy", "Pressure"):
        assert len(last[key]) == n, key
    assert last["Coordinates"].shape == (n, 3) and np.all(last["Coordinates"][:, 1:] == 0)
    with h5py.File(out / "snapshot_0002.hdf5") as f:
        for flag in ("Flag_Sfr", "Flag_Cooling", "Flag_Feedback", "Omega0", "OmegaLambda", "Redshift"):
            assert f["Header"].attrs[flag] == 0
    with open(out / "diagnostics.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0])[:9] == ["step", "time", "dt", "E_kin", "E_int", "E_tot", "px", "py", "pz"]
    assert float(rows[-1]["time"]) == pytest.approx(0.2, abs=1e-15)
    energies = np.array([float(r["E_tot"]) for r in rows])
    # the first steps from discontinuous data cost 2e-5 at this low resolution (measured 2.1e-5)
    assert np.max(np.abs(energies / energies[0] - 1)) < 4e-5


def test_rerun_into_own_output_is_allowed_but_foreign_files_are_kept(tmp_path):
    out = tmp_path / "run"
    assert gpusph("run", "sod", "--n", "64", "--t-end", "0.01", "--out", str(out), "--quiet").returncode == 0
    assert gpusph("run", "sod", "--n", "64", "--t-end", "0.01", "--out", str(out), "--quiet").returncode == 0
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("precious")
    result = gpusph("run", "sod", "--n", "64", "--out", str(mine))
    assert result.returncode == 2 and (mine / "notes.txt").read_text() == "precious"
    assert os.listdir(mine) == ["notes.txt"]


@pytest.mark.parametrize("args,message", [
    (["run", "nosuchscene"], "invalid choice"),
    (["run", "sod", "--n", "0"], "--n must be positive"),
    (["run", "sod", "--n", "100"], "whole number"),
    (["run", "sod", "--set", "gamma"], "KEY=VALUE"),
    (["run", "sod", "--set", "colour=blue"], "unknown key"),
    (["run", "sod", "--set", "gamma=0.5"], "gamma must be > 1"),
    (["run", "noh", "--set", "alpha_u=abc"], "expected a float"),
    (["run", "sod", "--set", "conduction=2"], "expected a bool"),
    (["run", "sod", "--dim", "2"], "invalid choice"),
    (["run", "sod", "--backend", "cupy"], "invalid choice"),
    (["run", "sod", "--t-end", "-1"], "--t-end"),
    (["run", "sod", "--set", "ic=powder", "--dim", "3"], "ic must be"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, message):
    result = gpusph(*args, "--out", str(tmp_path / "x")) if args[0] == "run" and len(args) > 2 else gpusph(*args)
    assert result.returncode == 2
    assert message in result.stderr
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_sod_help_documents_resolution():
    result = gpusph("run", "sod", "--help")
    assert result.returncode == 0
    assert "particles per unit length on the dense side" in " ".join(result.stdout.split())


def test_viscosity_none_removes_the_viscosity():
    from gpusph.scenes.base import parse_settings

    physics, _ = parse_settings(["viscosity=none", "formulation=pressure-entropy"], {})
    assert physics == {"viscosity": False, "formulation": "pressure-entropy"}
