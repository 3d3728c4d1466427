"""Off-screen pyvista render of particles coloured by a field (works without a display)."""

from __future__ import annotations

import os

import numpy as np

from ..io.diagnostics import atomic_path


def point_size_from_h(positions: np.ndarray, h, window_size) -> float:
    """Points about one particle spacing wide on screen: the median h (the kernel's support radius, about twice
    the spacing at the default neighbour numbers) over the extent, in pixels of the window's narrower side."""
    extent = float(np.max(np.ptp(np.asarray(positions, dtype=np.float64), axis=0)))
    if not extent > 0:
        return 6.0
    return float(np.clip(0.5 * float(np.median(h)) / extent * min(window_size), 1.0, 40.0))


def render_particles(positions: np.ndarray, values: np.ndarray, path: str, label: str = "density",
                     window_size=(1000, 600), point_size: float | None = None, clim=None, camera=None,
                     h=None) -> str:
    """The particles as points coloured by ``values``, off-screen (EGL without a display), written atomically.
    ``point_size`` in pixels; without it, from the smoothing lengths ``h`` (``point_size_from_h``), else 6."""
    if point_size is None:
        point_size = point_size_from_h(positions, h, window_size) if h is not None else 6.0
    os.environ.setdefault("PYVISTA_OFF_SCREEN", "true")
    if not os.environ.get("DISPLAY"):
        # no X server: VTK would first try one ("bad X server connection") before rendering off-screen;
        # EGL renders without it (set VTK_DEFAULT_OPENGL_WINDOW to choose another, e.g. vtkOSOpenGLRenderWindow)
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    pv.OFF_SCREEN = True
    cloud = pv.PolyData(np.ascontiguousarray(positions, dtype=np.float64))
    cloud[label] = np.asarray(values, dtype=np.float64)
    plotter = pv.Plotter(off_screen=True, window_size=window_size)
    plotter.set_background("white")
    plotter.add_mesh(cloud, scalars=label, cmap="viridis", render_points_as_spheres=True, point_size=point_size,
                     clim=clim, scalar_bar_args={"title": label, "color": "black"})
    if camera == "xy":
        plotter.view_xy()
    else:
        plotter.view_isometric()
    with atomic_path(path) as tmp:
        plotter.screenshot(tmp)
    plotter.close()
    return path
