"""SPH-interpolated images of a snapshot: slices and column projections on a pixel grid, computed by a backend.

The pixels are ``gpusph.source.images``' gather (each pixel the particles whose kernel reaches it) over the
same hash grid the passes walk, on the backend and device asked for. A slice of a 3D run keeps the particles
whose kernel cuts its plane; a column projects the particles onto the image plane and walks a 2D grid of them,
each weighing its kernel integrated along the line of sight. A 2D run's image is a slice of its plane; a 1D
run has profiles (``gpusph.render.profiles``), no images. ``draw_image`` and ``write_movie`` turn images into
a PNG (axes, colour bar, time, log scale) and an MP4 (imageio-ffmpeg), written atomically.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import backends as backends_pkg
from ..configuration import KernelConfig, Launches, compile_launches, reorder_templates
from ..errors import UserError
from ..grid import Domain, HashGrid, level_count
from ..io.diagnostics import atomic_path
from ..io.snapshot import read_snapshot
from ..physics.kernels import KERNELS, column_kernel_table
from ..simulation import Parameters, ParameterRows
from ..source import fields as table

AXES = "xyz"
SLICE, COLUMN = "slice", "column"
# what an image can show: the name on the command line -> (the snapshot's dataset, a component or None)
QUANTITIES = {"density": ("Density", None), "internal_energy": ("InternalEnergy", None),
              "pressure": ("Pressure", None), "entropy": ("Entropy", None), "h": ("SmoothingLength", None),
              "speed": ("Velocities", "norm"), "vx": ("Velocities", 0), "vy": ("Velocities", 1),
              "vz": ("Velocities", 2), "alpha": ("ViscosityParameters", None)}
LABELS = {"density": "density", "internal_energy": "internal energy u", "pressure": "pressure P",
          "entropy": "entropic function A", "h": "smoothing length h", "speed": "|v|", "vx": "v_x", "vy": "v_y",
          "vz": "v_z", "alpha": "viscosity alpha"}

LOG_DECADES = 4  # a log scale shows this many decades under the maximum at most


@dataclass
class Image:
    """Pixels (rows along the image's vertical axis, lowest first) and where they lie: ``extent`` (left,
    right, bottom, top) in the run's coordinates along ``axes`` (horizontal, vertical)."""

    values: np.ndarray
    extent: tuple[float, float, float, float]
    axes: tuple[str, str]
    quantity: str
    kind: str  # slice | column
    time: float
    where: str  # the slice's plane or the column's line of sight, in words

    @property
    def label(self) -> str:
        name = LABELS.get(self.quantity, self.quantity)
        if self.kind == COLUMN:
            return "column density" if self.quantity == "density" else f"density-weighted {name}"
        return name


def _quantity(data: dict, name: str) -> np.ndarray:
    if name not in QUANTITIES:
        raise UserError(f"render: unknown quantity '{name}' (choose from {', '.join(QUANTITIES)})")
    dataset, component = QUANTITIES[name]
    if dataset not in data:
        raise UserError(f"render: the snapshot has no {dataset} (for '{name}')")
    values = np.asarray(data[dataset], dtype=np.float64)
    if component == "norm":
        return np.sqrt(np.sum(values * values, axis=1))
    return values[:, component] if component is not None else values


