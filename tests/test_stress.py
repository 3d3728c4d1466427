"""``gpusph stress``: the quick battery passes on both CPU backends, and its judge fails what it must fail."""

import json
import subprocess
import sys

from gpusph import stress


def test_the_quick_battery_passes_on_both_backends(tmp_path):
    out = tmp_path / "stress"
    result = subprocess.run([sys.executable, "-m", "gpusph", "stress", "--quick", "--backend", "taichi,warp",
                             "--out", str(out)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    records = json.loads((out / "stress.json").read_text())["cases"]
    assert len(records) == 2 * len(stress.QUICK) and all(r["passed"] and r["result"] == "pass" for r in records)
    assert {r["backend"] for r in records} == {"taichi", "warp"}
    for r in records:  # every check a case makes is there, with its value
        assert {"outcome", "finite", "kept", "energy", "momentum", "h"} <= set(r["checks"])
    assert "| sedov E=1e10 |" in (out / "stress.md").read_text()


def test_the_judge_fails_a_broken_bound_and_a_wrong_cause():
    """A bound the run cannot meet fails that check alone; a stop whose message is not the expected cause
    fails the outcome; a refused input with the expected cause passes."""
    tight = stress.Case("tight", ("sod", 1, 160, ()), t_end=0.05, energy=0.0, momentum=0.0)
    record = stress.run_case(tight, "warp")
    assert not record["passed"]
    assert not record["checks"]["energy"]["passed"] and record["checks"]["finite"]["passed"]
    wrong = stress.Case("wrong cause", ("sod", 1, 160, ("n_neighbours=2",)), expect="half the periodic box")
    assert not stress.run_case(wrong, "warp")["checks"]["outcome"]["passed"]
    right = stress.Case("right cause", ("sod", 1, 160, ("n_neighbours=2",)), expect="cannot be met")
    assert stress.run_case(right, "warp")["passed"]


def test_every_case_is_named_once_and_the_quick_ones_are_a_subset():
    names = [c.name for c in stress.CASES]
    assert len(names) == len(set(names)) and {c.name for c in stress.QUICK} <= set(names)
    from gpusph.physics.formulations import NAMES
    from gpusph.physics.kernels import KERNELS

    assert all(any(c.name.startswith(f"{k},") for c in stress.CASES) for k in KERNELS)
    assert all(f"formulation {f} on Sod" in names for f in NAMES)
