"""A formulation is one module bound by name: what it declares reaches the engine, the cooling and the files."""

import os
import re

import numpy as np
import pytest

from gpusph.configuration import FORMULATIONS
from gpusph.io.snapshot import read_snapshot
from gpusph.physics.formulations import formulation
from gpusph.run import run_scene

from helpers import by_id, lattice_box, make_sim


@pytest.mark.parametrize("name", ["pressure-entropy", "entropy-wbar", "energy"])
def test_cooling_without_effect_keeps_the_entropy(target, name):
    """Gas at rest at rho = 2 with a cooling time of 1e30: every formulation keeps A (cooling converted u back
    to A only for 'entropy', so pressure-entropy's A = 1 became u = 2.38)."""
    particles, domain = lattice_box(2, 12, rho=2.0, pressure=2.0)
    sim = make_sim(particles, domain, target, formulation=name, cooling="floor", cooling_time=1e30,
                   viscosity=False)
    for _ in range(3):
        sim.step(sim.last.dt_next)
    np.testing.assert_allclose(by_id(sim.particles())["entropy"], particles.entropy, rtol=1e-9)


@pytest.mark.parametrize("name", ["entropy", "energy-asymmetric", "pressure-entropy"])
def test_snapshot_names_the_formulation_that_ran(tmp_path, name):
    out = os.fspath(tmp_path / name)
    run_scene("sod", dim=1, n=40, backend="warp", t_end=0.01, out=out, progress=False,
              settings=[f"formulation={name}"])
    written = read_snapshot(os.path.join(out, "snapshot_0001.hdf5"))["parameters"]["Formulation"]
    assert written == formulation(name).DESCRIPTION
    assert re.match(rf"{re.escape(name)}[ :]", written)


def test_every_formulation_module_defines_the_interface():
    for name in FORMULATIONS:
        module = formulation(name)
        assert module.NAME == name and module.THERMAL in ("entropy", "energy") and module.DESCRIPTION
    with pytest.raises(KeyError):
        formulation("sph-of-the-future")
