"""The conservation history of a run from its ``diagnostics.csv`` (matplotlib, Agg): the energies, the total
energy's relative change and the momentum's drift against time, and the particles active in each step."""

from __future__ import annotations

import math
import os

import numpy as np

from ..errors import UserError
from ..io.diagnostics import atomic_path, read_diagnostics

HISTORY_NAME = "conservation.png"


def plot_history(directory: str, path: str | None = None) -> str:
    """Draw ``directory/diagnostics.csv`` into ``path`` (default ``directory/conservation.png``), atomically."""
    source = os.path.join(directory, "diagnostics.csv")
    if not os.path.exists(source):
        raise UserError(f"plot: no diagnostics.csv in {directory} (give a run's output directory)")
    try:
        columns = read_diagnostics(source)
    except (ValueError, KeyError) as error:
        raise UserError(f"plot: {source} cannot be read ({error})") from None
    if len(columns.get("time", [])) < 1:
        raise UserError(f"plot: {source} has no rows")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.asarray(columns["time"])
    e_tot = np.asarray(columns["E_tot"])
    scale = max(abs(e_tot[0]), 1e-300)
    momentum = np.stack([columns[k] for k in ("px", "py", "pz")], axis=1)
    m_scale = math.sqrt(2.0 * columns["mass"][0] * scale)
    fig, axes = plt.subplots(1, 3, figsize=(13.0, 3.6), constrained_layout=True)
    for key, colour in (("E_kin", "tab:red"), ("E_int", "tab:blue"), ("E_pot", "tab:green"), ("E_tot", "black")):
        if key in columns and (key != "E_pot" or np.any(np.asarray(columns[key]) != 0)):
            axes[0].plot(t, columns[key], "-", color=colour, lw=1.2, label=key)
    axes[0].set_xlabel("t")
    axes[0].set_ylabel("energy")
    axes[0].legend(fontsize=8)
    error = (e_tot - e_tot[0]) / scale
    active = np.asarray(columns.get("active", np.zeros_like(t)))
    synchronised = active == active.max() if active.max() > 0 else np.ones(len(t), dtype=bool)
    if not synchronised.all():  # individual time steps: between synchronisation points E holds predicted values
        axes[1].plot(t, error, "-", color="0.75", lw=0.8, label="every sub-step (predicted states)")
        axes[1].plot(t[synchronised], error[synchronised], "o-", color="black", ms=3, lw=1.2,
                     label="every particle active")
        axes[1].legend(fontsize=8)
    else:
        axes[1].plot(t, error, "-", color="black", lw=1.2)
    axes[1].set_xlabel("t")
    axes[1].set_ylabel("(E_tot - E_tot(0)) / |E_tot(0)|")
    drift = np.linalg.norm(momentum - momentum[0], axis=1) / m_scale
    moved = drift > 0  # the first row, and any row equal to it, has none to draw on a log axis
    axes[2].semilogy(t[moved], drift[moved], "-", color="tab:purple", lw=1.2, label="|P - P(0)| / sqrt(2 M E)")
    axes[2].set_xlabel("t")
    axes[2].legend(fontsize=8)
    if "active" in columns and len(t) > 1:
        twin = axes[2].twinx()
        twin.plot(t, columns["active"], ".", ms=1.5, color="tab:gray")
        twin.set_ylabel("active particles", color="tab:gray")
    fig.suptitle(f"{os.path.basename(os.path.normpath(directory))}: {len(t) - 1} steps to t = {t[-1]:.4g}",
                 fontsize=10)
    path = path or os.path.join(directory, HISTORY_NAME)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return path
