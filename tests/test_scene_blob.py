"""The blob test (Agertz et al. 2007): the surviving cloud fraction, at t = 0 and after a short run.

A small configuration: n = 6 cloud particles per radius, the box cut to 6 R x 6 R x 12 R with the cloud 3 R
from the upstream face (SMALL_BOX: 8,902 particles, 790 in the cloud, n = 5.75 per radius after rounding the box
to whole 8^3 glass tiles; the scene's default box holds 67k), run to t = 0.5 tau_KH (122 steps; 115 with
conduction). Measured on the 2-core CPU machine (f64; Warp and Taichi agree to all printed digits -- the
fractions are counts of particles):

    t = 0:           surviving_fraction 0.882278 (the cloud's edge particles have SPH densities below
                     0.64 rho_cloud); pressure balance: median P 0.9594 in the cloud, 0.9948 outside (exact 1:
                     the glass's SPH density), median u outside / inside 10.146 (exact chi = 10)
    t = 0.5 tau_KH:  standard SPH:      surviving_fraction 0.751899 (relative 0.8522), cloud_velocity 0.26898
                     conduction=true:   surviving_fraction 0.535443 (relative 0.6069), cloud_velocity 0.3158

Bounds: the fractions are counts of particles (1/790 each), deterministic on both backends (a 1e-13 perturbation
of the initial positions changes no count); there is no analytic value at 0.5 tau_KH, so they are windows of
+-0.01 (8 particles, 1.3%) about the measurements, the velocity +-0.005 (2%) (alpha = 0.8 instead of 1 moves
them by 0.014 and 0.006); at t = 0, the pressure balance and the temperature contrast against their exact values
within 1.1x the measured deviation. The conduction run must keep at least 0.1 less of the cloud than the standard
run (measured 0.216 less) -- the issue's "done" criterion for this scene ("the blob loses mass faster with
conduction than without"), here at this low resolution (the demo shows it at n = 6 in the full box: 0.18 against
0.49 at 1 tau_KH).
Run time per target (Taichi / Warp, CPU): t = 0 1.6 / 0.7 s, each 0.5 tau_KH run 7 / 10-13 s.
"""

import functools
import math
import os

import numpy as np
import pytest

from gpusph.errors import UserError
from gpusph.io.snapshot import read_snapshot
from gpusph.run import build_scene, run_scene

SMALL_BOX = ["box_x=6", "box_y=6", "box_z=12", "cloud_z=3"]
N = 6


@functools.lru_cache(maxsize=None)
def blob(backend, device, t_end_kh, conduction=False):
    settings = SMALL_BOX + [f"t_end_kh={t_end_kh}", f"conduction={str(conduction).lower()}"]
    summary = run_scene("blob", dim=3, n=N, backend=backend, device=device, progress=False, settings=settings)
    return summary["metrics"], summary["n_particles"], summary["time"]


def test_time_scales_follow_agertz():
    setup, _, _, _ = build_scene("blob", 3, 4)
    v_wind = 2.7 * math.sqrt(5.0 / 3.0)  # Mach 2.7 in the ambient gas (rho = P = 1, gamma = 5/3)
    t_cs = 2.0 * math.sqrt(10.0) / v_wind  # t_cs = 2 R chi^(1/2) / v_wind, tau_KH = 1.6 t_cs
    assert setup.info["t_cs"] == pytest.approx(t_cs, rel=1e-14)
    assert setup.info["tau_kh"] == pytest.approx(1.6 * t_cs, rel=1e-14)
    assert setup.t_end == pytest.approx(4.0 * 1.6 * t_cs, rel=1e-14)
    p = setup.particles
    n_cloud = setup.info["n_cloud"]
    assert (p.mass == p.mass[0]).all()  # equal masses
    assert (p.vel[:n_cloud] == 0).all() and p.vel[n_cloud:, 2] == pytest.approx(v_wind, rel=1e-14)
    # the cloud holds ~ chi (4 pi / 3) R^3 of mass (glass noise at the sphere's surface)
    assert setup.info["cloud_mass"] == pytest.approx(10.0 * 4.0 * math.pi / 3.0, rel=0.05)


def test_initial_state(target, tmp_path):
    """The cloud in pressure balance with the wind and chi = 10 times colder, as the engine sees it at t = 0."""
    backend, device = target
    summary = run_scene("blob", dim=3, n=N, backend=backend, device=device, t_end=0.0, progress=False,
                        settings=SMALL_BOX, out=str(tmp_path))
    m = summary["metrics"]
    assert m["surviving_fraction"] == pytest.approx(0.882278, abs=0.002)
    snap = read_snapshot(os.path.join(tmp_path, "snapshot_0000.hdf5"))
    cloud, ambient = snap["Density"] > 5.0, snap["Density"] < 2.0  # rho 10 and 1, smoothed at the surface
    assert cloud.sum() > 700 and ambient.sum() > 8000
    pressure, u = snap["Pressure"], snap["InternalEnergy"]
    # exact: P = 1 on both sides (the SPH density of the glass: -4.1% in the small cloud, -0.5% outside)
    assert abs(np.median(pressure[cloud]) - 1.0) <= 1.1 * 0.0406
    assert abs(np.median(pressure[ambient]) - 1.0) <= 1.1 * 0.0052
    # exact: u_ambient / u_cloud = chi = 10 (equal pressures, density contrast 10)
    assert abs(np.median(u[ambient]) / np.median(u[cloud]) - 10.0) <= 1.1 * 0.146


def test_short_run_within_measured_bounds(target):
    m, n_particles, time = blob(*target, 0.5)
    assert time == pytest.approx(0.5 * m["tau_kh"], rel=1e-12)
    assert abs(m["surviving_fraction"] - 0.751899) <= 0.01
    assert abs(m["cloud_velocity"] - 0.26898) <= 0.005


def test_conduction_loses_more_mass(target):
    standard, _, _ = blob(*target, 0.5)
    conduction, _, _ = blob(*target, 0.5, True)
    assert abs(conduction["surviving_fraction"] - 0.535443) <= 0.01
    assert abs(conduction["cloud_velocity"] - 0.31575) <= 0.005
    assert conduction["surviving_fraction"] < standard["surviving_fraction"] - 0.1
    assert conduction["surviving_fraction_relative"] < standard["surviving_fraction_relative"] - 0.1


@pytest.mark.parametrize("setting, message", [
    ("chi=1", "chi"), ("chi=0.5", "chi"), ("mach=0", "mach"), ("mach=-2", "mach"), ("box_x=2", "box_x"),
    ("cloud_z=0.5", "cloud_z"), ("cloud_z=29.5", "cloud_z"), ("ic=random", "ic"), ("radius=0", "radius"),
    ("glass_tile=2", "glass_tile"),
])
def test_bad_settings_are_user_errors(setting, message):
    with pytest.raises(UserError, match=message):
        build_scene("blob", 3, 4, [setting])


def test_blob_is_3d_only():
    with pytest.raises(UserError):
        build_scene("blob", 2, 4)
