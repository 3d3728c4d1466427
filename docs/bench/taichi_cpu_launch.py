"""The cost of one launch of a trivial Taichi CPU kernel, parallel and serialized, at 32768, 1000 and 1 elements.
Usage: python docs/bench/taichi_cpu_launch.py"""
import time, taichi as ti, numpy as np
ti.init(arch=ti.cpu, cpu_max_num_threads=2, offline_cache=True, log_level=ti.WARN)
a = ti.ndarray(ti.f32, 32768)
@ti.kernel
def k(n: ti.i32, a: ti.types.ndarray()):
    for i in range(n):
        a[i] = a[i] * 1.0001
@ti.kernel
def k_serial(n: ti.i32, a: ti.types.ndarray()):
    ti.loop_config(serialize=True)
    for i in range(n):
        a[i] = a[i] * 1.0001
@ti.kernel
def k_block(n: ti.i32, a: ti.types.ndarray()):
    ti.loop_config(block_dim=4096)
    for i in range(n):
        a[i] = a[i] * 1.0001
for f in (k, k_serial, k_block):
    for n in (32768, 1000, 1):
        f(n, a); ti.sync()
        t = time.perf_counter()
        for _ in range(200): f(n, a)
        ti.sync()
        print(f.__name__, n, round((time.perf_counter() - t) / 200 * 1e6, 1), "us")
