"""Small initial conditions for the tests."""

import numpy as np

from gpusph import Domain, Parameters, Particles, Simulation
from gpusph.scenes.lattice import cubic_lattice


def lattice_box(dim, cells, rho=1.0, pressure=1.0, gamma=5.0 / 3.0, box=1.0):
    """A periodic box of side ``box`` holding a cubic lattice of ``cells`` per side."""
    spacing = box / cells
    pos = cubic_lattice((0.0, 0.0, 0.0), (box, box, box), spacing, dim)
    n = len(pos)
    mass = np.full(n, rho * box ** dim / n)
    entropy = np.full(n, pressure / rho ** gamma)
    domain = Domain(dim, (0.0, 0.0, 0.0), tuple(box if a < dim else 0.0 for a in range(3)),
                    tuple(a < dim for a in range(3)))
    return Particles(pos=pos, vel=np.zeros_like(pos), mass=mass, entropy=entropy, h=np.full(n, 2.0 * spacing)), domain


def parameter_row(**values):
    """The run-time parameter row ``params`` with the given entries (by name, as in REAL_PARAMETERS), zeros
    elsewhere: for formulas that read it, on the NumPy binding."""
    from gpusph.source.fields import PARAMETER_INDEX

    row = np.zeros(PARAMETER_INDEX["N_PARAMS"])
    for name, value in values.items():
        row[PARAMETER_INDEX[f"P_{name.upper()}"]] = value
    return row


def make_sim(particles, domain, target, precision="f64", **parameters):
    backend, device = target
    return Simulation(particles, domain, Parameters(**parameters), backend=backend, device=device,
                      precision=precision)


def by_id(data):
    """Particle data sorted by particle id (the engine keeps particles sorted by cell)."""
    order = np.argsort(data["ids"])
    return {k: v[order] for k, v in data.items()}
