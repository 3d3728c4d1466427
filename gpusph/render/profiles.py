"""Profile plots of particle data against a reference solution (matplotlib, Agg)."""

from __future__ import annotations

import numpy as np

from ..io.diagnostics import atomic_path


def plot_profiles(x: np.ndarray, fields: dict, reference_x: np.ndarray, reference: dict, path: str,
                  title: str = "", xlabel: str = "x", xlim=None) -> str:
    """One panel per field: particles as dots, the reference as a line; written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(fields)
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 3.6), constrained_layout=True)
    for ax, name in zip(np.atleast_1d(axes), names):
        ax.plot(x, fields[name], ".", ms=2, color="tab:blue", label="gpusph")
        if name in reference:
            ax.plot(reference_x, reference[name], "-", lw=1.2, color="black", label="exact")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(name)
        if xlim:
            ax.set_xlim(*xlim)
    np.atleast_1d(axes)[0].legend(loc="best", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return path