class ImageMaker:
    """Images of one snapshot (a path or a ``read_snapshot`` dict) on a backend, device and precision."""

    def __init__(self, snapshot, backend: str | None = None, device: str | None = None, precision: str = "f64"):
        self.data = data = read_snapshot(snapshot) if not isinstance(snapshot, dict) else snapshot
        header, parameters = data["header"], data.get("parameters", {})
        self.dim = int(header.get("Dimension", 3))
        self.time = float(header.get("Time", 0.0))
        box = np.asarray(header.get("BoxSizeVector", [header.get("BoxSize", 1.0)] * 3), dtype=np.float64)
        self.periodic = tuple(bool(p) and a < self.dim for a, p in
                              enumerate(np.asarray(header.get("Periodic", [1, 1, 1])).ravel()[:3]))
        self.lower = np.asarray(header.get("BoxOrigin", np.zeros(3)), dtype=np.float64)
        self.size = box
        self.kernel = str(parameters.get("kernel", parameters.get("Kernel", "cubic"))).split()[0]
        if self.kernel not in KERNELS:
            self.kernel = "cubic"
        self.pos = np.asarray(data["Coordinates"], dtype=np.float64)
        self.h = np.asarray(data["SmoothingLength"], dtype=np.float64)
        self.mass = np.asarray(data["Masses"], dtype=np.float64)
        self.rho = np.asarray(data["Density"], dtype=np.float64)
        self._backend_choice = (backend, device, precision)  # made at the first image: bad input says so first

    # ------------------------------------------------------------------ geometry
    def _span(self, axis: int) -> tuple[float, float]:
        """The extent of an image along ``axis``: the periodic box, else the particles and their kernels."""
        if self.periodic[axis]:
            return float(self.lower[axis]), float(self.lower[axis] + self.size[axis])
        return float(np.min(self.pos[:, axis] - self.h)), float(np.max(self.pos[:, axis] + self.h))

    def _image_axes(self, axis: int) -> tuple[int, int]:
        if self.dim == 1:
            raise UserError("render: a 1D run has profiles, not images (gpusph run writes them)")
        if self.dim == 2:
            if axis != 2:
                raise UserError("render: a 2D run's image is its plane (axis z)")
            return 0, 1
        if axis not in (0, 1, 2):
            raise UserError(f"render: no axis {axis} (x, y or z)")
        return tuple(a for a in range(3) if a != axis)

    # ------------------------------------------------------------------ images
    def slice(self, quantity: str = "density", axis: int = 2, at: float | None = None,
              resolution: int = 512, region=None) -> Image:
        """The SPH interpolant on the plane ``axis`` = ``at`` (default: the middle), Shepard-normalised; the
        density is the SPH density there. A 2D run: its plane. ``region`` (left, right, bottom, top) in the
        image's axes: a part of the plane (default: the box, or the particles' extent on open axes)."""
        a, b = self._image_axes(axis)
        values = _quantity(self.data, quantity)
        resolution = resolution_of(resolution)
        keep = slice(None)
        plane = np.zeros(3)
        where = "of the run's plane"
        if self.dim == 3:
            lo, hi = (self.lower[axis], self.lower[axis] + self.size[axis]) if self.periodic[axis] else \
                (self.pos[:, axis].min(), self.pos[:, axis].max())
            at = 0.5 * (lo + hi) if at is None else float(at)
            if self.periodic[axis]:  # the plane's image inside the box
                at = lo + (at - lo) % self.size[axis]
            offset = self.pos[:, axis] - at
            if self.periodic[axis]:
                offset -= self.size[axis] * np.round(offset / self.size[axis])
            keep = np.abs(offset) < self.h  # the particles whose kernel cuts the plane
            if not np.any(keep):
                raise UserError(f"render: no particle's kernel reaches the plane {AXES[axis]} = {at:g}")
            plane[axis] = at
            where = f"{AXES[axis]} = {at:.4g}"
        quantity_values = values[keep] / self.rho[keep]
        extent = self._extent(a, b, region)
        sums = self._pixels(self.dim, self.pos[keep], self.h[keep], self.mass[keep], self.rho[keep],
                            quantity_values, (a, b), plane, resolution, extent, column=False)
        if quantity == "density":
            image = sums[..., 2]
        else:
            with np.errstate(invalid="ignore", divide="ignore"):
                image = np.where(sums[..., 1] > 0, sums[..., 0] / sums[..., 1], np.nan)
        return Image(image, extent, (AXES[a], AXES[b]), quantity, SLICE, self.time, where)

    def column(self, quantity: str = "density", axis: int = 2, resolution: int = 512, region=None) -> Image:
        """Along the line of sight ``axis``: the column density int rho dl, or the density-weighted mean of
        another quantity (yt's weighted projection). 3D runs only. ``region`` as for a slice."""
        if self.dim != 3:
            raise UserError(f"render: a column needs a 3D run (this one is {self.dim}D: draw a slice)")
        a, b = self._image_axes(axis)
        values = _quantity(self.data, quantity)
        resolution = resolution_of(resolution)
        flat = np.zeros_like(self.pos)
        flat[:, 0], flat[:, 1] = self.pos[:, a], self.pos[:, b]
        extent = self._extent(a, b, region)
        sums = self._pixels(2, flat, self.h, self.mass, self.rho, values, (a, b), np.zeros(3), resolution,
                            extent, column=True)
        if quantity == "density":
            image = sums[..., 2]
        else:
            with np.errstate(invalid="ignore", divide="ignore"):
                image = np.where(sums[..., 2] > 0, sums[..., 0] / sums[..., 2], np.nan)
        return Image(image, extent, (AXES[a], AXES[b]), quantity, COLUMN, self.time,
                     f"along {AXES[axis]}")

    def _extent(self, a: int, b: int, region=None) -> tuple[float, float, float, float]:
        """The image's (left, right, bottom, top): ``region``, checked, else the spans of its two axes. On a
        periodic axis a region may reach past the box (its images are drawn)."""
        if region is None:
            return (*self._span(a), *self._span(b))
        try:
            left, right, bottom, top = (float(v) for v in region)
        except (TypeError, ValueError):
            raise UserError("render: a region is left,right,bottom,top (four numbers)") from None
        if not (right > left and top > bottom and all(np.isfinite([left, right, bottom, top]))):
            raise UserError(f"render: the region {left:g},{right:g},{bottom:g},{top:g} is empty")
        for axis, lo, hi in ((a, left, right), (b, bottom, top)):
            if self.periodic[axis] and hi - lo > self.size[axis] * (1 + 1e-12):
                raise UserError(f"render: the region is wider than the periodic box along {AXES[axis]}")
        return left, right, bottom, top

    def _pixels(self, dim: int, pos, h, mass, rho, quantity, axes: tuple[int, int], plane, resolution: int,
                extent, column: bool) -> np.ndarray:
        """The three sums of ``source.images`` for every pixel, as (height, width, 3): the particles given
        (in a 2D column: projected, their image axes as x and y) on a grid of ``dim`` dimensions."""
        a, b = axes
        u0, u1, v0, v1 = extent
        longest = max(u1 - u0, v1 - v0)
        width = max(1, round(resolution * (u1 - u0) / longest))
        height = max(1, round(resolution * (v1 - v0) / longest))
        step_u, step_v, origin = np.zeros(3), np.zeros(3), np.array(plane, dtype=np.float64)
        # where the pixels lie in the grid's coordinates: the run's (a slice), the image plane's (a column)
        grid_a, grid_b = (0, 1) if column else (a, b)
        step_u[grid_a], step_v[grid_b] = (u1 - u0) / width, (v1 - v0) / height
        origin[grid_a], origin[grid_b] = u0, v0
        if column:
            periodic = (self.periodic[a], self.periodic[b], False)
            domain = Domain(2, (self.lower[a], self.lower[b]), (self.size[a], self.size[b]), periodic[:2])
        else:
            periodic = tuple(self.periodic)
            domain = Domain(dim, tuple(self.lower[:dim]), tuple(self.size[:dim]), periodic[:dim])
        be = backends_pkg.make_backend(*self._backend_choice)
        return _gather_pixels(be, self.kernel, domain, pos, h, mass, rho, quantity, origin, step_u,
                              step_v, width, height, column)


