#!/usr/bin/env bash
# The GPU checks of a refactor, run on the device machine from the project's root after the wheels are staged
# (../shared/gpu/README.md): `gpusph bench throughput` of the code before (a copy in _baseline/) and after,
# interleaved on the same warm machine, then the CUDA test suite. Usage: bash docs/bench/gpu_check.sh bench|tests-a|tests-b
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
case "$1" in
  bench)
    for backend in warp taichi; do
      for code in baseline refactor; do
        dir=$PWD; [ "$code" = baseline ] && dir=$PWD/_baseline
        (cd "$dir" && PYTHONPATH=/tmp/site:$dir python -m gpusph bench throughput --device cuda --backend "$backend" \
           --precision f32,f64 --n 1e6,1e7 --steps 30 --out "$OUT/$code-$backend") 2>&1 | grep -v "^\[Taichi\]" | tail -6
      done
    done ;;
  tests-a) GPUSPH_TEST_DEVICES=cuda timeout 570 python -m pytest -q -p no:cacheprovider \
             $(ls tests/test_*.py | sed -n '1,22p') 2>&1 | tee "$OUT/pytest_a.txt" | tail -15 ;;
  tests-b) GPUSPH_TEST_DEVICES=cuda timeout 570 python -m pytest -q -p no:cacheprovider \
             $(ls tests/test_*.py | sed -n '23,$p') 2>&1 | tee "$OUT/pytest_b.txt" | tail -15 ;;
esac
