"""Compare two snapshot_digest.py results: python docs/bench/snapshot_digest_compare.py BEFORE.json AFTER.json"""
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
bad = 0
for key in sorted(set(a) & set(b)):
    x, y = a[key], b[key]
    same = x["snaps"] == y["snaps"] and x["rc"] == y["rc"] and x["diag"] == y["diag"]
    if not same:
        bad += 1
        diffs = []
        for s in x["snaps"]:
            if s not in y["snaps"]: diffs.append(f"{s} missing"); continue
            for d in x["snaps"][s]:
                if x["snaps"][s][d] != y["snaps"][s].get(d): diffs.append(f"{s}:{d}")
        print("DIFF", key, "rc", x["rc"], y["rc"], "diag", x["diag"] == y["diag"], diffs[:6], y["stderr"][-200:] if y["rc"] else "")
    else:
        print("same", key, len(x["snaps"]), "snapshots")
print("missing in new:", sorted(set(a) - set(b)))
print(bad, "differ")
