"""The gallery: every scene run at a small resolution and drawn as an SPH-interpolated image of its end state
(``gpusph.render.images``: slices through 3D runs or their column density, a 2D run's plane).

    python demos/gallery.py                      # every scene, on the CPU (a few minutes on 2 cores)
    python demos/gallery.py --only sedov gresho  # some of them
    python demos/gallery.py --device cuda --scale 2

Writes demos/output/gallery/<scene>.png (and each run's directory beside it); ``--docs`` writes the PNGs to
docs/img/gallery/ instead, where the README's gallery takes them from.
"""

import argparse
import glob
import os
import sys
import time

from gpusph.errors import UserError
from gpusph.render.images import ImageMaker, draw_image, image_of
from gpusph.run import run_scene

# scene -> (dim, n at --scale 1, t_end or None for the scene's, --set settings, image kind, quantity, axis)
GALLERY = {
    "sod": (3, 32, None, [], "slice", "density", "z"),
    "sedov": (3, 32, None, [], "slice", "density", "z"),
    "noh": (2, 80, None, [], "slice", "density", "z"),
    "gresho": (2, 64, None, [], "slice", "speed", "z"),
    "square": (2, 48, None, ["formulation=pressure-entropy"], "slice", "density", "z"),
    "kh": (2, 64, None, [], "slice", "density", "z"),
    "blob": (3, 4, 2.9, [], "column", "density", "y"),
    "mixing": (3, 32, None, [], "slice", "entropy", "z"),
    "evrard": (3, 24, 0.8, [], "column", "density", "z"),
    "polytrope": (3, 16, None, [], "slice", "density", "z"),
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", nargs="+", default=list(GALLERY), choices=list(GALLERY))
    parser.add_argument("--scale", type=float, default=1.0, help="resolution factor on every scene's n")
    parser.add_argument("--backend", default=None, choices=("warp", "taichi"))
    parser.add_argument("--device", default=None, choices=("cpu", "cuda"))
    parser.add_argument("--resolution", type=int, default=400, help="image pixels along the longer side")
    parser.add_argument("--docs", action="store_true", help="write the PNGs to docs/img/gallery/")
    args = parser.parse_args(argv)
    root = os.path.dirname(os.path.abspath(__file__))
    out = os.path.join(root, "output", "gallery")
    images = os.path.join(root, "..", "docs", "img", "gallery") if args.docs else out
    os.makedirs(images, exist_ok=True)
    try:
        for scene in args.only:
            dim, n, t_end, settings, kind, quantity, axis = GALLERY[scene]
            n = max(1, round(n * args.scale))
            run_dir = os.path.join(out, scene)
            start = time.perf_counter()
            summary = run_scene(scene, dim=dim, n=n, backend=args.backend, device=args.device, precision="f32",
                                t_end=t_end, out=run_dir, settings=settings, progress=False)
            ran = time.perf_counter() - start
            last = sorted(glob.glob(os.path.join(run_dir, "snapshot_*.hdf5")))[-1]
            start = time.perf_counter()
            maker = ImageMaker(last, args.backend, args.device, "f32")
            image = image_of(maker, kind, quantity, "xyz".index(axis), None, args.resolution)
            drawn = time.perf_counter() - start
            title = f"{scene} ({dim}D, {summary['n_particles']:,} particles): {image.label}, t = {image.time:.3g}"
            path = draw_image(image, os.path.join(images, f"{scene}.png"), title=title)
            print(f"{scene}: {summary['n_particles']} particles, run {ran:.1f} s, image {drawn:.1f} s -> {path}")
    except UserError as exc:
        print(f"gallery: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
