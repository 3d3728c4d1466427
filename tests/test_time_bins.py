"""Individual time steps on power-of-two bins with the time-step limiter (``--set time_steps=individual``).

The physics: one shared bin is the global leapfrog step; the limiter keeps neighbours' bins within its factor
after every sub-step, and without it the blast wave runs into sleeping particles and energy is not conserved;
runs are reproducible and the two frameworks agree.
"""

import math

import numpy as np
import pytest

from gpusph import Simulation
from gpusph.errors import UserError
from gpusph.io.diagnostics import read_diagnostics
from gpusph.run import build_scene, run_scene
from gpusph.simulation import Parameters

from helpers import by_id


def _simulation(scene, dim, n, target, settings=(), precision="f64"):
    setup, _, _, _ = build_scene(scene, dim, n, list(settings))
    backend, device = target
    return Simulation(setup.particles, setup.domain, setup.parameters, backend=backend, device=device,
                      precision=precision), setup


def test_one_shared_bin_is_the_global_step(target):
    """max_time_bins = 0 puts every particle in bin 0 with the global step's dt: the run equals the global
    step to round-off (the kicks are the same sums, grouped at the step's end instead of its start)."""
    results = {}
    for mode in ("global", "individual"):
        sim, _ = _simulation("sod", 1, 320, target, [f"time_steps={mode}", "max_time_bins=0"])
        rows = []
        sim.run(0.03, on_step=rows.append)
        results[mode] = (by_id(sim.particles()), rows, sim)
    (a, rows_a, sim_a), (b, rows_b, sim_b) = results["global"], results["individual"]
    assert sim_a.step_count == sim_b.step_count > 10
    assert [r.dt for r in rows_a] == pytest.approx([r.dt for r in rows_b], rel=1e-12)
    assert all(r.active == sim_b.n for r in rows_b) and sim_b.updates == sim_b.n * sim_b.step_count
    for name, tolerance in (("pos", 1e-11), ("vel", 1e-10), ("rho", 1e-10), ("entropy", 1e-10), ("h", 1e-11)):
        scale = max(np.max(np.abs(a[name])), 1e-30)
        assert np.max(np.abs(a[name] - b[name])) <= tolerance * scale, name


def _periodic_pairs_too_far_apart(data, size, limit):
    """Neighbour pairs (r_ij < max(h_i, h_j)) whose bins differ by more than ``limit``."""
    pos, h, bins = data["pos"], data["h"], data["time_bin"]
    d = pos[:, None, :] - pos[None, :, :]
    for axis, length in enumerate(size):
        if length > 0:
            d[..., axis] -= length * np.round(d[..., axis] / length)
    r = np.sqrt(np.sum(d * d, axis=-1))
    neighbours = (r < np.maximum(h[:, None], h[None, :])) & ~np.eye(len(h), dtype=bool)
    return int(np.sum(neighbours & (np.abs(bins[:, None] - bins[None, :]) > limit)))


@pytest.mark.parametrize("factor", [4, 0])
def test_the_limiter_keeps_neighbours_bins_close(target, factor):
    """After every sub-step no particle's bin is more than log2(factor) from a neighbour's (factor 4: 2 bins);
    without the limiter the blast's hot centre sits next to particles many bins longer."""
    sim, setup = _simulation("sedov", 2, 32, target, ["time_steps=individual", f"limiter_factor={factor}"])
    size = setup.domain.size
    worst, spread = [], []

    def check(_diag):
        data = sim.particles()
        worst.append(_periodic_pairs_too_far_apart(data, size, 2))
        spread.append(int(data["time_bin"].max() - data["time_bin"].min()))

    sim.run(0.01, on_step=check)
    assert len(worst) > 20 and max(spread) >= 4  # the bins do spread: the check is not vacuous
    if factor == 4:
        assert max(worst) == 0
    else:
        assert max(worst) > 0


