"""Snapshots in the field's conventions, read by yt (``gpusph.io.snapshot.yt_load``): periodic coordinates in
[0, BoxSize) with the run's origin in ``Header/BoxOrigin``, the box per axis, code units; a slice and a
projection put the structure where the particles have it."""

import h5py
import numpy as np
import pytest

from gpusph.io.snapshot import read_snapshot, yt_load
from gpusph.run import run_scene

yt = pytest.importorskip("yt")


def _run(tmp_path, scene, n, t_end):
    out = tmp_path / scene
    run_scene(scene, 3, n, backend="taichi", precision="f32", t_end=t_end, snap_every=t_end, out=str(out),
              progress=False)
    return out / "snapshot_0001.hdf5"


def test_gadget_conventions_and_the_run_frame(tmp_path):
    path = _run(tmp_path, "sod", 16, 0.02)
    with h5py.File(path) as f:
        header = dict(f["Header"].attrs)
        raw = f["PartType0"]["Coordinates"][()]
        parameters = dict(f["Parameters"].attrs)
    box = header["BoxSizeVector"]
    assert np.all(raw >= 0) and np.all(raw < box)  # GADGET's [0, BoxSize) on every periodic axis
    assert list(header["Periodic"]) == [1, 1, 1] and header["BoxOrigin"][0] == -1.0
    assert header["UnitLength_in_cm"] == 1.0 and parameters["gamma"] == pytest.approx(1.4)
    assert parameters["NeighbourNumber"] > 0 and parameters["time_steps"] in (b"global", "global")
    frame = read_snapshot(path)["Coordinates"]
    assert np.allclose(frame, raw + header["BoxOrigin"]) and frame[:, 0].min() < 0  # the scene's frame back


def test_yt_slices_sod_where_the_particles_are(tmp_path):
    """Sod 3D in its non-cubic box [-1, 1) x [0, 1)^2: a z-slice through the box's middle has no blank pixel and
    its dense half is the particles' dense half."""
    path = _run(tmp_path, "sod", 16, 0.02)
    ds = yt_load(path)
    assert np.allclose(ds.domain_right_edge.d, [2.0, 1.0, 1.0]) and all(ds.periodicity)
    image = np.array(yt.SlicePlot(ds, "z", ("gas", "density")).frb["gas", "density"])
    assert np.all(image > 0)
    snap = h5py.File(path)["PartType0"]
    x, rho = snap["Coordinates"][()][:, 0], snap["Density"][()]
    left, right = image[:, : image.shape[1] // 2].mean(), image[:, image.shape[1] // 2:].mean()
    assert (left > right) == (rho[x < 1.0].mean() > rho[x >= 1.0].mean())
    assert max(left, right) / min(left, right) > 2.0


def test_yt_projects_the_sedov_shell_around_the_box_centre(tmp_path):
    """The blast's projected density peaks on a ring around the box's centre (not split into the corners)."""
    path = _run(tmp_path, "sedov", 16, 0.03)
    ds = yt_load(path)
    image = np.array(yt.ProjectionPlot(ds, "z", ("gas", "density")).frb["gas", "density"])
    n = image.shape[0]
    y, x = np.indices(image.shape)
    r = np.hypot(x - (n - 1) / 2, y - (n - 1) / 2) / n  # in box lengths from the centre
    assert image[r < 0.05].mean() < image[(r > 0.15) & (r < 0.3)].mean()  # hollow centre, dense shell
    assert image[r < 0.05].mean() < image[r > 0.45].mean() * 1.5


def test_yt_slices_the_2d_gresho_vortex_around_its_centre(tmp_path):
    """A 2D snapshot (z = 0, the box [-0.5, 0.5)^2 written as [0, 1)^2): the vortex's speed in a yt slice peaks
    on the ring r = 0.2 around the box's centre, where Gresho's v_phi does, and vanishes beyond r = 0.4."""
    out = tmp_path / "gresho"
    run_scene("gresho", 2, 32, backend="taichi", precision="f32", t_end=0.05, snap_every=0.05, out=str(out),
              progress=False)
    ds = yt_load(out / "snapshot_0001.hdf5")
    image = np.array(yt.SlicePlot(ds, "z", ("gas", "velocity_magnitude")).frb["gas", "velocity_magnitude"])
    n = image.shape[0]
    y, x = np.indices(image.shape)
    r = np.hypot(x - (n - 1) / 2, y - (n - 1) / 2) / n
    ring = image[(r > 0.15) & (r < 0.25)].mean()
    assert ring > 0.6 and ring > 2.5 * image[r < 0.04].mean() and ring > 20 * image[r > 0.45].mean()
