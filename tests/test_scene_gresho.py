"""The Gresho-Chan vortex scene: the initial state is the exact steady solution, and L1(v_phi) falls with n.

Measured at t = 1 (f64, lattice, alpha = 1 with the Balsara switch: the scene's defaults; Warp and Taichi agree
to 1e-10), particle-mean L1 of v_phi over 0.02 < r < 0.6:

    n =  16:  0.2295        n =  32:  0.1996        (demo: n = 64: 0.161, n = 128: 0.145)

Bounds are the measurements plus ~13%. Standard SPH converges slowly here (the E0 error of 15 neighbours), and
the particle noise is chaotic: a tiny change in the step sequence (e.g. writing snapshots every 0.25, which
splits the steps to land on those times, or the engine's h-iteration acceptance rule) moves L1 at n = 32 by 3%
(0.1938 against 0.1996, both measured).
"""


from gpusph.run import run_scene


def gresho(target, n, **kwargs):
    backend, device = target
    return run_scene("gresho", dim=2, n=n, backend=backend, device=device, progress=False, **kwargs)["metrics"]


def test_gresho_initial_state_is_exact(target):
    metrics = gresho(target, 16, t_end=0.0)
    assert metrics["L1_vphi"] < 1e-12
    assert metrics["vphi_peak"] > 0.9


def test_gresho_l1_falls_with_resolution(target):
    coarse = gresho(target, 16)
    fine = gresho(target, 32)
    assert coarse["L1_vphi"] < 0.26
    assert fine["L1_vphi"] < 0.226
    assert fine["L1_vphi"] < 0.95 * coarse["L1_vphi"]  # measured 0.87
    assert fine["vphi_peak"] > coarse["vphi_peak"]
