"""K1, K2, M̂1 and N̂1 of each static-probe study against the dynamic study of
the same states (paired by seed), mean over the seeds:

    python3 data/results/static-probes/fits.py runs/static-probes runs/static-probes-fb
"""
import json, os, sys

root, fallback = sys.argv[1], sys.argv[2]


def fits(run):
    return {f["state"]: f for f in json.load(open(os.path.join(run, "fits.json")))}


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


settings = [("dynamic-ramp6000", lambda s: os.path.join(root, "dynamic-ramp6000", s)),
            ("static, flagged kept", lambda s: os.path.join(root, "static", s)),
            ("static, flagged run dynamically", lambda s: os.path.join(fallback, s))]
seeds = sorted(os.listdir(os.path.join(root, "dynamic")))
print("| probes | state | K1 vs dynamic | K2 vs dynamic | |Δ M̂1| | |Δ N̂1| |")
print("|---|---|---:|---:|---:|---:|")
for name, path in settings:
    for state in ["eta015", "eta030", "eta040"]:
        k1, k2, dm, dn = [], [], [], []
        for s in seeds:
            d, o = fits(os.path.join(root, "dynamic", s))[state], fits(path(s))[state]
            k1.append(o["k1_kbar"] / d["k1_kbar"] - 1)
            k2.append(o["k2_kbar"] / d["k2_kbar"] - 1)
            dm.append(sum((a - b) ** 2 for a, b in zip(o["m1"], d["m1"])) ** 0.5)
            dn.append(sum((a - b) ** 2 for a, b in zip(o["n1"], d["n1"])) ** 0.5)
        m = lambda v: sum(v) / len(v)
        print("| %s | %s | %+.1f %% (%s) | %+.1f %% | %.3f | %.3f |" % (
            name, state, 100 * m(k1), ", ".join("%+.0f" % (100 * x) for x in k1), 100 * m(k2), m(dm), m(dn)))