def _gather_pixels(be, kernel: str, domain: Domain, pos, h, mass, rho, quantity, origin, step_u, step_v,
                   width: int, height: int, column: bool) -> np.ndarray:
    """Build the hash grid over the particles and launch ``image_pixels`` for every pixel."""
    n = len(pos)
    levels = level_count(float(np.max(h)), float(np.min(h)), table.MAX_LEVELS)
    config = KernelConfig(dim=domain.dim, periodic=domain.periodic, kernel=kernel, images=True,
                          grid_levels=levels > 1)
    arrays: dict = {}
    launches = Launches(compile_launches(be, config), arrays)
    for name, values in (("pos", pos), ("h", h), ("mass", mass), ("rho", rho), ("quantity", quantity)):
        arrays[name] = be.from_numpy(table.FIELDS[name].kind, np.asarray(values, dtype=np.float64))
    arrays["grid_level"] = be.array(table.INT, n if levels > 1 else 1)
    arrays["ids"] = be.from_numpy(table.INT, np.arange(n))  # the cells' order: the particles' as given (one build)
    arrays["column_kernel"] = be.from_numpy(table.REAL, column_kernel_table(kernel, table.COLUMN_ENTRIES))
    arrays["pixels"] = be.array(table.VEC, width * height)
    rows = ParameterRows(be, arrays)
    rows.set(box_x=[s if s > 0 else 1.0 for s in domain.size], image_origin=origin, image_step_u=step_u,
             image_step_v=step_v)
    rows.set_int(n=n, image_width=width, image_column=int(column), cell_test=1)  # pixels have h_i = 0
    rows.allocate()
    carried = {name: table.FIELDS[name].kind for name in ("pos", "h", "mass", "rho", "quantity")}
    grid = HashGrid(domain, be, launches, arrays, carried, n, Parameters().cells_per_h, reorder_templates(config))
    positions = np.asarray(pos, dtype=np.float64)
    grid.build(float(np.max(h)), (positions.min(axis=0), positions.max(axis=0)), rows, levels)
    grid.refresh_h_max()
    launches("image_pixels", width * height)
    return be.to_numpy(arrays["pixels"]).astype(np.float64).reshape(height, width, 3)


