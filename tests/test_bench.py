"""The benchmark suite's own logic (its numbers are measured by `gpusph bench`, not here)."""

import json
import subprocess
import sys

import pytest

from gpusph.bench.accuracy import pareto_front
from gpusph.bench.compare import time_at_error


def test_pareto_front_keeps_only_unbeaten_points():
    points = [(1.0, 0.5), (2.0, 0.6), (3.0, 0.1), (0.5, 0.9), (4.0, 0.1)]
    assert sorted(pareto_front(points)) == [0, 2, 3]


def test_time_at_error_interpolates_in_log_log():
    runs = [{"L1_density": 1e-2, "wall_s": 1.0}, {"L1_density": 1e-3, "wall_s": 100.0}]
    assert time_at_error(runs, 1e-2) == pytest.approx(1.0)
    assert time_at_error(runs, 10 ** -2.5) == pytest.approx(10.0)
    assert time_at_error(runs, 1e-4) == pytest.approx(1e4)  # extrapolated along the last segment


def test_bench_throughput_command_writes_results(tmp_path):
    result = subprocess.run([sys.executable, "-m", "gpusph", "bench", "throughput", "--backend", "warp",
                             "--precision", "f64", "--n", "2000", "--steps", "1", "--out", str(tmp_path)],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    data = json.loads((tmp_path / "throughput.json").read_text())
    record = data["results"][0]
    assert record["backend"] == "warp" and record["particle_steps_per_s"] > 0
    assert 0 < record["candidate_efficiency"] <= 1 and record["neighbours_mean"] > 30
    assert "| warp | cpu | f64 |" in result.stdout


def test_bench_rejects_bad_lists():
    result = subprocess.run([sys.executable, "-m", "gpusph", "bench", "throughput", "--backend", "cupy"],
                            capture_output=True, text=True)
    assert result.returncode == 2 and "not one of" in result.stderr and "Traceback" not in result.stderr


def test_defaults_bench_marks_each_scenes_front(monkeypatch):
    """The candidate-defaults sweep on a tiny Sod tube: every candidate runs, its settings reach the run, and
    each scene's Pareto front is marked; the KH history metric is the fitted rate against the linear one."""
    from gpusph.bench import accuracy

    monkeypatch.setattr(accuracy, "DEFAULT_SCENES", (("sod", 1, (40,), "L1_density"),))
    records = accuracy.run_defaults("taichi", "cpu", "f64", log=lambda *_: None)
    assert [r["candidate"] for r in records] == [name for name, _ in accuracy.DEFAULT_CANDIDATES]
    assert "n_neighbours=6.0" in records[2]["settings"]
    assert all(r["error"] > 0 for r in records) and any(r["on_front"] for r in records)
    front = [(r["wall_s"], r["error"]) for r in records if r["on_front"]]
    for r in records:  # nothing off the front beats a point on it in both time and error
        if not r["on_front"]:
            assert any(t <= r["wall_s"] and e <= r["error"] for t, e in front)
    times = [0.02 * k for k in range(16)]
    history = [(t, {"mode_amplitude": 0.01 * 2.0 ** (10 * t)}) for t in times]
    kh = accuracy.history_metrics("kh", {"history": history, "metrics": {"linear_growth_rate": 10 * 0.6931}})
    assert kh["growth_rate_error"] == pytest.approx(10 * 0.693147 / (10 * 0.6931) - 1, abs=1e-6)
