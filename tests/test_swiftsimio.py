"""Snapshots swiftsimio reads (``--set snapshot_format=swift``): SWIFT's header and unit metadata, every
quantity with its dimension and the file's values; the default GADGET header keeps the unit metadata too."""

import h5py
import numpy as np
import pytest

from gpusph.io.snapshot import read_snapshot
from gpusph.render.images import ImageMaker
from gpusph.run import run_scene

swiftsimio = pytest.importorskip("swiftsimio")


def _snapshot(tmp_path, fmt):
    out = tmp_path / fmt
    run_scene("sedov", 3, 16, backend="taichi", precision="f64", t_end=0.01, snap_every=0.01, out=str(out),
              progress=False, settings=[f"snapshot_format={fmt}", "time_steps=global"])
    return out / "snapshot_0001.hdf5"


def test_swiftsimio_reads_every_quantity_with_its_units(tmp_path):
    path = _snapshot(tmp_path, "swift")
    ours = read_snapshot(path)
    data = swiftsimio.load(str(path))
    assert data.metadata.time.value == pytest.approx(0.01, rel=1e-12)
    assert np.allclose(data.metadata.boxsize.value, 1.0) and len(data.metadata.boxsize) == 3
    gas = data.gas
    raw = h5py.File(path)["PartType0"]
    for name, attribute, units in (("Coordinates", "coordinates", "cm"), ("Velocities", "velocities", "cm/s"),
                                   ("Masses", "masses", "g"), ("Density", "densities", "g/cm**3"),
                                   ("InternalEnergy", "internal_energies", "cm**2/s**2"),
                                   ("SmoothingLength", "smoothing_lengths", "cm"),
                                   ("Pressure", "pressures", "g/(cm*s**2)")):
        values = getattr(gas, attribute)
        assert values.units == swiftsimio.objects.unyt.Unit(units), name  # code units: 1 cm, 1 g, 1 s
        assert np.array_equal(values.value, raw[name][()]), name  # the file's own values (periodic: [0, 1))
    entropy = gas.entropies  # A = P / rho^gamma: M^(1 - gamma) L^(3 gamma - 1) t^-2
    assert (entropy * gas.densities ** (5.0 / 3.0)).units == gas.pressures.units
    assert np.array_equal(entropy.value, raw["Entropy"][()])
    # our read gives the run's frame back, and the header's one-element arrays their values
    assert ours["header"]["Time"] == pytest.approx(0.01) and int(ours["header"]["Dimension"]) == 3
    assert "Densities" not in ours and np.array_equal(ours["Density"], raw["Density"][()])


def test_swiftsimio_projection_matches_ours_in_mass(tmp_path):
    """swiftsimio's own projection of the masses and gpusph's column density hold the box's mass alike."""
    from swiftsimio.visualisation.projection import project_gas

    path = _snapshot(tmp_path, "swift")
    theirs = project_gas(swiftsimio.load(str(path)), resolution=48, project="masses", parallel=False)
    column = ImageMaker(str(path), "taichi", "cpu", "f64").column("density", axis=2, resolution=48)
    total = read_snapshot(path)["Masses"].sum()
    assert np.mean(theirs.value) == pytest.approx(total, rel=1e-3)  # the unit box: mean column = mass
    assert np.mean(column.values) == pytest.approx(total, rel=1e-3)


def test_gadget_header_keeps_the_unit_metadata(tmp_path):
    path = _snapshot(tmp_path, "gadget")
    with h5py.File(path) as f:
        assert np.ndim(f["Header"].attrs["Time"]) == 0 and np.ndim(f["Header"].attrs["BoxSize"]) == 0  # GADGET's
        assert list(f["Units"].attrs["Unit length in cgs (U_L)"]) == [1.0]
        density = f["PartType0"]["Density"].attrs
        assert (density["U_M exponent"][0], density["U_L exponent"][0], density["U_t exponent"][0]) == (1, -3, 0)
        assert "Densities" not in f["PartType0"]
