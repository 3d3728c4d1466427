"""Warp and Taichi compile the same source and must give the same answers; runs are deterministic."""

import subprocess
import sys

import numpy as np
import pytest

from gpusph.errors import UserError
from gpusph.run import run_scene

from conftest import cuda_available


def sod_state(backend, precision, dim, n, device="cpu"):
    summary = run_scene("sod", dim=dim, n=n, backend=backend, device=device, precision=precision, progress=False)
    data = summary.particles
    order = np.argsort(data["ids"])
    return {k: v[order] for k, v in data.items()}, summary


# float64: 1e-10 relative (measured 3e-13); float32: 5e-4 of each field's largest value (measured 1.9e-4 in
# velocity in 1D, where float32 round-off grows through ~280 steps of shock capturing)
@pytest.mark.parametrize("precision,tolerance", [("f64", 1e-10), ("f32", 5e-4)])
@pytest.mark.parametrize("dim,n", [(1, 320), (3, 32)])
def test_warp_and_taichi_agree_on_sod(precision, tolerance, dim, n):
    warp, warp_summary = sod_state("warp", precision, dim, n)
    taichi, taichi_summary = sod_state("taichi", precision, dim, n)
    assert warp_summary["steps"] == taichi_summary["steps"]
    np.testing.assert_array_equal(warp["ids"], taichi["ids"])
    for key in ("pos", "vel", "rho", "pressure", "h", "entropy"):
        scale = np.abs(warp[key]).max()
        assert np.abs(warp[key] - taichi[key]).max() <= tolerance * scale, key


@pytest.mark.parametrize("backend", ["warp", "taichi"])
def test_runs_are_deterministic(backend):
    first, _ = sod_state(backend, "f64", 1, 160)
    second, _ = sod_state(backend, "f64", 1, 160)
    for key in ("pos", "vel", "rho", "entropy"):
        np.testing.assert_array_equal(first[key], second[key])


@pytest.mark.skipif(not cuda_available(), reason="no CUDA device")
@pytest.mark.parametrize("backend", ["warp", "taichi"])
def test_cuda_agrees_with_cpu(backend):
    cpu, _ = sod_state(backend, "f64", 1, 320)
    gpu, _ = sod_state(backend, "f64", 1, 320, device="cuda")
    for key in ("pos", "vel", "rho"):
        assert np.abs(cpu[key] - gpu[key]).max() <= 1e-10 * np.abs(cpu[key]).max()


@pytest.mark.skipif(cuda_available(), reason="a CUDA device is present")
@pytest.mark.parametrize("backend", ["warp", "taichi"])
def test_cuda_request_without_gpu_is_a_clear_error(backend):
    with pytest.raises(UserError, match="no CUDA device"):
        run_scene("sod", dim=1, n=64, backend=backend, device="cuda", progress=False)
    # the CPU backend of the same framework still works afterwards
    summary = run_scene("sod", dim=1, n=64, backend=backend, device="cpu", progress=False, t_end=0.01)
    assert summary["steps"] > 0


