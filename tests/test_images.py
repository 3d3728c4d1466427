"""SPH-interpolated images (``gpusph render``): each pixel is the SPH interpolant's definition, sum_j m_j/rho_j
A_j W(|x - x_j|, h_j) (a slice) or its line-of-sight integral (a column), checked against a brute-force sum
over every particle and image; a uniform box's column holds its mass; PNGs and a movie without a display."""

import os
import subprocess
import sys

import numpy as np
import pytest

from gpusph.io.snapshot import write_snapshot
from gpusph.physics.kernels import KERNELS, column_kernel_table
from gpusph.render.images import ImageMaker

SIGMA_3 = 8.0 / np.pi  # the cubic spline's 3D normalisation (support radius h)


def cubic_w(u):
    """The cubic spline of Springel's lecture, support radius 1 (written here, not taken from the package)."""
    u = np.asarray(u, dtype=np.float64)
    return np.where(u < 0.5, 1.0 - 6.0 * u ** 2 + 6.0 * u ** 3, np.where(u < 1.0, 2.0 * (1.0 - u) ** 3, 0.0))


def snapshot(pos, h, mass, rho, u, dim=3, lower=(-0.5, -0.5, -0.5), size=(1.0, 1.0, 1.0), periodic=(1, 1, 1),
             time=0.25):
    """A snapshot as ``read_snapshot`` returns it (coordinates in the run's frame)."""
    return {"header": {"Dimension": dim, "Time": time, "BoxSizeVector": np.asarray(size, dtype=np.float64),
                       "BoxOrigin": np.asarray(lower, dtype=np.float64), "Periodic": np.asarray(periodic)},
            "parameters": {"kernel": "cubic"}, "Coordinates": pos, "SmoothingLength": h, "Masses": mass,
            "Density": rho, "InternalEnergy": u, "Velocities": np.zeros_like(pos)}


def clumpy_box(seed=3, n=1500):
    """Particles in the periodic box [-0.5, 0.5)^3 whose h spans a factor 6 (three grid levels), with an
    internal energy varying in x and a density unrelated to the positions: the sums are checked, not SPH."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform(-0.5, 0.5, (n, 3))
    h = 0.06 + 0.3 * (pos[:, 0] + 0.5) ** 2
    return pos, h, rng.uniform(0.5, 1.5, n), rng.uniform(0.8, 2.0, n), 2.0 + np.sin(2 * np.pi * pos[:, 0])


def pixel_centres(extent, shape, plane_axis=None, at=0.0):
    (x0, x1, y0, y1), (height, width) = extent, shape
    xs = x0 + (np.arange(width) + 0.5) * (x1 - x0) / width
    ys = y0 + (np.arange(height) + 0.5) * (y1 - y0) / height
    return np.meshgrid(xs, ys)


def minimum_image(d, box=1.0):
    return d - box * np.round(d / box)


def brute_slice(pos, h, mass, rho, u, extent, shape, at):
    """The z = at slice by brute force: the SPH density and the Shepard-normalised interpolant of u."""
    gx, gy = pixel_centres(extent, shape)
    dx = minimum_image(gx[..., None] - pos[:, 0])
    dy = minimum_image(gy[..., None] - pos[:, 1])
    dz = minimum_image(at - pos[:, 2])
    q = np.sqrt(dx ** 2 + dy ** 2 + dz ** 2) / h
    weight = mass * SIGMA_3 / h ** 3 * cubic_w(q)
    return weight.sum(-1), (weight * u / rho).sum(-1) / (weight / rho).sum(-1)


def column_by_quadrature(q):
    """F(q) = sigma_3 int w(sqrt(q^2 + s^2)) ds by the trapezoid rule on 4001 points per chord."""
    chord = np.sqrt(np.maximum(1.0 - q ** 2, 0.0))
    s = np.linspace(-1.0, 1.0, 4001)[None, :] * chord[:, None]
    return SIGMA_3 * np.trapezoid(cubic_w(np.sqrt(q[:, None] ** 2 + s ** 2)), s, axis=1)


def brute_column(pos, h, mass, u, extent, shape):
    gx, gy = pixel_centres(extent, shape)
    dx = minimum_image(gx[..., None] - pos[:, 0])
    dy = minimum_image(gy[..., None] - pos[:, 1])
    q = np.sqrt(dx ** 2 + dy ** 2) / h
    fine = np.linspace(0.0, 1.0, 4097)  # the quadrature on a fine grid of q, linear between
    shape = np.interp(q, fine, column_by_quadrature(fine), right=0.0)
    weight = mass / h ** 2 * shape
    return weight.sum(-1), (weight * u).sum(-1) / weight.sum(-1)


@pytest.mark.parametrize("name", KERNELS)
def test_column_kernel_holds_a_particles_mass(name):
    """int F(q) 2 pi q dq = 1 for every kernel: a particle's column holds its mass; F vanishes at q = 1."""
    table = column_kernel_table(name, 2049)
    q = np.linspace(0.0, 1.0, 2049)
    assert np.trapezoid(table * 2 * np.pi * q, q) == pytest.approx(1.0, abs=1e-6)
    assert table[-1] == 0.0 and np.all(np.diff(table) <= 1e-12)  # falls monotonically to zero
    if name == "cubic":  # F(0) = sigma_3 * 2 int_0^1 w = 6 / pi
        assert table[0] == pytest.approx(6.0 / np.pi, rel=1e-12)
        assert np.allclose(table[::64], column_by_quadrature(q[::64]), atol=2e-6)


