"""Off-screen pyvista render of particles coloured by a field (works without a display)."""

from __future__ import annotations

import os

import numpy as np

from ..io.diagnostics import atomic_path


def render_particles(positions: np.ndarray, values: np.ndarray, path: str, label: str = "density",
                     window_size=(1000, 600), point_size: float = 6.0, clim=None, camera=None) -> str:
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