def test_cuda_request_without_gpu_exits_2_on_the_command_line(tmp_path):
    if cuda_available():
        pytest.skip("a CUDA device is present")
    result = subprocess.run([sys.executable, "-m", "gpusph", "run", "sod", "--n", "64", "--device", "cuda",
                             "--backend", "warp", "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert result.returncode == 2
    assert "no CUDA device" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.parametrize("backend", ["warp", "taichi"])
def test_only_the_launches_a_configuration_needs_are_compiled(backend):
    """``@launch(when=...)``: the time bins' kernels exist only with individual steps, the global step's
    kick-drift-kick only without them; asking for one that is not there names the reason."""
    from gpusph.backends import make_backend
    from gpusph.configuration import KernelConfig, Launches, compile_launches

    be = make_backend(backend, "cpu", "f64")
    periodic = (True, False, False)
    global_step = compile_launches(be, KernelConfig(dim=1, periodic=periodic))
    individual = compile_launches(be, KernelConfig(dim=1, periodic=periodic, individual_steps=True))
    assert {"kick_drift", "kick", "reorder"} <= set(global_step)
    assert not {"drift", "wake", "count_active", "close_and_open", "dissipation_switches"} & set(global_step)
    assert {"drift", "wake", "count_active", "close_and_open", "reorder_real"} <= set(individual)
    assert not {"kick_drift", "kick", "reorder"} & set(individual)
    with pytest.raises(RuntimeError, match="not compiled in this configuration"):
        Launches(global_step, {})("drift", 4)


@pytest.mark.parametrize("device", ["cpu", pytest.param("cuda", marks=pytest.mark.skipif(
    not cuda_available(), reason="no CUDA device"))])
def test_taichi_short_cuts_equal_its_plain_call_path(device):
    """The Taichi backend's launches past Taichi's Python call path and, on the CPU, its transfers through host
    views change nothing: a run with individual time steps (launches over the active list, uploads and reads of
    the parameter rows and counts every sub-step) equals the plain path's to the bit."""
    from gpusph.backends.taichi_backend import TaichiBackend
    from gpusph.run import build_scene
    from gpusph.simulation import Simulation

    states = []
    for fast in (True, False):
        backend = TaichiBackend(device, "f32")
        backend.fast_launch = fast
        setup = build_scene("sedov", 3, 16, ["time_steps=individual"])[0]
        sim = Simulation(setup.particles, setup.domain, setup.parameters, backend=backend)
        sim.run(0.01, max_steps=60)
        used = ("drift", "density_pass_active", "force_pass_active", "reduce", "wake")
        ready = [sim.launches.kernels[name][0].fast for name in used]
        assert all(f.ready for f in ready) if fast else ready == [None] * len(used)
        states.append((sim.particles(), sim.step_count, sim.updates))
    (fast_data, fast_steps, fast_updates), (plain_data, plain_steps, plain_updates) = states
    assert fast_steps == plain_steps > 10 and fast_updates == plain_updates
    for key in ("pos", "vel", "rho", "h", "entropy", "ids"):
        np.testing.assert_array_equal(fast_data[key], plain_data[key], err_msg=key)


def test_a_set_up_run_in_a_child_process_gives_the_same_bits(monkeypatch):
    """Where Taichi already runs on another device in the process, a set-up run (here a glass's relaxation)
    goes to a child process, which gives the bits the run in this process gives."""
    from gpusph.backends import run_setup, taichi_backend
    from gpusph.scenes.glass import relax_glass

    here = run_setup(relax_glass, 2, 12, 0, 10)
    monkeypatch.setattr(taichi_backend, "_initialised_arch", "cuda")  # as if a Taichi CUDA backend were alive
    child = run_setup(relax_glass, 2, 12, 0, 10)
    np.testing.assert_array_equal(here, child)
    assert not np.array_equal(here, run_setup(relax_glass, 2, 12, 0, 11))  # the comparison can fail


@pytest.mark.skipif(not cuda_available(), reason="no CUDA device")
def test_a_glass_made_beside_a_taichi_cuda_backend_leaves_it_on_cuda(tmp_path, monkeypatch):
    """A scene's set-up run (its glass relaxed on the CPU) while a Taichi CUDA backend is alive must not
    re-initialise Taichi for the CPU: the CUDA backend's run would then run on the CPU, in other bits."""
    from gpusph.backends import taichi_backend
    from gpusph.backends.taichi_backend import TaichiBackend
    from gpusph.run import build_scene

    monkeypatch.setenv("GPUSPH_CACHE", str(tmp_path))  # a cold glass cache: the glass is made now
    TaichiBackend("cuda", "f32")
    build_scene("sedov", 3, 16, [])
    assert taichi_backend.initialised_arch() == "cuda"
