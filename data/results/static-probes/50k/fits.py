"""The rule fitted to the static probes of the 50,000-disc state against the
rule fitted to the dynamic probes of the same directions, with the Python
package (`pip install ./python`):

    python3 data/results/static-probes/50k/fits.py STATIC_RUN data/results/paper
"""
import sys

import noncoax
import pandas as pd

static = noncoax.read_run(sys.argv[1])
dynamic = noncoax.read_run(sys.argv[2])
state = "eta030"
s = static.probes_of(state)
d = dynamic.probes_of(state).set_index("index").loc[s["index"]].reset_index()
settled = s["converged"].to_numpy()
# The static probes with each flagged one replaced by its dynamic twin (as
# `probes.static_unstable = "dynamic"` would run it).
mixed = pd.concat([s[settled], d[~settled]]).sort_values("index")
rows = [
    ("dynamic, the same directions", d, None),
    ("dynamic, the directions whose static probe settled", d[settled], None),
    ("static, settled", s, None),
    ("static, the flagged ones run dynamically", mixed, None),
]
print(f"| probes | n | K1·k̄ | K2·k̄ | M̂1 | N̂1 |")
print("| --- | --- | --- | --- | --- | --- |")
for name, table, _ in rows:
    f = dynamic.fit(state, probes=table, bootstrap=0)
    m1 = ", ".join(f"{x:.3f}" for x in f["m1"])
    n1 = ", ".join(f"{x:.3f}" for x in f["n1"][:2])
    print(f"| {name} | {f['n_used']} | {f['k1_kbar']:.3f} | {f['k2_kbar']:.3f} | ({m1}) | ({n1}) |")
