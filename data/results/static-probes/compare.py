"""Static probes against the dynamic probes of the same states, probe by probe.

Reads the run folders of a `noncoax tradeoff --plan data/tradeoff/static-probes.toml`
sweep (DIR/<setting>/s<seed>/) and writes per-probe and per-state tables:

    python3 data/results/static-probes/compare.py runs/static-probes data/results/static-probes
"""
import csv, json, math, os, sys
from collections import Counter, defaultdict

root, out = sys.argv[1], sys.argv[2]
static_name = sys.argv[3] if len(sys.argv) > 3 else "static"


def norm(a):
    return math.sqrt(a[0] ** 2 + a[1] ** 2 + 2 * a[2] ** 2)


def rows(path):
    with open(path) as f:
        return {int(r["index"]): r for r in csv.DictReader(f)}


def vec(r, p):
    return [float(r[p + "xx"]), float(r[p + "yy"]), float(r[p + "xy"])]


per_probe = []
for seed in sorted(os.listdir(os.path.join(root, static_name))):
    srun = os.path.join(root, static_name, seed)
    drun = os.path.join(root, "dynamic", seed)
    for f in sorted(os.listdir(os.path.join(srun, "probes"))):
        if not f.endswith(".csv"):
            continue
        state = f[:-4]
        s, d = rows(os.path.join(srun, "probes", f)), rows(os.path.join(drun, "probes", f))
        for i in sorted(s):
            res = json.load(open(os.path.join(srun, "probes", state, "d%04d-total.json" % i)))
            info = res["statics"]
            st, dt = vec(s[i], "deps_"), vec(d[i], "deps_")
            sp, dp = vec(s[i], "deps_p_"), vec(d[i], "deps_p_")
            total_err = norm([a - b for a, b in zip(st, dt)]) / norm(dt)
            plastic_err = norm([a - b for a, b in zip(sp, dp)]) / max(norm(dp), 1e-300)
            plastic_ratio = norm(sp) / max(norm(dp), 1e-300)
            per_probe.append(dict(
                seed=seed, state=state, index=i,
                elevation_deg=s[i]["elevation_deg"], azimuth_deg=s[i]["azimuth_deg"],
                outcome=info["outcome"], passes=info["passes"], sliding=info["sliding"],
                opening=info["opening"], second_order_work=info["second_order_work"],
                total_rel_error=total_err, plastic_rel_error=plastic_err,
                plastic_norm_ratio=plastic_ratio,
                dynamic_plastic_share=norm(dp) / norm(dt),
                total_static=norm(st), total_dynamic=norm(dt),
                plastic_static=norm(sp), plastic_dynamic=norm(dp),
            ))

os.makedirs(out, exist_ok=True)
with open(os.path.join(out, "per-probe.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(per_probe[0]))
    w.writeheader()
    w.writerows(per_probe)


def median(v):
    v = sorted(v)
    return v[len(v) // 2] if v else float("nan")


by_state = defaultdict(list)
for p in per_probe:
    by_state[p["state"]].append(p)
lines = ["| state | probes | settled | outcomes | median total error (settled) | median plastic error (settled, loading) | median plastic ratio (settled, loading) |",
         "|---|---:|---:|---|---:|---:|---:|"]
for state in sorted(by_state):
    ps = by_state[state]
    ok = [p for p in ps if p["outcome"] == "converged"]
    loading = [p for p in ok if p["dynamic_plastic_share"] > 0.1]
    c = Counter(p["outcome"] for p in ps)
    lines.append("| %s | %d | %.0f %% | %s | %.3f | %.3f | %.3f |" % (
        state, len(ps), 100 * len(ok) / len(ps), ", ".join("%s %d" % kv for kv in sorted(c.items())),
        median([p["total_rel_error"] for p in ok]), median([p["plastic_rel_error"] for p in loading]),
        median([p["plastic_norm_ratio"] for p in loading])))
with open(os.path.join(out, "per-state.md"), "w") as f:
    f.write("\n".join(lines) + "\n")
print("\n".join(lines))
