"""What a run writes into its snapshots, checked against independent recomputations from the file itself.

A short scene is run with ``out=DIR`` (run_scene, and once through the command line); every snapshot (t = 0,
t_end / 2, t_end) is read back and every dataset is checked by physics, not by comparing it with the writer's
input:

  SmoothingLength, Density, Masses   the smoothing-length constraint V_d h^d rho = N_ngb m_mean (V_d = 2, pi,
                                     4 pi / 3; N_ngb = 4, 15, 48), to the run's h tolerance (1e-10 here)
  Density                            the O(N^2) SPH sum over the file's own Coordinates, Masses and
                                     SmoothingLength with the cubic spline of support h (tests/independent.py)
  Velocities, Masses                 0.5 sum m v^2 and sum m v equal diagnostics.csv's E_kin, px, py, pz of that
                                     time; and Velocities equal sim.particles()["vel"] of the same run redone
                                     from the first snapshot
  InternalEnergy, Entropy, Pressure  u = A rho^(gamma - 1) / (gamma - 1) (and sum m u = E_int), P = A rho^gamma
  Coordinates                        inside the periodic box [lower, lower + BoxSize), zero in unused columns
  ParticleIDs                        a permutation of 0 .. N - 1

Scenes: Sod 1D (n = 160, box [-1, 1)), Gresho 2D (n = 16, [0, 1)^2, Balsara on), Sod 3D on a lattice
(n = 16, a 0.75 x 0.75 cross-section, 2592 particles), 8 to 30 steps each, every h solved to 1e-10.
"""

import os
import subprocess
import sys

import numpy as np
import pytest

from gpusph import Domain, Parameters, Particles, Simulation
from gpusph.io.snapshot import read_snapshot
from gpusph.run import run_scene

from helpers import by_id
import independent

# scene: (dim, n, t_end, settings, box lower corner, the scene's parameters (to redo the run)); every h is solved
# to 1e-10 and verified by a neighbour loop (h_accept = 0), so that the checks below hold to round-off
TIGHT = dict(h_tolerance=1e-10, h_accept=0.0)
SCENES = {
    "sod": (1, 160, 0.04, [], (-1.0, 0.0, 0.0), dict(gamma=1.4)),
    # the cubic spline with constant alpha: the independent reference's kernel and viscosity
    "gresho": (2, 16, 0.04, ["kernel=cubic", "n_neighbours=15", "viscosity_switch=constant", "alpha=1"],
               (0.0, 0.0, 0.0), dict(gamma=5.0 / 3.0, balsara=True)),
    "sod3d": (3, 16, 0.1, ["ic=lattice", "width=12"], (-1.0, 0.0, 0.0), dict(gamma=1.4)),
}


def run_with_snapshots(target, scene, out):
    dim, n, t_end, settings, _, _ = SCENES[scene]
    backend, device = target
    settings = settings + [f"{key}={value}" for key, value in TIGHT.items()]
    summary = run_scene(scene.replace("3d", ""), dim=dim, n=n, backend=backend, device=device, t_end=t_end,
                        snap_every=t_end / 2, out=str(out), settings=settings, progress=False)
    names = sorted(f for f in os.listdir(out) if f.startswith("snapshot_"))
    assert len(names) == 3  # t = 0, t_end / 2, t_end
    return summary, [read_snapshot(os.path.join(out, name)) for name in names], independent.read_diagnostics(
        os.path.join(out, "diagnostics.csv"))


def check_snapshot(snap, log, dim, lower, gamma, n_part, exact_pressure):
    """Every dataset of one snapshot against what the physics says it must be."""
    header = snap["header"]
    assert header["Dimension"] == dim and header["NumPart_ThisFile"][0] == n_part
    pos, vel, mass = snap["Coordinates"], snap["Velocities"], snap["Masses"]
    h, rho, entropy = snap["SmoothingLength"], snap["Density"], snap["Entropy"]
    u, pressure, ids = snap["InternalEnergy"], snap["Pressure"], snap["ParticleIDs"]
    for array in (pos, vel, mass, h, rho, entropy, u, pressure):
        assert len(array) == n_part and np.all(np.isfinite(array))

    # ParticleIDs: a permutation of 0 .. N-1
    np.testing.assert_array_equal(np.sort(ids), np.arange(n_part))
    # Coordinates: inside the periodic box, unused columns zero
    box = np.asarray(header["BoxSizeVector"], dtype=float)
    for axis in range(3):
        if axis < dim:
            assert np.all(pos[:, axis] >= lower[axis]) and np.all(pos[:, axis] < lower[axis] + box[axis])
        else:
            assert box[axis] == 0.0 and np.all(pos[:, axis] == 0.0) and np.all(vel[:, axis] == 0.0)

    # SmoothingLength / Density / Masses: the constraint V_d h^d rho = N_ngb m_mean (h the support radius)
    n_ngb = independent.CUBIC_NEIGHBOURS[dim]
    constraint = independent.UNIT_BALL[dim] * h ** dim * rho / (n_ngb * mass.mean())
    assert np.max(np.abs(constraint - 1)) < 1.01e-10  # the run's h_tolerance

    # Density: the SPH sum over the file's own positions, masses and smoothing lengths (measured 3e-15)
    d = independent.separations(pos, dim, box, (True, True, True))
    summed, _ = independent.density_sum(np.linalg.norm(d, axis=-1), mass, h, dim)
    np.testing.assert_allclose(rho, summed, rtol=1e-12, atol=0)

    # Velocities and Masses against the run log of the same time
    row = log["time"].index(header["Time"])
    assert 0.5 * np.sum(mass * np.sum(vel ** 2, axis=1)) == pytest.approx(log["E_kin"][row], rel=1e-12, abs=1e-300)
    momentum = np.sum(mass[:, None] * vel, axis=0)
    scale = np.sum(mass[:, None] * np.abs(vel)) + 1e-300
    for axis, key in enumerate(("px", "py", "pz")):
        assert abs(momentum[axis] - log[key][row]) <= 1e-12 * scale
    assert mass.sum() == pytest.approx(log["mass"][row], rel=1e-12)

    # the thermodynamic datasets: the equation of state on the file's Entropy and Density
    np.testing.assert_allclose(u, entropy * rho ** (gamma - 1) / (gamma - 1), rtol=1e-12)
    assert np.sum(mass * u) == pytest.approx(log["E_int"][row], rel=1e-12)
    if exact_pressure:  # at t = 0 the entropy the pressure was computed from is the written one
        np.testing.assert_allclose(pressure, entropy * rho ** gamma, rtol=1e-12)
    else:
        # later, P comes from the predicted entropy of the last step, A from its closing kick: they differ by
        # (dA_new - dA_old) dt / 2 where the viscosity heats (measured at Sod's shock 1.9e-4 at most in 1D,
        # 6.0e-4 on the 3D lattice, 1.9e-5 in Gresho's vortex; 0 in undisturbed gas)
        np.testing.assert_allclose(pressure, entropy * rho ** gamma, rtol=2e-3)


