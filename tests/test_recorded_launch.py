"""Warp's launches replayed from a recorded ``wp.Launch`` (``gpusph.backends.warp_backend.RecordedLaunch``, the
default; ``GPUSPH_WARP_LAUNCH=plain`` packs every argument anew through ``wp.launch``).

A command is kept for each of the last few sets of arrays a kernel was launched with and only n (or, past
those sets, the arrays that differ) packed again, so a replay must see every change: the size of the active
list from one sub-step to the next, the arrays a grid build swaps (each build reorders the particles into spare
arrays), and the arrays of another run in the same process, which shares the compiled kernels. Each is checked
against the plain launch path to the bit.
"""

import numpy as np
import pytest

from gpusph import Simulation
from gpusph.backends import make_backend
from gpusph.backends.warp_backend import PinnedUploads, RecordedLaunch
from gpusph.run import build_scene

from conftest import DEVICES, require_device
from helpers import by_id


def _sedov(device, n=16):
    setup = build_scene("sedov", 3, n, ["time_steps=individual"])[0]
    return Simulation(setup.particles, setup.domain, setup.parameters, backend="warp", device=device, precision="f64")


@pytest.fixture(params=DEVICES)
def device(request):
    """Warp's devices of the test run (GPUSPH_TEST_DEVICES); CUDA skips cleanly without a GPU."""
    return require_device(request.param)


def _with_launch_path(device, recorded, run):
    backend = make_backend("warp", device, "f64")
    before = backend.recorded_launch
    backend.recorded_launch = recorded
    try:
        return run()
    finally:
        backend.recorded_launch = before


@pytest.mark.parametrize("sets", [1, RecordedLaunch.SETS])
def test_recorded_launches_give_the_plain_launches_bits(device, sets, monkeypatch):
    """Sedov 3D with individual steps (active lists of every size, grid builds swapping arrays): the state
    after recorded launches equals the state after plain ones to the bit, with a command kept for each set of
    arrays and with one command whose changed arrays are packed again at every swap."""
    monkeypatch.setattr(RecordedLaunch, "SETS", sets)

    def run():
        sim = _sedov(device)
        sim.run(0.008)
        return sim.step_count, sim.grid_builds, sim.updates, by_id(sim.particles())

    plain = _with_launch_path(device, False, run)
    recorded = _with_launch_path(device, True, run)
    steps, builds, updates, state = recorded
    assert (steps, builds, updates) == plain[:3]
    assert builds >= 3 and updates < steps * len(state["ids"]) // 2  # rebuilt grids, few active per sub-step
    for name in state:
        assert np.array_equal(state[name], plain[3][name], equal_nan=True), name


def test_two_runs_in_one_process_keep_their_own_arrays(device):
    """Two runs sharing the compiled kernels, stepped in turn: each ends as it does alone (a replayed launch
    never carries the other run's arrays)."""
    stops = (0.002, 0.004, 0.006)

    def alone():
        sim = _sedov(device)
        for stop in stops:
            sim.run(stop)
        return by_id(sim.particles())

    def in_turn():
        first, second = _sedov(device), _sedov(device, n=8)
        for stop in stops:
            first.run(stop)
            second.run(stop)
        return by_id(first.particles())

    solo = _with_launch_path(device, True, alone)
    shared = _with_launch_path(device, True, in_turn)
    for name in solo:
        assert np.array_equal(solo[name], shared[name], equal_nan=True), name


def test_pinned_uploads_give_the_pageable_uploads_bits(monkeypatch):
    """Warp on CUDA: the parameter rows uploaded through the ring of pinned buffers (``PinnedUploads``, queued
    on the stream, a buffer reused only after its copy ran) give the bits of the pageable copies, over
    individual steps that upload several times a sub-step, with a ring of one buffer (every upload waits for
    the one before) and of the default size."""
    device = require_device("cuda")
    backend = make_backend("warp", device, "f64")

    def run(pinned):
        monkeypatch.setattr(backend, "pinned_uploads", pinned)
        sim = _sedov(device)
        sim.run(0.008)
        return sim.step_count, by_id(sim.particles())

    pageable = run(False)
    for ring in (1, PinnedUploads.RING):
        monkeypatch.setattr(PinnedUploads, "RING", ring)
        steps, state = run(True)
        assert steps == pageable[0]
        for name in state:
            assert np.array_equal(state[name], pageable[1][name], equal_nan=True), name
