#!/usr/bin/env bash
# The GPU checks, run on the device machine from the project's root after the wheels are staged
# (../shared/gpu/README.md). Usage: bash docs/bench/gpu_check.sh bench|sedov|tests|gravity|render|combo
#   bench: `gpusph bench throughput` of the code before the declare-once refactor (a copy in _baseline/; any
#          other code NAME but current and levels1 is a copy in _NAME/) and of this code (and this code with one
#          grid level), interleaved on the same warm machine; BENCH_BACKENDS picks the frameworks;
#   sedov3d: `gpusph run sedov --dim 3` at one resolution with individual steps and with the global step;
#   sedov: `gpusph bench timesteps` on the 3D Sedov blast (global step, individual steps, no limiter);
#   tests: the CUDA cases of the test suite (-k cuda), four shards at once, each with its own kernel caches;
#   gravity: `gpusph bench gravity` on CUDA, one SPH + tree step at 1e7 particles, Evrard 1e5 to t = 3;
#   render: SPH-interpolated slice and column images of 1e5..1e7 particles (docs/bench/render_timing.py).
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader
case "$1" in
  bench)  # BENCH_SPECS: "precision sizes" pairs; BENCH_CODES: of baseline, current, levels1 (one grid level)
    specs=${BENCH_SPECS:-"f32 1e6,4e6 f64 1e6"}
    set -- $specs
    while [ $# -ge 2 ]; do
      precision=$1; sizes=$2; shift 2
      for backend in ${BENCH_BACKENDS:-warp taichi}; do
        for code in ${BENCH_CODES:-baseline current levels1}; do
          dir=$PWD/_$code; extra=(); [ "$code" = current ] || [ "$code" = levels1 ] && dir=$PWD
          [ "$code" = levels1 ] && extra=(--set grid_levels=1)
          (cd "$dir" && PYTHONPATH=/tmp/site:$dir python -m gpusph bench throughput --device cuda --backend "$backend" \
             --precision "$precision" --n "$sizes" --steps 30 "${extra[@]}" --out "$OUT/$code-$backend-$precision") 2>&1 \
             | grep -E "^\| (warp|taichi) " | sed "s/^/$code /"
        done
      done
    done ;;
  sedov3d)  # one Sedov 3D run per time-stepping mode at resolution $2, each within $3 s
    for mode in individual global; do
      timeout "${3:-200}" python -m gpusph run sedov --dim 3 --n "${2:-128}" --device cuda --backend "${4:-warp}" \
        --precision f32 --set time_steps=$mode --out /tmp/sedov-$mode --quiet --json > "$OUT/sedov$2-$mode.json" 2>&1
      echo "$mode rc=$?"; cp /tmp/sedov-$mode/diagnostics.csv "$OUT/sedov$2-$mode-diagnostics.csv" 2>/dev/null
      tail -c 700 "$OUT/sedov$2-$mode.json"; echo
    done ;;
  sedov)
    python -m gpusph bench timesteps --device cuda --backend "${2:-warp}" --precision f32 \
      --scenes "${3:-sedov:3:64,sedov:3:128}" --out "$OUT/sedov-${2:-warp}" 2>&1 | grep -v "^\[Taichi\]" | tail -12 ;;
  gravity)
    python -m gpusph bench gravity --device cuda --backend "${2:-warp}" --n 1000000 --sizes 1e5,1e6,1e7 \
      --direct-limit 1e6 --out "$OUT/gravity-${2:-warp}" 2>&1 | grep -v "^\[Taichi\]" | tail -22
    python docs/bench/gravity_step.py 268 "${2:-warp}" cuda f32 2>&1 | tail -1 | tee "$OUT/gravity_step.json"
    timeout "${3:-240}" python -m gpusph run evrard --n 58 --device cuda --backend "${2:-warp}" --precision f32 \
      --out /tmp/evrard58 --quiet --json > "$OUT/evrard58.json" 2>&1; cp /tmp/evrard58/diagnostics.csv "$OUT/evrard58_diagnostics.csv"; tail -c 600 "$OUT/evrard58.json" ;;
  render)  # SPH-interpolated images of 1e5..1e7 particles at 512^2 pixels, each framework
    for backend in warp taichi; do
      python docs/bench/render_timing.py "$backend" cuda f32 "${2:-1e5,1e6,1e7}" 2>&1 | grep '^{' | tee -a "$OUT/render.jsonl"
    done ;;
  combo)  # what one call of a short device budget can hold: the CUDA suite, then the 1e7 gravity step
    bash "$0" tests 4 "${2:-330}"
    python docs/bench/gravity_step.py 268 warp cuda f32 2>&1 | tail -1 | tee "$OUT/gravity_step_warp.json" ;;
  tests)
    files=($(ls tests/test_*.py)); shards=${2:-4}
    for k in $(seq 0 $((shards - 1))); do
      mine=(); for i in "${!files[@]}"; do [ $((i % shards)) = "$k" ] && mine+=("${files[$i]}"); done
      (export WARP_CACHE_PATH=/tmp/warp-cache-$k TI_OFFLINE_CACHE_FILE_PATH=/tmp/ti-cache-$k GPUSPH_CACHE=/tmp/glass-$k
       GPUSPH_TEST_DEVICES=cuda timeout "${3:-540}" python -m pytest -q -p no:cacheprovider -k cuda "${mine[@]}" \
         > "$OUT/pytest_$k.txt" 2>&1) &
    done
    wait
    for k in $(seq 0 $((shards - 1))); do echo "shard $k: $(tail -n 1 "$OUT/pytest_$k.txt")"; done
    grep -h "^FAILED\|^ERROR" "$OUT"/pytest_*.txt | head -40 ;;
esac