def test_the_limiter_conserves_energy_in_a_blast(target):
    """Sedov 3D: with the limiter energy is conserved about as well as with the global step, and the
    particles are updated far fewer times; without it the shock runs into sleeping particles."""
    summaries = {}
    for label, settings in (("global", ["time_steps=global"]),
                            ("limiter", ["time_steps=individual"]),
                            ("none", ["time_steps=individual", "limiter_factor=0"])):
        summaries[label] = run_scene("sedov", 3, 16, backend=target[0], device=target[1], settings=settings,
                                     progress=False).summary
    g, lim, none = summaries["global"], summaries["limiter"], summaries["none"]
    assert abs(lim["energy_error"]) < 3e-3 and abs(g["energy_error"]) < 1e-3
    assert abs(none["energy_error"]) > 5 * abs(lim["energy_error"])
    assert lim["updates_per_particle"] < 0.35 * g["updates_per_particle"]
    assert abs(lim["metrics"]["shock_radius_error"]) < 0.06
    assert abs(lim["metrics"]["shock_radius_error"] - g["metrics"]["shock_radius_error"]) < 0.01


@pytest.mark.parametrize("formulation", ["entropy", "energy-hbar"])
def test_inactive_particles_are_predicted_where_a_density_pass_puts_them(target, formulation):
    """Mid-interval, a particle whose step began earlier carries the density, pressure, sound speed and force
    factor its drift predicted (``predict_state``): a density pass at that moment gives them to a few 1e-3 (99th
    percentile on this 2D blast, measured: rho, P, c <= 1.3e-3, the force factor, whose f_i is kept, 3.0e-3)."""
    sim, _ = _simulation("sedov", 2, 32, target, ["time_steps=individual", f"formulation={formulation}"])
    sim.run(0.02, max_steps=25)
    fields = ("rho", "pressure", "c_sound", "force_factor")
    predicted = {name: sim.backend.to_numpy(sim.arrays[name]).astype(float) for name in fields}
    drifted = sim.backend.to_numpy(sim.arrays["tick_begin"]) < sim.tick
    sim.launches("density_pass", sim.n)  # every particle's density pass, now
    assert drifted.sum() > 500 and not sim.synchronised
    for name in fields:
        exact = sim.backend.to_numpy(sim.arrays[name]).astype(float)
        error = np.abs(predicted[name] - exact)[drifted] / np.abs(exact[drifted])
        assert np.percentile(error, 99) < 5e-3 and error.max() < 3e-2, name


def test_individual_steps_are_reproducible_and_the_frameworks_agree(cpu_backend):
    """Two runs are bit-identical; Warp and Taichi take the same sub-steps with the same active counts and
    agree to round-off."""
    def run(backend):
        sim, _ = _simulation("sedov", 2, 32, (backend, "cpu"), ["time_steps=individual"])
        rows = []
        sim.run(0.01, on_step=rows.append)
        return by_id(sim.particles()), [r.active for r in rows]

    first, active = run(cpu_backend)
    again, active_again = run(cpu_backend)
    assert active == active_again and min(active) < len(first["ids"])
    for name in ("pos", "vel", "rho", "entropy", "time_bin"):
        assert np.array_equal(first[name], again[name]), name
    other, active_other = run("taichi" if cpu_backend == "warp" else "warp")
    assert active == active_other
    assert np.array_equal(first["time_bin"], other["time_bin"])
    for name in ("pos", "vel", "rho", "entropy"):
        assert np.allclose(first[name], other[name], rtol=1e-9, atol=1e-12), name


def test_diagnostics_count_the_active_particles(tmp_path):
    summary = run_scene("sedov", 2, 32, backend="warp", t_end=0.005, out=str(tmp_path / "run"),
                        settings=["time_steps=individual"], progress=False).summary
    columns = read_diagnostics(str(tmp_path / "run" / "diagnostics.csv"))
    n = summary["n_particles"]
    assert columns["active"][0] == n and 0 < min(columns["active"]) < n
    assert summary["particle_updates"] == sum(columns["active"][1:])
    assert summary["updates_per_particle"] == pytest.approx(summary["particle_updates"] / n)