def test_slice_is_the_sph_interpolant_on_every_level(target):
    """A 3D slice through particles whose h spans three grid levels, across the periodic edges: each pixel
    equals the brute-force sum over every particle and its nearest image (f64), on both frameworks."""
    pos, h, mass, rho, u = clumpy_box()
    maker = ImageMaker(snapshot(pos, h, mass, rho, u), *target, precision="f64")
    density = maker.slice("density", axis=2, at=0.3, resolution=24)
    energy = maker.slice("internal_energy", axis=2, at=0.3, resolution=24)
    assert density.extent == (-0.5, 0.5, -0.5, 0.5) and density.values.shape == (24, 24)
    ref_density, ref_energy = brute_slice(pos, h, mass, rho, u, density.extent, (24, 24), 0.3)
    assert np.allclose(density.values, ref_density, rtol=1e-11, atol=0)
    assert np.allclose(energy.values, ref_energy, rtol=1e-11, atol=0)
    # a plane given two periods away is the same plane
    assert np.allclose(maker.slice("density", axis=2, at=2.3, resolution=24).values, ref_density, rtol=1e-8)
    # a region reaching past the periodic box: its images
    zoom = maker.slice("internal_energy", axis=2, at=0.3, resolution=16, region=(0.3, 0.7, -0.6, -0.2))
    assert zoom.extent == (0.3, 0.7, -0.6, -0.2) and zoom.values.shape == (16, 16)
    assert np.allclose(zoom.values, brute_slice(pos, h, mass, rho, u, zoom.extent, (16, 16), 0.3)[1], rtol=1e-11)


def test_column_is_the_line_of_sight_integral(target):
    """A column along z: the column density and the density-weighted mean of u, pixel by pixel against the
    brute-force line-of-sight integral (the kernel integrated by quadrature, not the package's table)."""
    pos, h, mass, rho, u = clumpy_box()
    maker = ImageMaker(snapshot(pos, h, mass, rho, u), *target, precision="f64")
    column = maker.column("density", axis=2, resolution=20)
    mean_u = maker.column("internal_energy", axis=2, resolution=20)
    ref_column, ref_u = brute_column(pos, h, mass, u, column.extent, (20, 20))
    assert np.allclose(column.values, ref_column, rtol=2e-5, atol=0)
    assert np.allclose(mean_u.values, ref_u, rtol=2e-5, atol=0)


def test_uniform_box_column_holds_the_mass_and_the_frameworks_agree(tmp_path):
    """A lattice of density 2 in the periodic box [0, 1)^2 x [0, 2): every pixel's column density is
    rho L_z = 4 (to the lattice's interpolation error), the image's mass is the box's, and a projection along
    the long axis gives the same on both frameworks to round-off (f32)."""
    n_side = 12
    grid = (np.arange(n_side) + 0.5) / n_side
    x, y, z = np.meshgrid(grid, grid, np.concatenate([grid, grid + 1.0]), indexing="ij")
    pos = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    n = len(pos)
    mass = np.full(n, 2.0 * 2.0 / n)
    data = snapshot(pos, np.full(n, 2.5 / n_side), mass, np.full(n, 2.0), np.ones(n), lower=(0, 0, 0),
                    size=(1.0, 1.0, 2.0))
    column = ImageMaker(data, "taichi", "cpu", "f64").column("density", axis=2, resolution=64)
    assert np.allclose(column.values, 4.0, rtol=1e-2)
    pixel_area = 1.0 / 64 ** 2
    assert column.values.sum() * pixel_area == pytest.approx(mass.sum(), rel=1e-3)
    side = {backend: ImageMaker(data, backend, "cpu", "f32").column("density", axis=0, resolution=64).values
            for backend in ("warp", "taichi")}
    assert side["warp"].shape == (64, 32)  # z (2 long) up, y across
    assert np.allclose(side["warp"], side["taichi"], rtol=1e-5)
    assert np.allclose(side["taichi"], 2.0, rtol=1e-2)  # rho L_x


