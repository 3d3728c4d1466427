"""Time SPH-interpolated images (gpusph.render.images) of a uniform random periodic box of N particles: a slice
and a column at RESOLUTION^2 pixels, each timed after a first (compiling) call. Prints one JSON line per N.
Usage: python docs/bench/render_timing.py BACKEND DEVICE PRECISION N[,N...] [RESOLUTION]"""
import json
import sys
import time

import numpy as np

from gpusph.render.images import ImageMaker

backend, device, precision, sizes = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
resolution = int(sys.argv[5]) if len(sys.argv) > 5 else 512
for n in (int(float(s)) for s in sizes.split(",")):
    rng = np.random.default_rng(1)
    pos = rng.random((n, 3))
    h = np.full(n, (3 * 48 / (4 * np.pi * n)) ** (1 / 3))  # 48 neighbours at rho = 1
    data = {"header": {"Dimension": 3, "Time": 0.0, "BoxSizeVector": np.ones(3), "BoxOrigin": np.zeros(3),
                       "Periodic": np.ones(3)}, "parameters": {"kernel": "cubic"}, "Coordinates": pos,
            "SmoothingLength": h, "Masses": np.full(n, 1.0 / n), "Density": np.ones(n),
            "InternalEnergy": np.ones(n), "Velocities": np.zeros((n, 3))}
    maker = ImageMaker(data, backend, device, precision)
    row = {"backend": backend, "device": device, "precision": precision, "n": n, "pixels": resolution ** 2}
    for kind, draw in (("slice", lambda: maker.slice("density", 2, 0.5, resolution)),
                       ("column", lambda: maker.column("density", 2, resolution))):
        draw()
        start = time.perf_counter()
        image = draw()
        row[f"{kind}_s"] = round(time.perf_counter() - start, 4)
        row[f"{kind}_mean"] = float(np.mean(image.values))  # 1 for both: rho = 1 in a unit box
    print(json.dumps(row), flush=True)
