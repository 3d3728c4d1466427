"""A new user's own problem, end to end through the command line: a GADGET-style IC file written with h5py, run
with ``--ic`` and a YAML parameter file, stopped with Ctrl-C, resumed to the uninterrupted run's final snapshot,
opened in yt with the documented recipe (a slice and a projection with the box, the blast and the units in
place), drawn as an SPH-interpolated slice and a movie with no display."""

import json
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from gpusph.io.snapshot import read_snapshot, yt_load

from test_checkpoint import assert_same_run

yt = pytest.importorskip("yt")
imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")

CONFIG = """# a blast of my own
t_end: 0.04
snap_every: 0.004
backend: taichi
precision: f64
set:
  gamma: 1.6666666666666667
  time_steps: individual
"""


def blast_ic(path, n_side=20):
    """A cold uniform periodic box [0, 1)^3 (rho = 1) with unit energy in the particles within r < 0.1 of its
    centre: what a user would write by hand."""
    grid = (np.arange(n_side) + 0.5) / n_side
    pos = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), -1).reshape(-1, 3)
    n = len(pos)
    mass = np.full(n, 1.0 / n)
    u = np.full(n, 1e-5)
    hot = np.linalg.norm(pos - 0.5, axis=1) < 0.1
    u[hot] = 1.0 / (mass[hot].sum())
    with h5py.File(path, "w") as f:
        f.create_group("Header").attrs.update({"BoxSize": 1.0, "Dimension": 3, "NumPart_Total": [n, 0, 0, 0, 0, 0]})
        gas = f.create_group("PartType0")
        gas["Coordinates"], gas["Velocities"], gas["Masses"] = pos, np.zeros_like(pos), mass
        gas["InternalEnergy"], gas["ParticleIDs"] = u, np.arange(1, n + 1)


def run(*args, **kwargs):
    return subprocess.run([sys.executable, "-m", "gpusph", *args], capture_output=True, text=True, **kwargs)


def test_own_ic_yaml_ctrl_c_resume_yt_and_pictures(tmp_path):
    ic, config = tmp_path / "blast.hdf5", tmp_path / "blast.yml"
    blast_ic(ic)
    config.write_text(CONFIG)
    whole, stopped = tmp_path / "whole", tmp_path / "stopped"
    done = run("run", "--ic", str(ic), "--config", str(config), "--out", str(whole), "--quiet")
    assert done.returncode == 0, done.stderr
    # Ctrl-C as soon as the first snapshot after the start is there
    process = subprocess.Popen([sys.executable, "-m", "gpusph", "run", "--ic", str(ic), "--config", str(config),
                                "--out", str(stopped), "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    deadline = time.monotonic() + 120
    while not (stopped / "snapshot_0001.hdf5").exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=300)
    assert process.returncode == 130, err  # stopped, not finished
    assert "Traceback" not in err and f"--resume {stopped}" in err
    assert json.loads((stopped / "gpusph_run.json").read_text())["status"] == "interrupted"
    resumed = run("run", "ic", "--resume", str(stopped), "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert_same_run(whole, stopped)
    last = sorted(whole.glob("snapshot_*.hdf5"))[-1]
    assert read_snapshot(last)["header"]["Time"] == pytest.approx(0.04)

    # yt, by the README's recipe: the unit box in code units, the shell around its centre
    ds = yt_load(last)
    assert np.allclose(ds.domain_left_edge.to("cm").value, 0) and np.allclose(ds.domain_right_edge.to("cm").value, 1)
    assert str(ds.r["gas", "density"].units) == "g/cm**3"
    resolution = 64
    frb = yt.SlicePlot(ds, "z", ("gas", "density"), center=[0.5, 0.5, 0.5]).frb
    slice_image = np.asarray(frb["gas", "density"])
    projection = np.asarray(yt.ProjectionPlot(ds, "z", ("gas", "density"), buff_size=(resolution, resolution))
                            .frb["gas", "density"])
    for image, thin in ((slice_image, 0.5 * slice_image.max()), (projection, 0.9 * projection[0, 0])):
        peak = np.array(np.unravel_index(np.argmax(image), image.shape)) + 0.5
        radius = np.linalg.norm(peak / np.array(image.shape) - 0.5)
        assert 0.1 < radius < 0.4, radius  # the dense shell is a ring about the centre
        # with its hot, thin inside: in the slice under half the shell, in the column under the ambient column
        assert image[image.shape[0] // 2, image.shape[1] // 2] < thin

    # pictures without a display: a slice PNG and a movie of the run
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    png = tmp_path / "slice.png"
    drawn = run("render", str(last), "--out", str(png), "--resolution", "96", env=env)
    assert drawn.returncode == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", drawn.stderr
    movie = tmp_path / "blast.mp4"
    made = run("render", str(whole), "--movie", str(movie), "--resolution", "48", "--kind", "column", env=env)
    assert made.returncode == 0, made.stderr
    frames = imageio_ffmpeg.read_frames(str(movie))
    next(frames)
    assert sum(1 for _ in frames) == len(list(whole.glob("snapshot_*.hdf5")))
