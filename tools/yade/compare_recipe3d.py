"""The states of the recipe run by YADE's controller (tools/yade/recipe3d.py,
one file per seed) against noncoax's own over the same seeds
(data/results/quick3d-seeds/states.json): per state and measure, the mean
and sample standard deviation of each, and the relative difference of the
means.

    python3 tools/yade/compare_recipe3d.py OURS.json OUT.json YADE_SEED.json ...
"""
import json
import statistics as st
import sys

MEASURES = ['porosity', 'coordination', 'coordination_no_rattlers', 'anisotropy', 'axial_strain']


def main(ours_path, out, *yade_paths):
    ours = json.load(open(ours_path))['states']
    runs = [json.load(open(p)) for p in yade_paths]
    table = {}
    for state, mine in ours.items():
        rows = {}
        for m in MEASURES + ['eta', 'lode']:
            vals = [r2[m] for r in runs for r2 in r['states'] if r2['name'] == state]
            if not vals:
                continue
            y = dict(mean=st.mean(vals), sd=st.stdev(vals) if len(vals) > 1 else 0.0, values=vals)
            row = dict(yade=y)
            if m in mine:
                row['noncoax'] = dict(mean=mine[m]['mean'], sd=mine[m]['sd'])
                if state != 'iso' or m != 'axial_strain':
                    row['relative_difference'] = y['mean'] / mine[m]['mean'] - 1.0
            rows[m] = row
        table[state] = rows
    doc = dict(what='the recipe in 3D by YADE\'s PeriTriaxController (tools/yade/recipe3d.py) '
                    'against noncoax over the same seeds: mean, sd and the relative difference of the means',
               seeds=[r['scene']['seed'] for r in runs], states=table)
    with open(out, 'w') as f:
        json.dump(doc, f, indent=1)
    for state, rows in table.items():
        print(state, {m: (round(r['yade']['mean'], 4), round(r.get('relative_difference', float('nan')), 4))
                      for m, r in rows.items()})


if __name__ == '__main__':
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    main(*sys.argv[1:])
