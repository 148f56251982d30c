"""The directions whose static probe reports an instability, per state, with
the second-order work of each probe (from compare.py's per-probe.csv):

    python3 data/results/static-probes/figure.py data/results/static-probes
"""
import csv, os, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

out = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(out, "per-probe.csv"))))
states = sorted({r["state"] for r in rows})
marks = {"converged": ("o", "tab:blue"), "cycling": ("s", "tab:orange"),
         "not_converged": ("D", "tab:purple"), "singular": ("X", "tab:red"),
         "unstable": ("^", "tab:green")}
fig, axes = plt.subplots(2, len(states), figsize=(4.2 * len(states), 7), squeeze=False)
for j, state in enumerate(states):
    ax, bx = axes[0][j], axes[1][j]
    for outcome, (m, c) in marks.items():
        sel = [r for r in rows if r["state"] == state and r["outcome"] == outcome]
        if not sel:
            continue
        ax.scatter([float(r["azimuth_deg"]) for r in sel], [float(r["elevation_deg"]) for r in sel],
                   marker=m, c=c, s=28, alpha=0.6, label="%s (%d)" % (outcome.replace("_", " "), len(sel)))
        w = [float(r["second_order_work"]) if r["second_order_work"] not in ("", "None") else float("nan") for r in sel]
        bx.scatter([float(r["azimuth_deg"]) for r in sel], w, marker=m, c=c, s=20, alpha=0.6)
    ax.set_title(state)
    ax.set_xlabel("azimuth θ (°)")
    ax.set_ylabel("elevation φ (°)")
    ax.legend(fontsize=7, loc="upper right")
    bx.axhline(0.0, color="k", lw=0.8)
    bx.set_xlabel("azimuth θ (°)")
    bx.set_ylabel("min dσ:dε / (|dσ||dε|) over the sub-increments")
fig.suptitle("Static probes: outcome per direction (three packings, 4,000 discs)")
fig.tight_layout()
fig.savefig(os.path.join(out, "unstable-directions.svg"))
if len(sys.argv) > 2:
    fig.savefig(sys.argv[2], dpi=70)
