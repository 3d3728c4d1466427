"""The demos' bad input: a one-line error and exit status 2, never a traceback (here the Noh convergence
demo's --plot-only, which reads runs saved in a folder)."""

import json
import os
import subprocess
import sys

import pytest

DEMO = os.path.join(os.path.dirname(__file__), os.pardir, "demos", "noh_convergence.py")
RECORD = {"n": 12, "n_particles": 7227, "time": 0.6, "metrics": {}, "backend": "taichi", "device": "cpu",
          "precision": "f64", "scheme": "seed"}


@pytest.mark.parametrize("files, message", [
    ({}, "no runs in"),
    ({"noh3d_n12_seed.json": "{broken"}, "not a readable run"),
    ({"noh3d_n12_foo.json": json.dumps({"n": 12, "scheme": "foo"})}, "unknown scheme 'foo'"),
    ({"noh3d_n12_seed.json": json.dumps({"n": 12, "scheme": "seed"})}, "no backend, device, metrics"),
    ({"noh3d_n12_seed.json": json.dumps(RECORD)}, "noh3d_n12_seed.npz"),  # the sample lost
])
def test_noh_convergence_plot_only_rejects_what_it_did_not_write(tmp_path, files, message):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    result = subprocess.run([sys.executable, DEMO, "--plot-only", "--out", str(tmp_path)], capture_output=True,
                            text=True)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "error:" in lines[0] and message in lines[0], result.stderr
    assert sorted(os.listdir(tmp_path)) == sorted(files)  # nothing written, nothing removed
