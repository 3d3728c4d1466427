"""The command line: snapshots in the GADGET layout, the run log, and one-line errors with exit status 2."""

import csv
import json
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
    (["run", "sod", "--max-steps", "-3"], "--max-steps must be >= 0"),
    (["run", "sod", "--t-end", "inf"], "finite"),
    (["run", "sod", "--t-end", "1e300"], "snapshots"),
    (["run", "sod", "--snap-every", "1e-12"], "snapshots"),
    (["run", "sod", "--set", "reduce_block=0"], "reduce_block must be >= 1"),
    (["run", "sod", "--set", "n_neighbours=inf"], "finite"),
    (["run", "sod", "--set", "gamma=inf"], "finite"),
    (["bench", "throughput", "--steps", "0"], "at least 1"),
    (["run", "sod", "--threads", "0"], "--threads must be at least 1"),
    (["run", "sod", "--set", "courant=0.5"], "courant must be in (0, 0.4]"),  # Sod 1D blows up at 0.5
    (["run", "sod", "--set", "n_neighbours=2.5"], "use n_neighbours > 2.667"),  # the cubic's own weight in 1D
    (["run", "sod", "--set", "alpha=1", "--set", "alpha=0.5"], "--set alpha given twice, as '1' and '0.5'"),
    (["run", "sod", "--dim", "3", "--n", "10", "--set", "glass_tile=5"], "glass_tile = 5 is too small"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, message):
    result = gpusph(*args, "--out", str(tmp_path / "x")) if args[0] == "run" and len(args) > 2 else gpusph(*args)
    assert result.returncode == 2
    assert message in result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "x").exists()  # refused before anything was written


def test_an_empty_out_is_refused():
    result = gpusph("run", "sod", "--dim", "1", "--out", "")
    assert result.returncode == 2 and "--out: an empty path" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_sod_help_documents_resolution():
    result = gpusph("run", "sod", "--help")
    assert result.returncode == 0
    assert "particles per unit length on the dense side" in " ".join(result.stdout.split())


def test_viscosity_none_removes_the_viscosity():
    from gpusph.scenes.base import parse_settings

    physics, _ = parse_settings(["viscosity=none", "formulation=pressure-entropy"], {})
    assert physics == {"viscosity": False, "formulation": "pressure-entropy"}


def _snapshots(out):
    return sorted(name for name in os.listdir(out) if name.startswith("snapshot_"))


def test_a_rerun_that_fails_to_start_keeps_the_earlier_run(tmp_path):
    """The earlier run's snapshots go only once the new run has started: a rerun asking for a GPU that is
    not there (exit 2) leaves them, and their record, as they were."""
    from conftest import cuda_available

    if cuda_available():
        pytest.skip("needs a machine without a GPU")
    out = tmp_path / "run"
    args = ["run", "sod", "--dim", "1", "--n", "160", "--t-end", "0.02", "--snap-every", "0.01",
            "--backend", "taichi", "--out", str(out), "--quiet"]
    assert gpusph(*args).returncode == 0
    before = _snapshots(out)
    record = (out / "gpusph_run.json").read_text()
    result = gpusph(*args, "--device", "cuda")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert _snapshots(out) == before == [f"snapshot_{k:04d}.hdf5" for k in range(3)]
    assert (out / "gpusph_run.json").read_text() == record
    assert not (out / ".gpusph.lock").exists()


def test_a_rerun_replaces_only_its_own_snapshots_and_one_run_writes_at_a_time(tmp_path):
    from gpusph.errors import UserError
    from gpusph.run import run_scene

    out = tmp_path / "run"

    def run(t_end=0.02):
        return run_scene("sod", dim=1, n=160, backend="taichi", t_end=t_end, snap_every=0.01, out=str(out),
                         progress=False)

    run()
    (out / "snapshot_best.hdf5").write_text("a user's file")
    run(t_end=0.01)
    assert _snapshots(out) == ["snapshot_0000.hdf5", "snapshot_0001.hdf5", "snapshot_best.hdf5"]
    assert (out / "snapshot_best.hdf5").read_text() == "a user's file"
    # a live process holds the lock: refused, nothing touched
    (out / ".gpusph.lock").write_text(str(os.getppid()))
    with pytest.raises(UserError, match="another gpusph run"):
        run()
    assert len(_snapshots(out)) == 3
    # a lock left by a process that is gone is taken over, and released after the run
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()
    (out / ".gpusph.lock").write_text(dead)
    (out / f".snapshot_0003.tmp-{dead}.hdf5").write_text("half written by a killed run")
    (out / f".notes.tmp-{os.getpid()}.txt").write_text("a live writer's")
    run()
    assert not (out / ".gpusph.lock").exists() and len(_snapshots(out)) == 4
    assert sorted(name for name in os.listdir(out) if ".tmp-" in name) == [f".notes.tmp-{os.getpid()}.txt"]


