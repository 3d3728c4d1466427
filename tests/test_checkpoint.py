"""Checkpoints and restarts: a run stopped (--max-steps, a STOP file, SIGTERM) and resumed with --resume ends in
the same snapshot and diagnostics, to the bit, as the uninterrupted run; the global step and individual time
steps (resumed in the middle of a synchronisation interval), self-gravity's tree, Warp and Taichi."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest


def gpusph(*args):
    return subprocess.run([sys.executable, "-m", "gpusph", *args], capture_output=True, text=True)


def final_state(out):
    last = sorted(n for n in os.listdir(out) if n.startswith("snapshot_"))[-1]
    with h5py.File(os.path.join(out, last)) as f:
        data = {k: f["PartType0"][k][()] for k in f["PartType0"]}
        data["Time"] = f["Header"].attrs["Time"]
    with open(os.path.join(out, "diagnostics.csv")) as f:
        rows = [r for r in csv.reader(f)]
    return data, rows


def assert_same_run(a, b):
    (data_a, rows_a), (data_b, rows_b) = final_state(a), final_state(b)
    assert data_a.keys() == data_b.keys()
    for key in data_a:
        np.testing.assert_array_equal(data_a[key], data_b[key], err_msg=key)
    assert rows_a == rows_b


@pytest.mark.parametrize("scene,backend", [(["sod", "--dim", "1", "--n", "160", "--precision", "f64"], "warp"),
                                           (["sedov", "--dim", "2", "--n", "32", "--precision", "f32"], "taichi"),
                                           (["evrard", "--n", "16", "--t-end", "0.4", "--precision", "f64"], "warp")])
def test_a_resumed_run_equals_the_uninterrupted_one(tmp_path, scene, backend):
    whole, parts = tmp_path / "whole", tmp_path / "parts"
    assert gpusph("run", *scene, "--backend", backend, "--out", str(whole), "--quiet").returncode == 0
    first = gpusph("run", *scene, "--backend", backend, "--out", str(parts), "--quiet", "--max-steps", "15")
    assert first.returncode == 0 and (parts / "checkpoint.hdf5").exists()
    record = json.loads((parts / "gpusph_run.json").read_text())
    assert record["steps"] == 15 and record["time"] < record["t_end"]
    resumed = gpusph("run", scene[0], "--resume", str(parts), "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert_same_run(whole, parts)


def test_a_stop_file_or_sigterm_checkpoints_at_the_end_of_the_step(tmp_path):
    scene = ["sod", "--dim", "1", "--n", "160", "--backend", "warp"]
    whole, stopped = tmp_path / "whole", tmp_path / "stopped"
    assert gpusph("run", *scene, "--out", str(whole), "--quiet").returncode == 0
    stopped.mkdir()
    (stopped / "STOP").write_text("")  # there before the run: it stops after its first step
    result = gpusph("run", *scene, "--out", str(stopped), "--quiet")
    assert result.returncode == 130 and "--resume" in result.stderr and "Traceback" not in result.stderr
    record = json.loads((stopped / "gpusph_run.json").read_text())
    assert record["status"] == "interrupted" and record["time"] > 0 and not (stopped / "STOP").exists()
    resumed = gpusph("run", "sod", "--resume", str(stopped), "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert_same_run(whole, stopped)
    # SIGTERM (a batch scheduler's stop) while the run steps: it too ends its step and leaves a checkpoint
    longer = [*scene, "--t-end", "4", "--snap-every", "1", "--quiet"]
    signalled, reference = tmp_path / "signalled", tmp_path / "reference"
    process = subprocess.Popen([sys.executable, "-m", "gpusph", "run", *longer, "--out", str(signalled)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # the record says "running" once the run takes stops at the end of a step (and until its last record is
    # written); the signal then comes early in a loop of over a second, not after it in the process's exit
    marker = signalled / "gpusph_run.json"
    for _ in range(600):
        if marker.exists() or process.poll() is not None:
            break
        time.sleep(0.1)
    time.sleep(0.2)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=300)
    assert process.returncode in (143, 0) and "Traceback" not in err, err  # 0: it ended before the signal
    if process.returncode == 143:
        assert json.loads((signalled / "gpusph_run.json").read_text())["status"] == "interrupted"
        assert gpusph("run", "sod", "--resume", str(signalled), "--quiet").returncode == 0
    assert gpusph("run", *longer, "--out", str(reference)).returncode == 0
    assert_same_run(reference, signalled)


def test_resume_refuses_what_it_cannot_continue(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    result = gpusph("run", "sod", "--resume", str(empty))
    assert result.returncode == 2 and "no checkpoint.hdf5" in result.stderr
    out = tmp_path / "sod"
    assert gpusph("run", "sod", "--dim", "1", "--n", "160", "--backend", "warp", "--out", str(out), "--quiet",
                  "--max-steps", "5").returncode == 0
    result = gpusph("run", "noh", "--resume", str(out))
    assert result.returncode == 2 and "of scene sod, not noh" in result.stderr


def test_a_checkpoint_at_an_output_between_sub_steps_resumes_without_writing_it_again(tmp_path, monkeypatch):
    """With individual time steps a snapshot between two sub-steps is the drifted state while its checkpoint
    holds the sub-step before: the run resumed from it writes that snapshot once and ends as the uninterrupted
    run, to the bit."""
    import shutil

    import gpusph.run as run_module
    from gpusph.io.checkpoint import read_checkpoint

    scene = dict(scene="sedov", dim=2, n=32, backend="warp", precision="f64", t_end=0.006, snap_every=0.002,
                 settings=["time_steps=individual"], progress=False)
    whole, parts = tmp_path / "whole", tmp_path / "parts"
    run_module.run_scene(**scene, out=str(whole))
    written = run_module.write_diagnostics
    copied = []

    def copy_after_the_first_output(path, rows):  # checkpoint() writes the diagnostics after the checkpoint
        written(path, rows)
        if not copied and os.path.exists(tmp_path / "live" / "checkpoint.hdf5"):
            if read_checkpoint(str(tmp_path / "live"))[2].get("output_time") == pytest.approx(0.002):
                shutil.copytree(tmp_path / "live", parts, ignore=shutil.ignore_patterns(".gpusph.lock"))
                copied.append(True)

    monkeypatch.setattr(run_module, "write_diagnostics", copy_after_the_first_output)
    run_module.run_scene(**scene, out=str(tmp_path / "live"))
    monkeypatch.undo()
    assert copied
    arrays, host, record = read_checkpoint(str(parts))
    assert host["time"] < 0.002 and record["snapshots"][-1] == "snapshot_0001.hdf5"
    run_module.run_scene("sedov", out=str(parts), resume=True, progress=False)
    assert sorted(n for n in os.listdir(whole) if n.startswith("snapshot_")) == \
        sorted(n for n in os.listdir(parts) if n.startswith("snapshot_"))
    assert_same_run(whole, parts)