def gpusph(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "gpusph", *args], capture_output=True, text=True, cwd=cwd)


def _write_run(directory, frames=3, dim=2):
    """A run directory of ``frames`` 2D (or 1D) snapshots: a density bump moving in x on a periodic lattice."""
    os.makedirs(directory, exist_ok=True)
    n_side = 24 if dim == 2 else 64
    grid = (np.arange(n_side) + 0.5) / n_side
    if dim == 2:
        x, y = (a.ravel() for a in np.meshgrid(grid, grid, indexing="ij"))
    else:
        x, y = grid, np.zeros(n_side)
    pos = np.column_stack([x, y, np.zeros_like(x)])
    n = len(pos)
    for k in range(frames):
        rho = 1.0 + np.exp(-((x - 0.3 - 0.2 * k) ** 2 + (y - 0.5) ** 2 * (dim == 2)) / 0.01)
        datasets = {"Coordinates": pos, "Velocities": np.zeros_like(pos), "Masses": np.full(n, 1.0 / n),
                    "InternalEnergy": np.ones(n), "Density": rho, "SmoothingLength": np.full(n, 2.0 / n_side),
                    "Entropy": np.ones(n), "Pressure": rho, "ParticleIDs": np.arange(n)}
        write_snapshot(os.path.join(directory, f"snapshot_{k:04d}.hdf5"), time=0.1 * k, box_size=(1.0, 1.0, 0.0),
                       dim=dim, datasets=datasets, attributes={"Periodic": np.array([1, 1, 0][:3], dtype=np.int32)})


def test_render_writes_pngs_and_a_movie_without_a_display(tmp_path):
    """``gpusph render DIR`` draws every snapshot (PNG, axes and colour bar by matplotlib's Agg), ``--movie``
    one MP4 of them whose frames are the snapshots (read back with imageio-ffmpeg); no display is used."""
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    run = tmp_path / "run"
    _write_run(run)
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    result = subprocess.run([sys.executable, "-m", "gpusph", "render", str(run), "--out", str(tmp_path / "png"),
                             "--resolution", "64"], capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stderr
    pngs = sorted(os.listdir(tmp_path / "png"))
    assert pngs == [f"snapshot_{k:04d}_density_slice.png" for k in range(3)]
    for name in pngs:
        with open(tmp_path / "png" / name, "rb") as handle:
            assert handle.read(8) == b"\x89PNG\r\n\x1a\n"
    movie = tmp_path / "run.mp4"
    result = subprocess.run([sys.executable, "-m", "gpusph", "render", str(run), "--movie", str(movie),
                             "--resolution", "48", "--quantity", "pressure"], capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stderr
    reader = imageio_ffmpeg.read_frames(str(movie))
    meta = reader.__next__()
    frames = [np.frombuffer(frame, dtype=np.uint8) for frame in reader]
    assert len(frames) == 3 and tuple(meta["size"]) == (768, 640)
    # the bump moves: consecutive frames differ
    assert all(np.mean(a != b) > 0.01 for a, b in zip(frames, frames[1:]))
    assert not [name for name in os.listdir(tmp_path) if ".tmp-" in name]  # written atomically


def test_render_bad_input_is_one_line_and_exit_2(tmp_path):
    _write_run(tmp_path / "plane", frames=1)
    _write_run(tmp_path / "line", frames=1, dim=1)
    plane = str(tmp_path / "plane" / "snapshot_0000.hdf5")
    cases = [
        (["render", plane, "--quantity", "vorticity"], "unknown quantity"),
        (["render", plane, "--kind", "column"], "needs a 3D run"),
        (["render", plane, "--axis", "w"], "not x, y or z"),
        (["render", plane, "--movie", str(tmp_path / "m.mp4")], "run's directory"),
        (["render", str(tmp_path / "line" / "snapshot_0000.hdf5")], "profiles"),
        (["render", str(tmp_path / "missing.hdf5")], "does not exist"),
        (["render", str(tmp_path / "plane"), "--resolution", "0"], "resolution"),
        (["render", plane, "--region", "0,1,0"], "four numbers"),
        (["render", plane, "--region", "0.5,0.2,0,1"], "is empty"),
        (["render", plane, "--region", "0,1.5,0,1"], "wider than the periodic box"),
    ]
    for args, words in cases:
        result = gpusph(*args)
        assert result.returncode == 2, (args, result.stderr)
        assert words in result.stderr and result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
