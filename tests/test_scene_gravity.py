"""The self-gravitating scenes against their references: bounds measured and stated.

Measured (f64, Warp and Taichi agree to 1e-15 on the CPU; 2130 particles each, n = 12):

    polytrope, relaxed 0.5 sound-crossing times (damping 0.02), run 1 (t = 1.876), tree: r_90 changed by
        -0.18% (analytic r_90 -0.27%), L1(rho) in r < 0.8 R 1.25%, energy error 4.2e-7
    evrard to t = 0.3 (the scene's defaults: tree, individual time steps, courant 0.075, the energy formulation),
        against the 1D reference of 400 shells: E_kin 0.03509 against 0.03943 (-11%: 2130 particles resolve the
        centre poorly), E_int +5.0%, E_pot +0.7%, energy error 5.4e-5 (the entropy formulation: 0.03506, 3.4e-5)

Bounds: the measured values times 1.5 (the CUDA runs' round-off differs), and the energies within the stated
fractions of the reference's.
"""

import pytest

from gpusph.run import run_scene


def test_polytrope_stays_put(target):
    backend, device = target
    summary = run_scene("polytrope", n=12, backend=backend, device=device, progress=False,
                        settings=["crossings=1", "relax_crossings=0.5"])
    metrics = summary["metrics"]
    assert abs(metrics["r90_change"]) < 1.5 * 0.0018
    assert abs(metrics["r90_error"]) < 1.5 * 0.0027
    assert metrics["L1_density"] < 1.5 * 0.0125
    assert abs(summary["energy_error"]) < 1.5 * 4.2e-7


def test_evrard_early_collapse(target):
    backend, device = target
    summary = run_scene("evrard", n=12, backend=backend, device=device, progress=False, t_end=0.3,
                        settings=["reference_shells=400"])
    m = summary["metrics"]
    assert abs(summary["energy_error"]) < 1.5 * 5.4e-5
    assert abs(m["e_kin_difference"]) < 0.15 * m["e_kin_reference"]
    assert abs(m["e_int_difference"]) < 0.08 * m["e_int_reference"]
    assert abs(m["e_pot_difference"]) < 0.01 * abs(m["e_pot_reference"])
    # the collapse has begun (the measured E_kin is 0.035)
    assert m["e_kin"] > 0.02


def test_scenes_need_gravity():
    from gpusph.errors import UserError

    for scene in ("evrard", "polytrope"):
        with pytest.raises(UserError, match="self-gravity"):
            run_scene(scene, n=8, progress=False, settings=["gravity=none"])
