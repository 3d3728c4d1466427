"""The Sod shock tube against the exact Riemann solution: bounds measured and stated, and convergence.

Measured (f64, this code, both backends agree to 1e-13): particle-mean L1 over |x| < 0.4 at t = 0.2

    1D n =  320: rho 6.51e-3   v 1.29e-2   P 8.30e-3
    1D n =  640: rho 3.24e-3   v 6.49e-3   P 4.12e-3
    1D n = 1280: rho 1.62e-3   v 3.26e-3   P 2.07e-3   (PySPH's closest scheme: rho 2.2e-3)
    3D n =   32: rho 2.25e-2   v 4.26e-2   P 2.70e-2   (glass)
    3D n =   64: rho 1.37e-2   v 2.83e-2   P 1.69e-2   (glass)

The L1 errors are deterministic (Warp and Taichi agree to 1e-13, f32 to 1e-4): the bounds are two-sided windows
of +-2% (1D) and +-3% (3D glass) about these measurements (the exact L1 is 0; they cannot see a reference shock
1% too fast: no particle lies in the 0.0035 it moves, tests/test_check_riemann.py checks the solver). The energy
error (exact: 0) is bounded by 1.2x its measured value (1D n = 640: -2.29e-6, 3D n = 32: 1.37e-5, Toro 3:
2.10e-5), the first-order convergence by a window about the ratio 2 it predicts for a doubled n (measured 2.01,
1.99, 2.01).
"""

import numpy as np
import pytest

from gpusph.errors import UserError
from gpusph.run import run_scene

MEASURED = {  # L1 rho, v, P (f64)
    (1, 320): (6.5077e-3, 1.28896e-2, 8.2952e-3),
    (1, 640): (3.2370e-3, 6.4916e-3, 4.1194e-3),
    (1, 1280): (1.6218e-3, 3.2613e-3, 2.0637e-3),
    (3, 32): (2.2459e-2, 4.2616e-2, 2.7015e-2),
    (3, 64): (1.3743e-2, 2.8263e-2, 1.6912e-2),
}
WINDOW = {1: 0.02, 3: 0.03}
BOUNDS = {key: tuple((1 - WINDOW[key[0]]) * v for v in values) + tuple((1 + WINDOW[key[0]]) * v for v in values)
          for key, values in MEASURED.items()}


def sod_metrics(target, dim, n, precision="f64"):
    backend, device = target
    summary = run_scene("sod", dim=dim, n=n, backend=backend, device=device, precision=precision, progress=False)
    return summary["metrics"], summary


def assert_within(metrics, bounds):
    """bounds: (upper rho, v, P) or (lower rho, v, P, upper rho, v, P)."""
    lower, upper = (bounds[:3], bounds[3:]) if len(bounds) == 6 else ((0.0, 0.0, 0.0), bounds)
    for key, low, high in zip(("L1_density", "L1_velocity", "L1_pressure"), lower, upper):
        assert low <= metrics[key] <= high, (key, metrics[key], low, high)


def test_sod_1d_converges_at_first_order(target):
    coarse, _ = sod_metrics(target, 1, 320)
    fine, summary = sod_metrics(target, 1, 640)
    assert_within(coarse, BOUNDS[(1, 320)])
    assert_within(fine, BOUNDS[(1, 640)])
    for key in ("L1_density", "L1_velocity", "L1_pressure"):
        assert 1.9 < coarse[key] / fine[key] < 2.1  # first order: 2 for twice the particles
    assert abs(summary["energy_error"]) <= 1.2 * 2.29e-6


def test_sod_1d_1280_beats_pysph(target):
    metrics, summary = sod_metrics(target, 1, 1280)
    assert_within(metrics, BOUNDS[(1, 1280)])
    assert metrics["L1_density"] < 2.2e-3


@pytest.mark.parametrize("precision", ["f32"])
def test_sod_1d_float32(target, precision):
    metrics, _ = sod_metrics(target, 1, 320, precision)
    assert_within(metrics, BOUNDS[(1, 320)])


@pytest.mark.slow
def test_sod_3d_converges(target):
    coarse, summary = sod_metrics(target, 3, 32)
    assert_within(coarse, BOUNDS[(3, 32)])
    assert abs(summary["energy_error"]) <= 1.2 * 1.37e-5
    fine, _ = sod_metrics(target, 3, 64)
    assert_within(fine, BOUNDS[(3, 64)])
    assert 1.5 < coarse["L1_density"] / fine["L1_density"] < 1.8  # measured 1.634 (glass: slower than 2)


# Toro's test 3 (variant=toro3), 1D n = 400, f64, t = 0.012 (both backends): L1 rho 3.5473e-2, v 9.7787e-2,
# P 5.3339 (of a left pressure of 1000); n = 1280: 1.12e-2, 1.84e-2, 1.76; n = 1600: 9.3e-3, 1.9e-2, 1.37.
TORO3_BOUNDS = (0.98 * 3.5473e-2, 0.98 * 9.7787e-2, 0.98 * 5.3339, 1.02 * 3.5473e-2, 1.02 * 9.7787e-2, 1.02 * 5.3339)


@pytest.mark.slow
def test_sod_toro3_strong_shock(target):
    backend, device = target
    summary = run_scene("sod", dim=1, n=400, backend=backend, device=device, settings=["variant=toro3"],
                        progress=False)
    assert summary["time"] == 0.012
    assert_within(summary["metrics"], TORO3_BOUNDS)
    assert abs(summary["energy_error"]) <= 1.2 * 2.10e-5
    data = summary.particles
    # the shell between contact (x = 0.235) and shock (x = 0.283) reaches the exact density 5.999 in its middle
    shell = (data["pos"][:, 0] > 0.25) & (data["pos"][:, 0] < 0.27)
    assert abs(np.median(data["rho"][shell]) - 5.99924) <= 1.1 * 0.0019  # exact 5.99924 (Toro, Table 4.3)


def test_sod_variant_fixes_the_states():
    with pytest.raises(UserError, match="variant=toro3 fixes"):
        run_scene("sod", dim=1, n=400, settings=["variant=toro3", "p_l=3"], progress=False)
    with pytest.raises(UserError, match="variant must be"):
        run_scene("sod", dim=1, n=400, settings=["variant=toro7"], progress=False)
