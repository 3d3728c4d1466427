#!/usr/bin/env bash
# The GPU checks, run on the device machine from the project's root after the wheels are staged
# (../shared/gpu/README.md; what the tests import beyond the frameworks: h5py==3.16.0 mpi4py==4.1.2 mpich==5.0.2
# hypothesis attrs sortedcontainers pyyaml matplotlib contourpy cycler fonttools kiwisolver pyparsing
# python-dateutil six pillow packaging, in batches of at most 57 MiB so that a batch and the tree fit one call).
# Usage: bash docs/bench/gpu_check.sh bench|sedov3d|sedov|tests|gravity|render|mpi|stress|cache|combo
#   bench: `gpusph bench throughput` of the code before the declare-once refactor (a copy in _baseline/; any
#          other code NAME but current and levels1 is a copy in _NAME/) and of this code (and this code with one
#          grid level), interleaved on the same warm machine; BENCH_BACKENDS picks the frameworks;
#   sedov3d: `gpusph run sedov --dim 3` at one resolution with individual steps and with the global step;
#   sedov: `gpusph bench timesteps` on the 3D Sedov blast (global step, individual steps, no limiter);
#   tests: the CUDA cases of the test suite (-k cuda), $2 shards at once and one per framework for the MPI
#          cases, each with its own kernel caches;
#   gravity: `gpusph bench gravity` on CUDA, one SPH + tree step at 1e7 particles, Evrard 1e5 to t = 3;
#   render: SPH-interpolated slice and column images of 1e5..1e7 particles (docs/bench/render_timing.py);
#   mpi: the uniform box on one process and on two ranks sharing the one GPU (docs/bench/mpi_scaling.py);
#   stress: the full `gpusph stress` battery on CUDA, one process per framework, each within $2 s;
#   cache: Taichi's CUDA results with a cold kernel cache, then warm, then with the cache off (twice), and with
#          fast math off (cold, warm): three chains at once.
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1
# MPICH's wheel keeps its launcher and libmpi in the wheel's data scheme, which `pip --target` drops (and the
# machine's own Open MPI mpiexec refuses root): the wheel unpacked on its own, its bin/ and lib/ put first
wheel=$(ls /tmp/gpu-stage/wheels/mpich-*.whl 2>/dev/null | head -n 1)
if [ -n "$wheel" ]; then
  mpich=/tmp/mpich/$(basename "$wheel" | cut -d- -f1,2).data/data
  [ -x "$mpich/bin/mpiexec" ] || { python3 -m zipfile -e "$wheel" /tmp/mpich && chmod +x "$mpich"/bin/*; }
  export PATH=$mpich/bin:$PATH LD_LIBRARY_PATH=$mpich/lib:${LD_LIBRARY_PATH:-}
fi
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
  mpi)  # $2 particles, $3 timed steps; two ranks share GPU 0 (pick_local_gpu's round robin over one device)
    for backend in ${BENCH_BACKENDS:-warp taichi}; do
      timeout 150 python docs/bench/mpi_scaling.py "${2:-1e6}" "$backend" cuda f32 "${3:-10}" 2>&1 | grep '^{' \
        | tee -a "$OUT/mpi_gpu.jsonl"
      timeout 150 mpiexec -n 2 python docs/bench/mpi_scaling.py "${2:-1e6}" "$backend" cuda f32 "${3:-10}" 2>&1 \
        | grep '^{' | tee -a "$OUT/mpi_gpu.jsonl"
    done ;;
  stress)
    for backend in warp taichi; do
      (export WARP_CACHE_PATH=/tmp/warp-cache-s$backend TI_OFFLINE_CACHE_FILE_PATH=/tmp/ti-cache-s$backend
       timeout "${2:-480}" python -m gpusph stress --device cuda --backend "$backend" --out "/tmp/stress-$backend" \
         > "$OUT/stress_$backend.log" 2>&1; echo "stress $backend rc=$?" >> "$OUT/stress_$backend.log"
       cp "/tmp/stress-$backend/stress.md" "$OUT/stress_$backend.md" 2>/dev/null) &
    done
    wait; tail -n 3 "$OUT"/stress_*.log ;;
  cache)  # Taichi's CUDA bits from a cold kernel cache, a warm one and none, with fast math and without
    probe() { timeout 150 python docs/bench/taichi_launch_paths.py fp individual cuda 2>&1 | tail -n 1; }
    { echo "cold: $(TI_OFFLINE_CACHE_FILE_PATH=/tmp/ti-cold-a probe)"
      echo "warm: $(TI_OFFLINE_CACHE_FILE_PATH=/tmp/ti-cold-a probe)"; } > /tmp/cache_a.txt &
    { echo "uncached: $(TI_OFFLINE_CACHE=0 probe)"
      echo "uncached again: $(TI_OFFLINE_CACHE=0 probe)"; } > /tmp/cache_b.txt &
    { echo "no fast math, cold: $(PROBE_FAST_MATH=0 TI_OFFLINE_CACHE_FILE_PATH=/tmp/ti-cold-c probe)"
      echo "no fast math, warm: $(PROBE_FAST_MATH=0 TI_OFFLINE_CACHE_FILE_PATH=/tmp/ti-cold-c probe)"; } \
      > /tmp/cache_c.txt &
    wait; cat /tmp/cache_a.txt /tmp/cache_b.txt /tmp/cache_c.txt | tee "$OUT/taichi_cache.txt" ;;
  combo)  # what one call of a short device budget can hold: the CUDA suite, then the 1e7 gravity step
    bash "$0" tests 4 "${2:-330}"
    python docs/bench/gravity_step.py 268 warp cuda f32 2>&1 | tail -1 | tee "$OUT/gravity_step_warp.json" ;;
  tests)  # $2 shards of the test files; the MPI cases (each starts processes that compile) in one shard per framework
    files=($(ls tests/test_*.py | grep -v test_parallel)); shards=${2:-4}; limit=${3:-540}
    shard() {  # name, pytest arguments...
      local name=$1; shift
      (export WARP_CACHE_PATH=/tmp/warp-cache-$name TI_OFFLINE_CACHE_FILE_PATH=/tmp/ti-cache-$name GPUSPH_CACHE=/tmp/glass-$name
       GPUSPH_TEST_DEVICES=cuda timeout "${limit}" python -m pytest -q -p no:cacheprovider "$@" > "$OUT/pytest_$name.txt" 2>&1) &
    }
    for k in $(seq 0 $((shards - 1))); do
      mine=(); for i in "${!files[@]}"; do [ $((i % shards)) = "$k" ] && mine+=("${files[$i]}"); done
      shard "$k" -k cuda "${mine[@]}"
    done
    shard mpi-warp -k "cuda and warp" tests/test_parallel.py
    shard mpi-taichi -k "cuda and taichi" tests/test_parallel.py
    wait
    for f in "$OUT"/pytest_*.txt; do echo "$(basename "$f"): $(tail -n 1 "$f")"; done
    grep -h "^FAILED\|^ERROR" "$OUT"/pytest_*.txt | head -40 ;;
esac
