"""Static probes of one 50,000-disc state against the dynamic probes of the
same state, probe by probe.

The static run is a copy of the `paper` run folder's states with
`probes.method = "static"`, `probes.states = ["eta030"]` and a subset of
the 151 directions (`probes.directions`); the dynamic probes are the
`paper` run's own (`data/results/paper/probes/eta030.csv`). Reads every
finished static result, so it works on a run still in progress:

    python3 data/results/static-probes/50k/compare.py STATIC_RUN data/results/paper data/results/static-probes/50k
"""
import csv, json, math, os, sys

static_run, dynamic_run, out = sys.argv[1], sys.argv[2], sys.argv[3]
state = "eta030"


def norm(a):
    return math.sqrt(a[0] ** 2 + a[1] ** 2 + 2 * a[2] ** 2)


def vec(r, p):
    return [float(r[p + "xx"]), float(r[p + "yy"]), float(r[p + "xy"])]


with open(os.path.join(dynamic_run, "probes", state + ".csv")) as f:
    dynamic = {int(r["index"]): r for r in csv.DictReader(f)}
elastic = {e["state"]: e for e in json.load(open(os.path.join(static_run, "elastic.json")))}
compliance = elastic[state]["tensor"]["compliance"]["rows"]


def elastic_strain(ds):
    m = [ds[0], ds[1], math.sqrt(2) * ds[2]]
    e = [sum(compliance[i][j] * m[j] for j in range(3)) for i in range(3)]
    return [e[0], e[1], e[2] / math.sqrt(2)]


rows = []
folder = os.path.join(static_run, "probes", state)
for f in sorted(os.listdir(folder)):
    if not f.endswith("-total.json"):
        continue
    r = json.load(open(os.path.join(folder, f)))
    i = r["task"]["direction"]
    d = dynamic[i]
    info = r["statics"]
    row = dict(index=i, elevation_deg=d["elevation_deg"], azimuth_deg=d["azimuth_deg"],
               outcome=info["outcome"], passes=info["passes"],
               factorisations=info.get("factorisations", ""), sliding=info["sliding"],
               opening=info["opening"], second_order_work=info["second_order_work"])
    if info["outcome"] != "singular":
        st, dt = r["deps"], vec(d, "deps_")
        sp = [a - b for a, b in zip(st, elastic_strain(r["dsigma"]))]
        dp = vec(d, "deps_p_")
        row.update(
            total_rel_error=norm([a - b for a, b in zip(st, dt)]) / norm(dt),
            plastic_norm_ratio=norm(sp) / max(norm(dp), 1e-300),
            plastic_angle_deg=math.degrees(math.acos(max(-1.0, min(1.0,
                (sp[0] * dp[0] + sp[1] * dp[1] + 2 * sp[2] * dp[2]) / max(norm(sp) * norm(dp), 1e-300))))),
            dynamic_plastic_share=norm(dp) / norm(dt),
            total_static=norm(st), total_dynamic=norm(dt),
            plastic_static=norm(sp), plastic_dynamic=norm(dp),
        )
    rows.append(row)

os.makedirs(out, exist_ok=True)
fields = ["index", "elevation_deg", "azimuth_deg", "outcome", "passes", "factorisations", "sliding", "opening",
          "second_order_work", "total_rel_error", "plastic_norm_ratio", "plastic_angle_deg",
          "dynamic_plastic_share", "total_static", "total_dynamic", "plastic_static", "plastic_dynamic"]
with open(os.path.join(out, "per-probe.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=fields)
    w.writeheader()
    w.writerows(rows)

settled = [r for r in rows if r["outcome"] == "converged"]
counts = {}
for r in rows:
    counts[r["outcome"]] = counts.get(r["outcome"], 0) + 1


def median(v):
    v = sorted(v)
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])


lines = [f"# Static against dynamic probes, `{state}` of the 50,000-disc `paper` state", "",
         f"{len(rows)} directions; outcomes: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())), ""]
if settled:
    unloading = [r for r in settled if r["dynamic_plastic_share"] < 0.05]
    loading = [r for r in settled if r["dynamic_plastic_share"] >= 0.05]
    lines += [
        "| probes | n | total strain, median relative difference | plastic strain, median ratio static/dynamic | max ratio | median angle between the plastic strains |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, group in (("settled, dynamic plastic share < 5 %", unloading), ("settled, loading", loading)):
        if group:
            lines.append(
                f"| {name} | {len(group)} | {median([r['total_rel_error'] for r in group]):.3f} | "
                f"{median([r['plastic_norm_ratio'] for r in group]):.3f} | {max(r['plastic_norm_ratio'] for r in group):.2f} | "
                f"{median([r['plastic_angle_deg'] for r in group]):.1f}° |")
    lines += ["", f"Active-set passes of the settled probes: median {median([r['passes'] for r in settled]):.0f}, "
              f"max {max(r['passes'] for r in settled)}."]
# The outcomes by elevation of the direction.
lines += ["", "| elevation | directions | settled | " + " | ".join(k for k in sorted(counts) if k != "converged") + " |",
          "| --- | --- | --- | " + " | ".join("---" for k in counts if k != "converged") + " |"]
for elevation in sorted({float(r["elevation_deg"]) for r in rows}):
    ring = [r for r in rows if float(r["elevation_deg"]) == elevation]
    lines.append(f"| {elevation:g}° | {len(ring)} | {sum(r['outcome'] == 'converged' for r in ring)} | "
                 + " | ".join(str(sum(r["outcome"] == k for r in ring)) for k in sorted(counts) if k != "converged") + " |")
open(os.path.join(out, "per-state.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
