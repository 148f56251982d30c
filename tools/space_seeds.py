#!/usr/bin/env python3
"""The scatter over seeds of every fitted parameter of 3D runs.

    python3 tools/space_seeds.py RUN1 RUN2 ... > summary.json

Each RUN is a 3D run folder of the same scene with its own seed (`noncoax
study SCENE --out RUN`, the scene's `seed` changed). For every state and
parameter of `fits.json` (the rule with one coaxial mechanism kept apart:
the mechanism count can differ between seeds, so the parameters of the
first mechanism and of the non-coaxial moduli are compared), the mean,
the sample standard deviation and the coefficient of variation; and per
model of `baselines.json` the out-of-sample error.
"""
import json
import math
import sys


def stats(values):
    n = len(values)
    mean = sum(values) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1)) if n > 1 else 0.0
    return {
        "mean": round(mean, 7),
        "sd": round(sd, 7),
        "cv": round(sd / abs(mean), 4) if mean != 0 else None,
        "values": [round(v, 7) for v in values],
    }


def main(runs):
    fits = [json.load(open(f"{r}/fits.json")) for r in runs]
    models = [json.load(open(f"{r}/baselines.json")) for r in runs]
    states = [row["state"] for row in fits[0]]
    out = {
        "what": "the 3D fits of default3d over seeds: per state, the mean, sample standard deviation and coefficient of variation of K1, N̂1, M̂1, t1 and every term of K_q (moduli in d̄/k̄), K2/K1 per plane, the coupling, the mechanism count and the cross-validated errors of the four models",
        "command": "python3 tools/space_seeds.py " + " ".join(runs),
        "runs": runs,
        "states": {},
    }
    keep = lambda n: n.startswith(("k1", "n1_", "m1_", "t1_", "kq_")) and not n.startswith(("k1b", "n1b", "m1b", "t1b"))
    for st in states:
        rows = [next(x for x in f if x["state"] == st) for f in fits]
        entry = {
            "mechanisms": [r["mechanisms"] for r in rows],
            "cv_error_one": stats([r["cv_error"][0] for r in rows]),
            "cv_error_two": stats([r["cv_error"][1] for r in rows]),
            "coupling": stats([r["coupling"] for r in rows]),
            "k2_over_k1": [stats([r["k2_over_k1"][k] for r in rows]) for k in range(3)],
            "parameters": {},
            "models": {},
        }
        for name in rows[0]["names"]:
            if keep(name) and all(name in r["names"] for r in rows):
                entry["parameters"][name] = stats([r["values"][r["names"].index(name)] for r in rows])
        for m in ["non_coaxial", "non_coaxial_two_mechanisms", "coaxial", "hashiguchi"]:
            vals = []
            for b in models:
                row = next(x for x in b if x["state"] == st and x["model"] == m)
                vals.append(row["cross_validated"]["rms_all"])
            entry["models"][m] = stats(vals)
        out["states"][st] = entry
    json.dump(out, sys.stdout, indent=1, ensure_ascii=False)
    print()


if __name__ == "__main__":
    main(sys.argv[1:])