@pytest.mark.parametrize("key, value", [("limiter_factor", 3), ("time_steps", "adaptive"), ("max_time_bins", 21)])
def test_bad_time_step_settings(key, value):
    with pytest.raises(UserError):
        Parameters(**{key: value}).check()


def test_global_step_api_refuses_individual_steps():
    sim, _ = _simulation("sod", 1, 64, ("warp", "cpu"), ["time_steps=individual"])
    with pytest.raises(UserError):
        sim.step(1e-4)
    sim.run(0.002)
    assert math.isclose(sim.time, 0.002)


def _raw(sim, *names):
    return {name: sim.backend.to_numpy(sim.arrays[name]).astype(float) for name in names}


def test_outputs_between_sub_steps_leave_the_run_as_it_is(target):
    """An output time between two sub-steps is the state drifted there (x_i + v_i (t - t_k) with the
    half-kicked v_i, the predicted v and thermal variable), as GADGET and SWIFT write snapshots; no step is
    cut short for it, so a run with outputs ends bit for bit where the run without them ends."""
    plain, _ = _simulation("sedov", 2, 32, target, ["time_steps=individual"])
    plain.run(0.01)
    sim, _ = _simulation("sedov", 2, 32, target, ["time_steps=individual"])
    before = {}  # the last sub-step's raw state, by the time of the output that follows it
    seen = []

    def on_step(diag):
        before.update(time=sim.time, **_raw(sim, "pos", "vel", "vel_pred", "accel", "ids"))

    def on_output(s):
        data = s.particles()
        seen.append(s.time)
        if s.time < 0.01 and s.time > before["time"]:  # between two sub-steps
            dt = s.time - before["time"]
            order = np.argsort(before["ids"])
            rank = np.argsort(data["ids"])
            size = np.array(s.domain.size[:2])
            drifted = (before["pos"][order, :2] + before["vel"][order, :2] * dt - np.array(s.domain.lower[:2]))
            expected = drifted % size + np.array(s.domain.lower[:2])
            assert np.allclose(data["pos"][rank, :2], expected, rtol=0, atol=1e-12)
            predicted = before["vel_pred"][order, :2] + before["accel"][order, :2] * dt
            assert np.allclose(data["vel"][rank, :2], predicted, rtol=1e-12, atol=1e-14)

    outputs = [0.0023, 0.005, 0.0071]
    sim.run(0.01, output_times=outputs, on_output=on_output, on_step=on_step)
    assert seen == pytest.approx(outputs + [0.01], abs=0)
    assert sim.step_count == plain.step_count and sim.updates == plain.updates
    for name, values in _raw(plain, "pos", "vel", "thermal", "h", "rho").items():
        assert np.array_equal(values, _raw(sim, name)[name]), name


def test_a_state_saved_at_an_output_between_sub_steps_continues_the_run(target):
    """``state()`` inside an output between two sub-steps is the state the run goes on from: restored into a
    new simulation, it ends where the uninterrupted run ends, to the bit."""
    sim, _ = _simulation("sedov", 2, 32, target, ["time_steps=individual"])
    saved = []
    sim.run(0.008, output_times=[0.0037], on_output=lambda s: saved.append(s.state()) if s.time < 0.008 else None)
    arrays, host = saved[0]
    assert host["time"] < 0.0037 and not host["synchronised"]
    resumed, _ = _simulation("sedov", 2, 32, target, ["time_steps=individual"])
    resumed.restore(arrays, host)
    resumed.run(0.008)
    assert resumed.step_count == sim.step_count
    for name, values in _raw(sim, "pos", "vel", "thermal", "h", "rho").items():
        assert np.array_equal(values, _raw(resumed, name)[name]), name
