"""The hydrostatic square scene: how far the interface of the dense square moves (exact: not at all).

Measured at t = 0.5, n = 32 (f64, Warp and Taichi agree to 1e-12), in box lengths:

    masses=equal   (1792 particles): interface displacement 0.0296 (max 0.0567), normal shift 0.0157,
                                     v_rms 0.0583
    masses=spacing (1024 particles): interface displacement 0.0155 (max 0.0353), normal shift 0.0078,
                                     v_rms 0.0795

Bounds are the measurements plus ~15%. Standard SPH is known to fail this test (Saitoh & Makino 2013): the
square rounds off, so these bounds are regression bounds of a failure, not of a success.
"""


from gpusph.run import run_scene


def square(target, settings=()):
    backend, device = target
    summary = run_scene("square", dim=2, n=32, backend=backend, device=device, t_end=0.5, progress=False,
                        settings=settings)
    return summary["metrics"], summary


def test_square_equal_masses(target):
    metrics, summary = square(target)
    assert metrics["interface_displacement"] < 0.034
    assert metrics["interface_displacement_max"] < 0.065
    assert metrics["interface_normal_shift"] < 0.018
    assert metrics["velocity_rms"] < 0.067
    assert abs(summary["energy_error"]) < 1e-4


def test_square_equal_spacing(target):
    metrics, _ = square(target, ["masses=spacing"])
    assert metrics["interface_displacement"] < 0.018
    assert metrics["interface_normal_shift"] < 0.009
    assert metrics["velocity_rms"] < 0.092


def test_square_initial_state_is_static(target):
    backend, device = target
    metrics = run_scene("square", dim=2, n=32, backend=backend, device=device, t_end=0.0,
                        progress=False)["metrics"]
    assert metrics["interface_displacement"] == 0.0
    assert metrics["velocity_rms"] == 0.0
    assert metrics["corner_fill"] == 1.0