def check_run(snapshots, log, scene, target, n_part, steps):
    """Every snapshot of a run, then its velocities against the same run redone from its first snapshot."""
    dim, n, t_end, settings, lower, parameters = SCENES[scene]
    first, snap = snapshots[0], snapshots[-1]
    gamma = float(snap["parameters"]["Gamma"])
    assert gamma == parameters["gamma"]
    assert [s["header"]["Time"] for s in snapshots] == [0.0, t_end / 2, t_end]
    for k, one in enumerate(snapshots):
        check_snapshot(one, log, dim, lower, gamma, n_part, exact_pressure=k == 0)

    # the gas moved: a snapshot of the initial state written again would not do
    vel, ids, h = snap["Velocities"], snap["ParticleIDs"], snap["SmoothingLength"]
    order = np.argsort(ids)
    start_order = np.argsort(first["ParticleIDs"])
    assert np.abs(vel).max() > 1e-2
    assert np.abs(snap["Coordinates"][order] - first["Coordinates"][start_order]).max() > 1e-3 * h.mean()

    # Velocities: the same run redone from the first snapshot (its particles, the scene's parameters)
    start = Particles(pos=first["Coordinates"].astype(float), vel=first["Velocities"].astype(float),
                      mass=first["Masses"].astype(float), entropy=first["Entropy"].astype(float),
                      h=first["SmoothingLength"].astype(float), ids=first["ParticleIDs"].astype(np.int64))
    box = tuple(float(b) for b in snap["header"]["BoxSizeVector"])
    domain = Domain(dim, lower, box, tuple(a < dim for a in range(3)))
    backend, device = target
    sim = Simulation(start, domain, Parameters(**parameters, **TIGHT), backend=backend, device=device)
    sim.run(t_end, output_times=[t_end / 2])
    assert sim.step_count == steps
    again = by_id(sim.particles())
    # measured: identical (the written h satisfies the constraint, so the redone run takes the same h and the
    # same sums); the bounds allow round-off
    np.testing.assert_allclose(vel[order], again["vel"], rtol=0, atol=1e-12 * np.abs(vel).max())
    np.testing.assert_allclose(snap["Coordinates"][order], again["pos"], rtol=0, atol=1e-12 * h.mean())
    np.testing.assert_allclose(h[order], again["h"], rtol=1e-12)


@pytest.mark.parametrize("scene", list(SCENES))
def test_snapshot_datasets_are_the_physics(target, tmp_path, scene):
    summary, snapshots, log = run_with_snapshots(target, scene, tmp_path)
    check_run(snapshots, log, scene, target, summary["n_particles"], summary["steps"])


def test_cli_writes_the_same_physics(target, tmp_path):
    """The command line's snapshots (Sod 1D, n = 160: 180 particles), checked the same way."""
    import gpusph

    backend, device = target
    dim, n, t_end, settings, _, _ = SCENES["sod"]
    command = [sys.executable, "-m", "gpusph", "run", "sod", "--dim", str(dim), "--n", str(n), "--t-end", str(t_end),
               "--snap-every", str(t_end / 2), "--out", str(tmp_path), "--backend", backend, "--device", device,
               "--quiet"] + [f"--set={key}={value}" for key, value in TIGHT.items()]
    root = os.path.dirname(os.path.dirname(os.path.abspath(gpusph.__file__)))
    # this checkout first, then whatever path the caller's frameworks came from (wheels staged off-index)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH")) if p)}
    done = subprocess.run(command, capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    names = sorted(f for f in os.listdir(tmp_path) if f.startswith("snapshot_"))
    snapshots = [read_snapshot(os.path.join(tmp_path, name)) for name in names]
    log = independent.read_diagnostics(os.path.join(tmp_path, "diagnostics.csv"))
    assert len(snapshots) == 3
    check_run(snapshots, log, "sod", target, 180, len(log["step"]) - 1)
