"""Run a matrix of scenes with the gpusph on sys.path and write the sha256 of every snapshot dataset and of the
diagnostics (a refactor is checked bit for bit by comparing two such files with snapshot_digest_compare.py).
Usage: [DIGEST_SET=key=value,...] [DIGEST_BACKENDS=warp,taichi] python docs/bench/snapshot_digest.py OUT_DIR [all|full|short|label,label]"""
import hashlib, json, os, shutil, subprocess, sys, glob
import h5py

OUT = sys.argv[1]
WHICH = sys.argv[2] if len(sys.argv) > 2 else "all"
PY = sys.executable
# (label, args) ; full default runs named in the issue, then short runs over every configuration
FULL = [
    ("sod1d", ["sod", "--dim", "1"]),
    ("sod3d", ["sod", "--dim", "3"]),
    ("noh2d", ["noh", "--dim", "2"]),
    ("kh", ["kh"]),
    ("sedov3d", ["sedov", "--dim", "3"]),
]
SHORT = [
    ("f_energy", ["sod", "--dim", "1", "--set", "formulation=energy"]),
    ("f_hbar", ["sod", "--dim", "1", "--set", "formulation=energy-hbar"]),
    ("f_wbar", ["sod", "--dim", "1", "--set", "formulation=energy-wbar"]),
    ("f_geom", ["sod", "--dim", "1", "--set", "formulation=geometric"]),
    ("f_pe", ["sod", "--dim", "1", "--set", "formulation=pressure-entropy"]),
    ("balsara2d", ["gresho", "--n", "32", "--set", "balsara=true"]),
    ("mm_switch", ["sod", "--dim", "1", "--set", "viscosity_switch=morris-monaghan"]),
    ("cond_recon", ["noh", "--dim", "1", "--n", "100"]),
    ("cool", ["sod", "--dim", "1", "--set", "cooling=floor", "--set", "cooling_time=0.05", "--set", "cooling_u_floor=1.0"]),
    ("cool_energy", ["sod", "--dim", "1", "--set", "cooling=floor", "--set", "formulation=energy", "--set", "cooling_time=0.05"]),
    ("noviscosity", ["gresho", "--n", "32", "--set", "viscosity=false"]),
    ("wendland", ["sedov", "--dim", "2", "--n", "48", "--set", "kernel=wendland_c4"]),
    ("quintic3d", ["sod", "--dim", "3", "--n", "32", "--set", "kernel=quintic"]),
    ("f32_sod3d", ["sod", "--dim", "3", "--n", "32", "--precision", "f32"]),
    ("blob", ["blob"]),
    ("square", ["square", "--n", "32"]),
]
runs = (FULL if WHICH in ("all", "full") else []) + (SHORT if WHICH in ("all", "short") else [])
if WHICH not in ("all", "full", "short"):
    runs = [r for r in FULL + SHORT if r[0] in WHICH.split(",")]
result = {}
if os.path.exists(os.path.join(OUT, "digest.json")):
    result = json.load(open(os.path.join(OUT, "digest.json")))
for backend in os.environ.get("DIGEST_BACKENDS", "warp,taichi").split(","):
    for label, args in runs:
        key = f"{label}/{backend}"
        out = os.path.join(OUT, key)
        shutil.rmtree(out, ignore_errors=True)
        extra = ["--max-steps", "40"] if (label, args) in SHORT else []
        # DIGEST_SET=key=value,...: settings for every run (e.g. grid_levels=1,time_steps=global to compare the
        # single grid and the global step with code from before they had alternatives)
        extra += [a for kv in os.environ.get("DIGEST_SET", "").split(",") if kv for a in ("--set", kv)]
        cmd = [PY, "-m", "gpusph", "run", *args, "--backend", backend, "--out", out, "--quiet", *extra]
        p = subprocess.run(cmd, capture_output=True, text=True)
        snaps = {}
        for f in sorted(glob.glob(os.path.join(out, "snapshot_*.hdf5"))):
            with h5py.File(f, "r") as h:
                d = {name: hashlib.sha256(h["PartType0"][name][()].tobytes()).hexdigest()[:16] for name in h["PartType0"]}
                d["Time"] = float(h["Header"].attrs["Time"])
            snaps[os.path.basename(f)] = d
        diag = os.path.join(out, "diagnostics.csv")
        text = open(diag).read() if os.path.exists(diag) else None
        if text and ",active" in text.split("\n", 1)[0]:  # the columns added after dcf4119 (active, E_pot): apart
            text = "".join(",".join(line.split(",")[:11]) + "\n" for line in text.splitlines())
        result[key] = {"rc": p.returncode, "stderr": p.stderr[-300:], "snaps": snaps,
                       "diag": hashlib.sha256(text.encode()).hexdigest()[:16] if text is not None else None}
        print(key, p.returncode, len(snaps), flush=True)
        json.dump(result, open(os.path.join(OUT, "digest.json"), "w"), indent=1)
