"""The Sod shock tube against the exact Riemann solution: bounds measured and stated, and convergence.

Measured (f64, this code, both backends agree to 1e-13): particle-mean L1 over |x| < 0.4 at t = 0.2

    1D n =  320: rho 6.51e-3   v 1.29e-2   P 8.30e-3
    1D n =  640: rho 3.24e-3   v 6.49e-3   P 4.12e-3
    1D n = 1280: rho 1.62e-3   v 3.26e-3   P 2.07e-3   (PySPH's closest scheme: rho 2.2e-3)
    3D n =   32: rho 2.25e-2   v 4.26e-2   P 2.70e-2   (glass)
    3D n =   64: rho 1.37e-2   v 2.83e-2   P 1.69e-2   (glass)

Bounds are the measurements plus ~5%.
"""

import pytest

from gpusph.run import run_scene

BOUNDS = {
    (1, 320): (6.9e-3, 1.36e-2, 8.8e-3),
    (1, 640): (3.45e-3, 6.9e-3, 4.4e-3),
    (1, 1280): (1.72e-3, 3.45e-3, 2.2e-3),
    (3, 32): (2.4e-2, 4.5e-2, 2.85e-2),
    (3, 64): (1.45e-2, 3.0e-2, 1.8e-2),
}


def sod_metrics(target, dim, n, precision="f64"):
    backend, device = target
    summary = run_scene("sod", dim=dim, n=n, backend=backend, device=device, precision=precision, progress=False)
    return summary["metrics"], summary


def assert_within(metrics, bounds):
    assert metrics["L1_density"] < bounds[0]
    assert metrics["L1_velocity"] < bounds[1]
    assert metrics["L1_pressure"] < bounds[2]


def test_sod_1d_converges_at_first_order(target):
    coarse, _ = sod_metrics(target, 1, 320)
    fine, summary = sod_metrics(target, 1, 640)
    assert_within(coarse, BOUNDS[(1, 320)])
    assert_within(fine, BOUNDS[(1, 640)])
    for key in ("L1_density", "L1_velocity", "L1_pressure"):
        assert coarse[key] / fine[key] > 1.8
    assert abs(summary["energy_error"]) < 5e-6


def test_sod_1d_1280_beats_pysph(target):
    metrics, summary = sod_metrics(target, 1, 1280)
    assert_within(metrics, BOUNDS[(1, 1280)])
    assert metrics["L1_density"] < 2.2e-3


@pytest.mark.parametrize("precision", ["f32"])
def test_sod_1d_float32(target, precision):
    metrics, _ = sod_metrics(target, 1, 320, precision)
    assert_within(metrics, BOUNDS[(1, 320)])


def test_sod_3d_converges(target):
    coarse, summary = sod_metrics(target, 3, 32)
    assert_within(coarse, BOUNDS[(3, 32)])
    assert abs(summary["energy_error"]) < 1e-4
    fine, _ = sod_metrics(target, 3, 64)
    assert_within(fine, BOUNDS[(3, 64)])
    assert coarse["L1_density"] / fine["L1_density"] > 1.4
