"""The global step's launches in one sequence without a host round trip (``Simulation.step`` where
``step_in_one_sequence``): made as they are asked for, or collected and handed over together (on Warp's CUDA
device, where asked for with ``GPUSPH_WARP_GRAPH=on``, captured as one CUDA graph:
``gpusph.backends.warp_backend.GraphRunner``).

The largest h and the levels' reach then go from the density pass's reduction to the force pass on the device
(``publish_smoothing``) and the h iteration's status is checked after the step, so the step must give the bits
of the step with its host round trip between the passes (``step_in_one_sequence`` off) and stop on a failed h
iteration as that one does; collected, the launches must be bound to the arrays of the moment they were asked
for (a grid build swaps the carried arrays with their spares between them); replayed from graphs, give the
bits of the launches made one by one: over a run whose grid changes size (new graphs) and whose grid builds
swap the arrays (graphs alternating).
"""

import numpy as np
import pytest

from gpusph import Simulation
from gpusph.backends import make_backend
from gpusph.backends.base import SequenceRunner
from gpusph.backends.warp_backend import GraphRunner
from gpusph.errors import SimulationError
from gpusph.run import build_scene

from conftest import require_device
from helpers import by_id

STEPS = 40


class _Collecting(SequenceRunner):
    """Collects a step's launches and runs them in order afterwards, as a graph runner does, on any device."""

    collects = True


def _sedov(target, one_sequence=True, runner=None):
    """Sedov 3D n = 16 with the global step (a periodic box; the blast's largest h grows, so the grid changes)."""
    backend, device = target
    setup = build_scene("sedov", 3, 16, ["time_steps=global"])[0]
    sim = Simulation(setup.particles, setup.domain, setup.parameters, backend=backend, device=device)
    assert sim.step_in_one_sequence  # a periodic box, one process, no tree: no host decision inside a step
    sim.step_in_one_sequence = one_sequence
    if runner is not None:
        sim.run_sequence = runner
    return sim


def _outcome(sim):
    cells = set()
    rows = []
    sim.run(1.0, on_step=lambda diag: (cells.add(sim.grid.ncells), rows.append(diag.row())), max_steps=STEPS)
    return rows, cells, by_id(sim.particles())


def _assert_same(first, second):
    rows, cells, state = first
    assert rows == second[0]  # every diagnostic, energies and the next dt included, to the bit
    assert cells == second[1]
    for name in state:
        assert np.array_equal(state[name], second[2][name], equal_nan=True), name


def test_one_sequence_gives_the_step_with_its_host_round_trip(target):
    """The step in one sequence against the step with its host round trip, its launches made as asked for and
    collected then run: the same state and diagnostics to the bit after 40 steps whose grid took several
    sizes."""
    with_round_trip = _outcome(_sedov(target, one_sequence=False))
    assert len(with_round_trip[1]) >= 2  # the grid changed size during the run
    _assert_same(_outcome(_sedov(target, runner=SequenceRunner())), with_round_trip)
    _assert_same(_outcome(_sedov(target, runner=_Collecting())), with_round_trip)


def test_one_sequence_stops_on_a_failed_h_iteration(target):
    """An h iteration given one neighbour loop and no tolerance fails: the step in one sequence stops the run
    with the error the step with its host round trip gives, before its time and step count advance."""
    errors = []
    for one_sequence in (True, False):
        sim = _sedov(target, one_sequence=one_sequence)
        sim.rows.set_int(max_h_iterations=1)
        sim.rows.set(h_tolerance=0.0, h_accept=0.0)
        sim.rows.upload()
        with pytest.raises(SimulationError, match="did not converge") as caught:
            sim.step(0.5 * sim.last.dt_next)
        assert (sim.time, sim.step_count) == (0.0, 0)
        errors.append(str(caught.value))
    assert errors[0] == errors[1]


def test_graphs_replay_the_launches_bits():
    """Warp on CUDA: the step replayed from captured graphs equals the same launches made one by one, with
    fewer captures than steps (graphs replayed) and more than one (grids of several sizes, alternating arrays)."""
    target = ("warp", require_device("cuda"))
    backend = make_backend(*target, "f64")
    graphed = _sedov(target, runner=GraphRunner(backend.wp, backend.wp_device))
    outcome = _outcome(graphed)
    captures = graphed.run_sequence.captures
    assert 2 <= captures < STEPS // 2
    _assert_same(outcome, _outcome(_sedov(target, runner=SequenceRunner())))