# ------------------------------------------------------------------------------------------------ pictures
def _figure(image: Image, log: bool | None, limits=None, title: str = ""):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm, Normalize

    values = image.values
    lo, hi = limits if limits else value_range(values)
    if log is None:
        log = wants_log(values if limits is None else np.array(limits))
    if log:  # at most LOG_DECADES under the maximum: a kernel's far tail (and an open box's empty 0) below it
        lo = max(lo, hi * 10.0 ** -LOG_DECADES) if hi > 0 else 1e-30
    norm = LogNorm(lo, max(hi, lo * (1 + 1e-12))) if log else Normalize(lo, hi if hi > lo else lo + 1)
    cmap = matplotlib.colormaps["magma"].copy()
    cmap.set_under(cmap(0.0))
    cmap.set_bad(cmap(0.0))
    width, height = image.extent[1] - image.extent[0], image.extent[3] - image.extent[2]
    aspect = height / width if width > 0 else 1.0
    fig, ax = plt.subplots(figsize=(6.4, max(2.4, min(6.4, 5.4 * aspect + 1.0))), constrained_layout=True)
    shown = ax.imshow(values, origin="lower", extent=image.extent, norm=norm, cmap=cmap, interpolation="nearest")
    ax.set_xlabel(image.axes[0])
    ax.set_ylabel(image.axes[1])
    ax.set_title(title or f"{image.label}, {image.kind} {image.where}, t = {image.time:.4g}", fontsize=10)
    fig.colorbar(shown, ax=ax, label=image.label + (" (log)" if log else ""), shrink=0.9)
    return fig


def value_range(values: np.ndarray) -> tuple[float, float]:
    finite = values[np.isfinite(values)]
    return (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)


def wants_log(values: np.ndarray) -> bool:
    """A quantity that is never negative and whose positive values span more than a factor 20 is drawn on a
    log scale (zeros, the empty pixels of an open box, below it)."""
    finite = values[np.isfinite(values)]
    positive = finite[finite > 0]
    return bool(positive.size and np.all(finite >= 0) and positive.max() > 20 * positive.min())


def draw_image(image: Image, path: str, log: bool | None = None, limits=None, title: str = "") -> str:
    """The image as a PNG with axes, colour bar and time (log scale: ``log``, or where the values span more
    than a factor 20), written atomically."""
    import matplotlib.pyplot as plt

    fig = _figure(image, log, limits, title)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return path


MOVIE_SIZE = (768, 640)  # pixels of a movie's frame (multiples of 16, as H.264 encoders want)


def write_movie(images: list[Image], path: str, fps: float = 8.0, log: bool | None = None) -> str:
    """The images as an MP4 (H.264 through imageio-ffmpeg), one frame each, on one colour scale (the range
    of all frames), written atomically."""
    if not images:
        raise UserError("render: no snapshots for a movie")
    try:
        import imageio_ffmpeg
    except ImportError:
        raise UserError("render: a movie needs imageio-ffmpeg (pip install imageio-ffmpeg)") from None
    import matplotlib.pyplot as plt

    every = np.concatenate([im.values.ravel() for im in images])
    limits = value_range(every)
    if log is None:
        log = wants_log(every)
    if log:  # one scale for every frame
        limits = (max(limits[0], limits[1] * 10.0 ** -LOG_DECADES), limits[1])
    dpi = 100
    with atomic_path(path) as tmp:
        writer = imageio_ffmpeg.write_frames(tmp, MOVIE_SIZE, fps=fps, quality=7, macro_block_size=16)
        writer.send(None)
        try:
            for image in images:
                fig = _figure(image, log, limits)
                fig.set_size_inches(MOVIE_SIZE[0] / dpi, MOVIE_SIZE[1] / dpi)
                fig.set_dpi(dpi)
                fig.canvas.draw()
                frame = np.asarray(fig.canvas.buffer_rgba())[..., :3]
                plt.close(fig)
                writer.send(np.ascontiguousarray(frame))
        finally:
            writer.close()
    return path


def image_of(maker: ImageMaker, kind: str, quantity: str, axis: int, at: float | None, resolution: int,
             region=None) -> Image:
    """One image of a snapshot: ``kind`` slice or column."""
    if kind == COLUMN:
        return maker.column(quantity, axis, resolution, region)
    return maker.slice(quantity, axis, at, resolution, region)


def resolution_of(text) -> int:
    value = int(text)
    if not 1 <= value <= 1 << 14:
        raise UserError(f"render: resolution {value} is outside 1..16384")
    return value


def axis_of(text: str) -> int:
    if text not in AXES:
        raise UserError(f"render: axis '{text}' is not x, y or z")
    return AXES.index(text)
