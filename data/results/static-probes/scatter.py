"""Static against dynamic strain, probe by probe: the norms of the total and
of the plastic strain of every static probe against its dynamic twin's, at
4,000 discs (`per-probe.csv`, the `default` packings of seeds 1–3) and at
50,000 (`50k/per-probe.csv`), marked by the static solve's outcome (a
singular probe has no static strain and is left out):

    python3 data/results/static-probes/scatter.py data/results/static-probes [COPY.png]
"""
import csv, os, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

out = sys.argv[1]
marks = {"converged": ("o", "tab:blue"), "cycling": ("s", "tab:orange"),
         "not_converged": ("D", "tab:purple"), "unstable": ("^", "tab:green")}
sets = [("4,000 discs, seeds 1–3, 25 directions", os.path.join(out, "per-probe.csv")),
        ("50,000 discs, η = 0.30, 74 directions", os.path.join(out, "50k", "per-probe.csv"))]
fig, axes = plt.subplots(len(sets), 2, figsize=(9, 4.3 * len(sets)), squeeze=False)
for i, (title, path) in enumerate(sets):
    rows = [r for r in csv.DictReader(open(path)) if r.get("total_static")]
    for j, (what, name) in enumerate((("total", "total strain"), ("plastic", "plastic strain"))):
        ax = axes[i][j]
        values = []
        for outcome, (m, c) in marks.items():
            sel = [r for r in rows if r["outcome"] == outcome]
            if not sel:
                continue
            x = [float(r[what + "_dynamic"]) for r in sel]
            y = [float(r[what + "_static"]) for r in sel]
            values += x + y
            ax.scatter(x, y, marker=m, c=c, s=18, alpha=0.6,
                       label="%s (%d)" % (outcome.replace("_", " "), len(sel)))
        lo, hi = min(v for v in values if v > 0), max(values)
        ax.plot([lo, hi], [lo, hi], "k-", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("|dε| of the dynamic probe" if what == "total" else "|dε^p| of the dynamic probe")
        ax.set_ylabel("|dε| of the static probe" if what == "total" else "|dε^p| of the static probe")
        ax.set_title("%s: %s" % (title, name), fontsize=9)
        ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(os.path.join(out, "strain-scatter.svg"))
if len(sys.argv) > 2:
    fig.savefig(sys.argv[2], dpi=70)
print("wrote", os.path.join(out, "strain-scatter.svg"))