def test_a_run_stopped_midway_says_so_and_keeps_every_diagnostics_row(tmp_path, monkeypatch):
    import json

    from gpusph.run import run_scene
    from gpusph.simulation import Simulation

    out = tmp_path / "run"
    step = Simulation.step
    taken = []

    def step_then_stop(self, dt):
        if len(taken) == 7:
            raise KeyboardInterrupt
        taken.append(dt)
        return step(self, dt)

    monkeypatch.setattr(Simulation, "step", step_then_stop)
    with pytest.raises(KeyboardInterrupt):
        run_scene("sod", dim=1, n=160, backend="taichi", t_end=0.2, snap_every=0.1, out=str(out), progress=False)
    record = json.loads((out / "gpusph_run.json").read_text())
    assert record["status"] == "interrupted" and record["snapshots"] == ["snapshot_0000.hdf5"]
    with open(out / "diagnostics.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["step"]) for r in rows] == list(range(8))  # the initial row and the 7 steps taken
    assert not (out / ".gpusph.lock").exists()


def test_sigterm_stops_a_run_as_ctrl_c_does(tmp_path):
    """A batch scheduler's SIGTERM: exit 143, the run record "interrupted", the diagnostics up to the last step
    taken, the lock released."""
    import json
    import signal
    import time

    out = tmp_path / "run"
    process = subprocess.Popen([sys.executable, "-m", "gpusph", "run", "sod", "--dim", "1", "--n", "1280",
                                "--t-end", "50", "--backend", "taichi", "--out", str(out), "--quiet"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    marker = out / "gpusph_run.json"
    deadline = time.time() + 120
    while time.time() < deadline and not (marker.exists() and "running" in marker.read_text()):
        time.sleep(0.2)
    time.sleep(1.0)  # some steps
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 143 and "terminated" in stderr and "Traceback" not in stderr
    record = json.loads(marker.read_text())
    assert record["status"] == "interrupted" and 0 < record["time"] < 50
    with open(out / "diagnostics.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) > 2 and float(rows[-1]["time"]) == pytest.approx(record["time"])
    assert not (out / ".gpusph.lock").exists()


def test_the_python_api_refuses_what_a_run_cannot_start_from():
    from gpusph.errors import UserError
    from gpusph.grid import Domain
    from gpusph.simulation import Particles, Simulation

    n = 20
    good = dict(pos=np.random.default_rng(0).uniform(0, 1, (n, 3)), vel=np.zeros((n, 3)), mass=np.full(n, 0.05),
                entropy=np.ones(n), h=np.full(n, 0.3))
    for name, value, message in (("pos", np.nan, "non-finite values in pos"), ("h", 0.0, "h must be > 0"),
                                 ("mass", -1.0, "mass must be > 0"), ("vel", np.inf, "non-finite values in vel"),
                                 ("entropy", -1.0, "entropy must be >= 0")):
        bad = {k: v.copy() for k, v in good.items()}
        bad[name][3] = value
        with pytest.raises(UserError, match=message):
            Particles(**bad)
    domain = Domain(3, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (False, False, False))
    sim = Simulation(Particles(**good), domain, backend="taichi")
    for t_end in (float("nan"), -1.0, float("inf")):
        with pytest.raises(UserError, match="end time must be finite"):
            sim.run(t_end, max_steps=20)


def test_a_full_disk_is_one_line_and_keeps_what_was_written(tmp_path, monkeypatch, capsys):
    """The snapshot is made in memory and written by gpusph itself, so ENOSPC is an error it can report
    (HDF5 crashed on close before): exit 1, one line, the snapshots and diagnostics written so far intact and
    no temporary file left."""
    import errno

    from gpusph import cli
    from gpusph.io import snapshot

    out = tmp_path / "run"
    writes = []

    def full_after_two(path, mode="r", *args, **kwargs):
        if "w" in mode and len(writes) == 2:
            raise OSError(errno.ENOSPC, "No space left on device", path)
        writes.append(path)
        return open(path, mode, *args, **kwargs)

    monkeypatch.setattr(snapshot, "open", full_after_two, raising=False)
    code = cli.main(["run", "sod", "--dim", "1", "--n", "160", "--t-end", "0.04", "--snap-every", "0.01",
                     "--backend", "taichi", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1 and "No space left on device" in err
    assert _snapshots(out) == ["snapshot_0000.hdf5", "snapshot_0001.hdf5"]
    assert read_snapshot(out / "snapshot_0001.hdf5")["header"]["Time"] == pytest.approx(0.01)
    assert not [name for name in os.listdir(out) if ".tmp-" in name]


def test_a_render_without_a_display_is_quiet(tmp_path):
    """Off-screen through EGL where there is no X server: a PNG, and no "bad X server connection" warning."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "VTK_DEFAULT_OPENGL_WINDOW")}
    code = ("import numpy as np; from gpusph.render.particles import render_particles; "
            "render_particles(np.random.default_rng(0).uniform(0, 1, (50, 3)), np.arange(50.0), 'cloud.png')")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "cloud.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "bad X server" not in result.stderr + result.stdout


def test_json_output_is_json_only_on_taichi(tmp_path):
    """``--json`` prints the summary alone on stdout (Taichi's start-up line goes to stderr)."""
    import json

    result = gpusph("run", "sod", "--dim", "1", "--n", "160", "--t-end", "0.01", "--backend", "taichi", "--json",
                    "--quiet", "--out", str(tmp_path / "run"))
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["backend"] == "taichi" and summary["time"] == pytest.approx(0.01)


def test_the_thread_count_leaves_the_result_to_the_bit(tmp_path):
    """``--threads 1`` against every core on Taichi: the same snapshot, dataset by dataset (every sum is a
    gather in a fixed order)."""
    runs = {}
    for threads in ("1", None):
        out = tmp_path / f"threads-{threads}"
        extra = ["--threads", threads] if threads else []
        result = gpusph("run", "sod", "--dim", "1", "--n", "160", "--t-end", "0.02", "--backend", "taichi",
                        "--out", str(out), "--quiet", *extra)
        assert result.returncode == 0, result.stderr
        runs[threads] = read_snapshot(out / "snapshot_0001.hdf5")
    for key in ("Coordinates", "Velocities", "Density", "SmoothingLength", "InternalEnergy"):
        np.testing.assert_array_equal(runs["1"][key], runs[None][key])


def test_the_blow_up_guard_stops_a_growing_energy_and_keeps_the_record(tmp_path):
    """The guard watches each step's total energy (no extra work): past ``energy_guard`` of its initial value
    the run stops with the cause named (exit 1), every diagnostics row kept up to the step that stopped it,
    and the record says failed. A guard of 1e-5 stands in for a blow-up: the 2D blast's energy grows by
    ~1e-3 over the run (a 1e133 growth at courant 1 would stop at the first step past 0.5)."""
    out = tmp_path / "blast"
    result = gpusph("run", "sedov", "--dim", "2", "--n", "32", "--backend", "warp", "--set", "energy_guard=1e-5",
                    "--out", str(out), "--quiet")
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert "the total energy has grown by" in result.stderr and "energy_guard" in result.stderr
    with open(out / "diagnostics.csv") as f:
        rows = list(csv.DictReader(f))
    grown = (float(rows[-1]["E_tot"]) - float(rows[0]["E_tot"])) / abs(float(rows[0]["E_tot"]))
    assert grown > 1e-5 and all((float(r["E_tot"]) - float(rows[0]["E_tot"])) / abs(float(rows[0]["E_tot"]))
                                <= 1e-5 for r in rows[:-1])
    record = json.loads((out / "gpusph_run.json").read_text())
    assert record["status"] == "failed" and "total energy" in record["error"]
    assert record["time"] == pytest.approx(float(rows[-1]["time"]))


def test_a_long_time_step_warns_at_the_end(tmp_path):
    """Courant 0.4 (the longest allowed) on Sod 1D: stable, but 6% off in energy, which the run says."""
    result = gpusph("run", "sod", "--dim", "1", "--n", "160", "--backend", "warp", "--set", "courant=0.4",
                    "--out", str(tmp_path / "sod"), "--quiet")
    assert result.returncode == 0
    assert "warning: the total energy changed by" in result.stderr and "courant" in result.stderr
    quiet = gpusph("run", "sod", "--dim", "1", "--n", "160", "--backend", "warp", "--out", str(tmp_path / "s2"),
                   "--quiet")
    assert quiet.returncode == 0 and "gpusph: warning" not in quiet.stderr


def test_an_unsolvable_smoothing_constraint_names_its_cause():
    """V_d h^d rho_i = M_sph has no solution where a particle's own term V_d sigma_d w(0) m_i reaches M_sph
    (32/3 for the cubic spline in 3D): too few neighbours or too heavy a particle is refused before the run with
    the bound; coincident particles (k at a point weigh k own terms) are named when the iteration fails,
    instead of the advice to raise max_h_iterations."""
    from gpusph.bench.throughput import uniform_box
    from gpusph.errors import SimulationError, UserError
    from gpusph.simulation import Parameters, Particles, Simulation

    box, domain = uniform_box(4096)
    with pytest.raises(UserError, match=r"n_neighbours = 10 cannot be met by 4096 particles.*n_neighbours > 10.67"):
        Simulation(box, domain, Parameters(n_neighbours=10.0), backend="warp", precision="f64")
    Simulation(box, domain, Parameters(n_neighbours=11.0), backend="warp", precision="f64").run(0.001, max_steps=2)
    heavy = box.mass.copy()
    heavy[:5] *= 20.0
    with pytest.raises(UserError, match="cannot be met by 5 particles.*or more equal masses"):
        Simulation(Particles(pos=box.pos, vel=box.vel, mass=heavy, entropy=box.entropy, h=box.h), domain,
                   backend="warp", precision="f64")
    pos = np.concatenate([box.pos] + [box.pos[:10]] * 6)  # 7 particles at each of 10 points: 7 x 10.67 > 48
    n = len(pos)
    crowded = Particles(pos=pos, vel=np.zeros_like(pos), mass=np.full(n, 1.0 / n), entropy=np.full(n, 0.6),
                        h=np.full(n, box.h[0]))
    with pytest.raises(SimulationError, match="70 of them share their position with up to 6 others"):
        Simulation(crowded, domain, backend="warp", precision="f64")


def test_a_run_projected_to_take_long_says_so_once(monkeypatch, capsys):
    """A run whose pace projects more than PROJECTION_WARNING to its end warns once, quiet or not, with the
    projected time, the step and the h range (a 1e4 density contrast at high resolution ran for 58 days at
    2.4 s a step without a word). The thresholds are lowered here so that a 0.2 s run trips them."""
    from gpusph import run

    assert run.duration(42) == "42 s" and run.duration(450) == "7.5 min" and run.duration(5e6) == "57.9 days"
    monkeypatch.setattr(run, "PROJECTION_AFTER", 0.0)
    monkeypatch.setattr(run, "PROJECTION_WARNING", 1e-6)
    run.run_scene("sod", dim=1, n=160, backend="warp", precision="f64", progress=False, max_steps=20)
    warnings = [line for line in capsys.readouterr().err.splitlines() if "gpusph: warning: at this pace" in line]
    assert len(warnings) == 1 and "more to t = 0.2" in warnings[0] and "h spans" in warnings[0]
    monkeypatch.setattr(run, "PROJECTION_WARNING", 3600.0)
    run.run_scene("sod", dim=1, n=160, backend="warp", precision="f64", progress=False, max_steps=20)
    assert "at this pace" not in capsys.readouterr().err


def test_a_broken_or_unwritable_glass_cache_does_not_stop_a_run(tmp_path, monkeypatch, capsys):
    """A truncated cached glass tile is made anew (and the cache healed); a cache directory that cannot be
    written costs a warning, not the run."""
    from gpusph.scenes import glass

    cache = tmp_path / "cache"
    monkeypatch.setenv("GPUSPH_CACHE", str(cache))
    first = glass.glass(2, 6)
    path = cache / "glass_2d_6_seed0.npy"
    path.write_bytes(path.read_bytes()[:100])  # truncated, as a killed writer or a full disk would leave it
    again = glass.glass(2, 6)
    np.testing.assert_array_equal(first, again)  # the relaxation is deterministic
    np.testing.assert_array_equal(np.load(path), first)  # and the cache is whole again
    blocked = tmp_path / "blocked"
    blocked.write_text("a file where the cache directory should be")
    monkeypatch.setenv("GPUSPH_CACHE", str(blocked / "sub"))
    np.testing.assert_array_equal(glass.glass(2, 6), first)
    assert "cannot cache the glass tile" in capsys.readouterr().err


def test_a_config_file_sets_a_run_the_command_line_overrides_and_the_run_writes_it_back(tmp_path):
    """--config FILE.toml: options and a [set] table; the command line wins; the run directory's resolved
    config.toml reruns the same run to the bit (a Sod variant too, whose states the scene fills in)."""
    config = tmp_path / "run.toml"
    config.write_text('scene = "sod"\ndim = 1\nn = 160\nbackend = "warp"\nt_end = 0.1\n[set]\ngamma = 1.4\nalpha = 0.8\n')
    first, again = tmp_path / "first", tmp_path / "again"
    assert gpusph("run", "sod", "--config", str(config), "--set", "alpha=0.5", "--out", str(first),
                  "--quiet").returncode == 0
    record = json.loads((first / "gpusph_run.json").read_text())
    assert record["parameters"]["alpha"] == 0.5 and record["parameters"]["gamma"] == 1.4
    assert record["n"] == 160 and record["backend"] == "warp" and record["t_end"] == 0.1
    assert gpusph("run", "sod", "--config", str(first / "config.toml"), "--out", str(again), "--quiet").returncode == 0
    for name in ("snapshot_0002.hdf5",):
        a, b = read_snapshot(first / name), read_snapshot(again / name)
        for key in ("Coordinates", "Velocities", "Density", "InternalEnergy"):
            np.testing.assert_array_equal(a[key], b[key])
    toro, toro_again = tmp_path / "toro", tmp_path / "toro_again"
    assert gpusph("run", "sod", "--n", "160", "--set", "variant=toro3", "--backend", "warp", "--out", str(toro),
                  "--quiet", "--max-steps", "5").returncode == 0
    assert gpusph("run", "sod", "--config", str(toro / "config.toml"), "--out", str(toro_again), "--quiet",
                  "--max-steps", "5").returncode == 0


@pytest.mark.parametrize("text,message", [("colour = 3\n", "unknown key 'colour'"), ('n = "x"\n', "n must be an integer"),
                                          ("[[[\n", "not valid TOML"), ('scene = "noh"\n', "is for scene 'noh'"),
                                          ("set = 3\n", "[set] must be a table")])
def test_a_bad_config_file_is_one_line_and_exit_2(tmp_path, text, message):
    config = tmp_path / "bad.toml"
    config.write_text(text)
    result = gpusph("run", "sod", "--config", str(config), "--out", str(tmp_path / "x"))
    assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr


def test_plot_draws_a_runs_conservation_history(tmp_path):
    out = tmp_path / "sod"
    assert gpusph("run", "sod", "--dim", "1", "--n", "160", "--backend", "warp", "--out", str(out), "--quiet",
                  "--t-end", "0.05").returncode == 0
    result = gpusph("plot", str(out))
    assert result.returncode == 0 and (out / "conservation.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    missing = gpusph("plot", str(tmp_path / "nothing"))
    assert missing.returncode == 2 and "no diagnostics.csv" in missing.stderr and "Traceback" not in missing.stderr


def test_a_yaml_config_file_is_the_toml_one(tmp_path):
    """--config FILE.yml (SWIFT's habit): the same options and ``set`` table as TOML give the same run, to the
    bit; a malformed YAML file is one line and exit 2."""
    toml_file, yaml_file = tmp_path / "run.toml", tmp_path / "run.yml"
    toml_file.write_text('dim = 1\nn = 160\nbackend = "warp"\nt_end = 0.05\n[set]\ngamma = 1.4\nalpha = 0.8\n')
    yaml_file.write_text("dim: 1\nn: 160\nbackend: warp\nt_end: 0.05\nset:\n  gamma: 1.4\n  alpha: 0.8\n")
    runs = {}
    for name, config in (("toml", toml_file), ("yaml", yaml_file)):
        out = tmp_path / name
        result = gpusph("run", "sod", "--config", str(config), "--out", str(out), "--quiet")
        assert result.returncode == 0, result.stderr
        runs[name] = read_snapshot(out / "snapshot_0001.hdf5")
        assert json.loads((out / "gpusph_run.json").read_text())["parameters"]["alpha"] == 0.8
    for key in ("Coordinates", "Velocities", "Density", "InternalEnergy"):
        np.testing.assert_array_equal(runs["toml"][key], runs["yaml"][key])
    bad = tmp_path / "bad.yaml"
    for text, message in (("dim: [1\n", "not valid YAML"), ("- 1\n- 2\n", "must hold a mapping")):
        bad.write_text(text)
        result = gpusph("run", "sod", "--config", str(bad), "--out", str(tmp_path / "x"))
        assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
