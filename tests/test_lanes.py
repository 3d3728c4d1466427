"""A force-pass walk dealt out to lanes (``gpusph.source.lanes``, ``--set walk_lanes=L``).

The lanes change only the order in which a particle's pair terms are added: the pass gives the one-thread
pass's accelerations, rates, time steps and neighbour bins to round-off (the integer ones exactly), a run with
lanes follows the run without them to round-off, and it is reproducible to the bit on either framework.
"""

import numpy as np
import pytest

from gpusph import Simulation
from gpusph.run import build_scene
from gpusph.source import lanes, passes
from gpusph.source.fields import INT, REAL, VEC

from helpers import by_id

SETTINGS = {
    "defaults": [],
    # every accumulator of the force pass in use: the switches' signal velocity, the conduction switch's
    # laplacian and neighbours' alpha, Cullen & Dehnen's compression sum (the scene's energy formulation: the
    # pressure's heating)
    "switches": ["viscosity_switch=cullen-dehnen", "conduction=true", "conduction_switch=laplacian"],
}
FORCE_OUTPUTS = ("accel", "thermal_rate", "dt_local", "div_v", "ngb_bin", "ngb_bin_min", "shock_limiter", "v_signal",
                 "laplace_u", "alpha_visc_ngb")


def _sedov(target, lanes_, settings=(), n=16, precision="f64"):
    setup = build_scene("sedov", 3, n, ["time_steps=individual", f"walk_lanes={lanes_}", *settings])[0]
    backend, device = target
    return Simulation(setup.particles, setup.domain, setup.parameters, backend=backend, device=device,
                      precision=precision)


def test_the_force_pass_accumulators_are_read_from_its_walk():
    """Each name the force pass's walk reduces, with its kind and how the lanes' parts combine."""
    found = {a.name: (a.kind, a.op) for a in lanes.split_walk(passes.force_pass).accumulators}
    S, MX, MN = lanes.SUM, lanes.MAX, lanes.MIN
    assert found == {"acc": (VEC, S), "heating": (REAL, S), "divergence": (REAL, S), "v_signal_max": (REAL, MX),
                     "compressed": (REAL, S), "v_signal_i": (REAL, MX), "laplace": (REAL, S),
                     "visc_ngb": (REAL, MX), "deepest": (INT, MX), "shallowest": (INT, MN)}


# walks the split refuses (shared-source bodies, never compiled: the refusal comes first)
def _product(i, pos, accel, cell_start, cell_end, params, iparams):
    total = real(1.0)  # noqa: F821 (the compilers' vocabulary)
    for j in neighbours(pos[i], real(0.1)):  # noqa: F821
        total = total * real(2.0)  # noqa: F821
    accel[i] = vec3(total, total, total)  # noqa: F821


def _untyped(i, pos, mass, accel, cell_start, cell_end, params, iparams):
    total = mass[i]
    for j in neighbours(pos[i], real(0.1)):  # noqa: F821
        total += mass[j]
    accel[i] = vec3(total, total, total)  # noqa: F821


def _writes_before(i, pos, mass, accel, cell_start, cell_end, params, iparams):
    total = real(0.0)  # noqa: F821
    mass[i] = real(1.0)  # noqa: F821
    for j in neighbours(pos[i], real(0.1)):  # noqa: F821
        total += mass[j]
    accel[i] = vec3(total, total, total)  # noqa: F821


def _leaks(i, pos, mass, accel, cell_start, cell_end, params, iparams):
    total = real(0.0)  # noqa: F821
    for j in neighbours(pos[i], real(0.1)):  # noqa: F821
        m_j = mass[j]
        total += m_j
    accel[i] = vec3(total, m_j, total)  # noqa: F821


@pytest.mark.parametrize("body, why", [(_product, "other than by"), (_untyped, "first set with"),
                                       (_writes_before, "write no array"), (_leaks, "only the walk's body sets")])
def test_a_walk_that_cannot_be_dealt_out_is_refused(body, why):
    with pytest.raises(SyntaxError, match=why):
        lanes.split_walk(body)


