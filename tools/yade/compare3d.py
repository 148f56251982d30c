"""Compare the probe results of a 3D state run by YADE with noncoax's own.

    python3 tools/yade/compare3d.py NONCOAX_DIR YADE_DIR [OUT.json]

Both folders hold result files of the same names (RUN/probes/<state>/ and
the out= folder of noncoax_probe3d.py). For every file in both: the
relative difference of the strain increments, |de_yade - de_noncoax| /
|de_noncoax| (Frobenius norms of the six components, shears weighted as in
A:A), and of the achieved stress increments; then the same for the plastic
strain of each direction (total minus twin). Prints and writes a JSON
object.
"""
import json
import math
import os
import sys


def norm(c):
    return math.sqrt(sum(v * v for v in c[:3]) + 2 * sum(v * v for v in c[3:]))


def rel(a, b):
    return norm([x - y for x, y in zip(a, b)]) / norm(b)


def main(ours, theirs, out=None):
    runs, plastic = {}, {}
    files = sorted(f for f in os.listdir(theirs) if f.endswith('.json') and
                   os.path.exists(os.path.join(ours, f)))
    load = lambda d, f: json.load(open(os.path.join(d, f)))
    for f in files:
        a, b = load(theirs, f), load(ours, f)
        runs[f] = dict(strain=rel(a['deps'], b['deps']), stress=rel(a['dsigma'], b['dsigma']),
                       steps_yade=a['steps'], steps_noncoax=b['steps'],
                       converged=bool(a['converged'] and b['converged']))
    for f in files:
        if f.endswith('-total.json') and f.replace('-total', '-elastic') in runs:
            e = f.replace('-total', '-elastic')
            p = lambda d: [t - s for t, s in zip(load(d, f)['deps'], load(d, e)['deps'])]
            plastic[f.split('-')[0]] = rel(p(theirs), p(ours))
    summary = dict(runs=len(runs), converged=sum(r['converged'] for r in runs.values()),
                   strain_max=max(r['strain'] for r in runs.values()),
                   stress_max=max(r['stress'] for r in runs.values()),
                   plastic_max=max(plastic.values()) if plastic else None)
    doc = dict(summary=summary, runs=runs, plastic=plastic)
    text = json.dumps(doc, indent=1, sort_keys=True)
    print(json.dumps(summary))
    if out:
        with open(out, 'w') as fh:
            fh.write(text + '\n')


if __name__ == '__main__':
    if len(sys.argv) not in (3, 4):
        raise SystemExit(__doc__)
    main(*sys.argv[1:])