def _outputs(sim):
    """The force pass's outputs compiled in (a field compiled out is a single row)."""
    arrays = {name: sim.backend.to_numpy(sim.arrays[name]).astype(np.float64) for name in FORCE_OUTPUTS}
    return {name: a for name, a in arrays.items() if len(a) == sim.n}


@pytest.mark.parametrize("settings", list(SETTINGS), ids=list(SETTINGS))
@pytest.mark.parametrize("lanes_", [3, 16])
def test_a_pass_dealt_out_to_lanes_gives_the_one_thread_pass(target, lanes_, settings):
    """The force pass over K active particles of a blast (the deepest bins and a spread of others), through the
    active list and through the lanes: the same values to round-off, the same integers."""
    sim = _sedov(target, lanes_, SETTINGS[settings])
    sim.run(0.004)
    bins = sim.backend.to_numpy(sim.arrays["time_bin"])
    chosen = np.unique(np.concatenate([np.argsort(-bins, kind="stable")[:40], np.arange(7, sim.n, 97)]))
    k = len(chosen)
    listed = sim.backend.to_numpy(sim.arrays["active_list"])
    listed[:k] = chosen
    sim.backend.copy_into(sim.arrays["active_list"], listed)
    assert k * lanes_ <= sim.lane_slots and "force_pass_lanes" in sim.launches.kernels
    sim.launches.active("force_pass", k)
    one = _outputs(sim)
    for name in one:  # what the lanes must write anew
        sim.backend.copy_into(sim.arrays[name], np.zeros_like(one[name]))
    sim._launch_active("force_pass", k)
    dealt = _outputs(sim)
    assert len(one) == (10 if settings == "switches" else 6)
    for name in one:
        a, b = one[name][chosen], dealt[name][chosen]
        if name in ("ngb_bin", "ngb_bin_min"):
            assert np.array_equal(a, b), name
        else:
            assert np.max(np.abs(a - b)) <= 1e-12 * max(np.max(np.abs(a)), 1e-300), name
    assert np.max(one["accel"][chosen]) > 0 and one["ngb_bin"][chosen].max() > one["ngb_bin"][chosen].min()


def test_a_run_with_lanes_follows_the_run_without_and_repeats_to_the_bit(target):
    """Sedov 3D with individual steps: the same sub-steps and bins with and without lanes, the state equal to
    round-off (f64); two runs with lanes equal to the bit."""
    runs = []
    for lanes_ in (1, 5, 5):
        sim = _sedov(target, lanes_)
        sim.run(0.01)
        runs.append((sim.step_count, sim.updates, by_id(sim.particles())))
    (steps, updates, plain), (steps_l, updates_l, dealt), (_, _, again) = runs
    assert steps == steps_l > 20 and updates == updates_l < steps * len(plain["ids"]) // 2  # few active
    assert np.array_equal(plain["time_bin"], dealt["time_bin"])
    for name, tolerance in (("pos", 1e-12), ("vel", 1e-10), ("entropy", 1e-10), ("h", 1e-12)):
        scale = np.max(np.abs(plain[name]))
        assert np.max(np.abs(plain[name] - dealt[name])) <= tolerance * scale, name
    for name in dealt:
        assert np.array_equal(dealt[name], again[name], equal_nan=True), name


def test_the_frameworks_agree_with_lanes():
    """The same lanes run on Warp and on Taichi (CPU, f64) agrees to round-off."""
    results = []
    for backend in ("warp", "taichi"):
        sim = _sedov((backend, "cpu"), 4)
        sim.run(0.01)
        results.append((sim.step_count, by_id(sim.particles())))
    (steps_w, w), (steps_t, t) = results
    assert steps_w == steps_t
    for name, tolerance in (("pos", 1e-12), ("vel", 1e-9), ("entropy", 1e-9), ("rho", 1e-9)):
        assert np.max(np.abs(w[name] - t[name])) <= tolerance * np.max(np.abs(w[name])), name
