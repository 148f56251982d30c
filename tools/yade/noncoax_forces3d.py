# -*- coding: utf-8 -*-
"""Rebuild a noncoax 3D state in YADE, contact by contact, and compare the
first force evaluation with noncoax's.

    yade -j 1 -n -x tools/yade/noncoax_forces3d.py state=FILE [out=FILE.json]

FILE is written by `noncoax export RUN STATE --format yade` of a run with
`dimension = 3`. The script prints (and with out= writes) a JSON object:
the contacts of the file and those YADE found, matched by pair and image;
YADE's Love-Weber stress and unbalanced-force ratio against the file's, and
their largest relative differences.

The rebuild:
- spheres at the file's (unwrapped) positions, with its masses and inertias
  (YADE's own for spheres: rho*4/3*pi*r^3 and 2/5*m*r^2), velocities and
  spins; the periodic cell H of the file, its velocity gradient;
- FrictMat(young=E, poisson=kt/kn): kn = 2E r1 r2/(r1+r2) and ks = (kt/kn) kn,
  noncoax's linear law; Ig2_Sphere_Sphere_ScGeom without the "granular
  ratcheting" correction (the contact point in the middle of the overlap,
  lever arms r - delta/2, as in noncoax); Law2_ScGeom_FrictPhys_CundallStrack;
- every contact made by YADE's own collider on a step of zero length, then
  given the file's tangential spring force: YADE's shearForce is the force
  on id2, so it is the file's force of a on b where id1 = a and its
  opposite where YADE takes b first; a second zero-length step evaluates
  the forces with them.
"""
import json
import math
import sys

from yade import *  # noqa: F401,F403 (YADE's own namespace: O, Matrix3, ...)
from yade import utils

ARGS = dict(state='', out='')
for a in sys.argv[1:]:
    k, _, v = a.partition('=')
    if k not in ARGS:
        raise SystemExit('unknown argument %r: use state=, out=' % k)
    ARGS[k] = v
if not ARGS['state']:
    raise SystemExit('state=FILE is required (noncoax export RUN STATE --format yade)')
with open(ARGS['state']) as f:
    S = json.load(f)
if S.get('format') != 'noncoax-yade3d' or S.get('version') != 1:
    raise SystemExit('%s is not a noncoax 3D YADE state file of version 1' % ARGS['state'])

B = S['spheres']
N = len(B['x'])


def build():
    O.reset()
    O.periodic = True
    H = S['cell']
    O.cell.hSize = Matrix3(*[H[i][j] for i in range(3) for j in range(3)])
    L = S['velocity_gradient']
    mu = S['friction']
    tan = 1e30 if mu is None else float(mu)
    mat = O.materials.append(FrictMat(young=S['young'], poisson=S['stiffness_ratio'],
                                      frictionAngle=math.atan(tan), density=1.0))
    for k in range(N):
        x = (B['x'][k], B['y'][k], B['z'][k])
        b = utils.sphere(x, B['radius'][k], material=mat)
        b.state.mass = B['mass'][k]
        b.state.inertia = Vector3(B['inertia'][k], B['inertia'][k], B['inertia'][k])
        v = B['v'][k]
        # The fluctuation velocity: YADE adds L.x when the cell's velocity
        # gradient is set below.
        lx = [sum(L[i][j] * x[j] for j in range(3)) for i in range(3)]
        b.state.vel = Vector3(v[0] - lx[0], v[1] - lx[1], v[2] - lx[2])
        b.state.angVel = Vector3(*B['spin'][k])
        O.bodies.append(b)
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb()]),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=False)],
                        [Ip2_FrictMat_FrictMat_FrictPhys()],
                        [Law2_ScGeom_FrictPhys_CundallStrack()]),
        NewtonIntegrator(damping=S['damping'], gravity=(0, 0, 0)),
    ]
    O.cell.velGrad = Matrix3(*[L[i][j] for i in range(3) for j in range(3)])
    O.dt = 0.0
    O.run(1, True)
    C = S['contacts']
    ft = {}
    for a, b, im, t in zip(C['a'], C['b'], C['image'], C['tangential_force']):
        ft[(a, b, im[0], im[1], im[2])] = t
    found, extra = 0, 0
    for i in O.interactions:
        if not i.isReal:
            continue
        c = i.cellDist
        if i.id1 < i.id2:
            key, sign = (i.id1, i.id2, c[0], c[1], c[2]), 1.0
        else:
            key, sign = (i.id2, i.id1, -c[0], -c[1], -c[2]), -1.0
        if key not in ft:
            extra += 1
            continue
        found += 1
        t = ft[key]
        i.phys.shearForce = Vector3(sign * t[0], sign * t[1], sign * t[2])
    O.run(1, True)
    return dict(contacts_file=len(C['a']), contacts_matched=found, contacts_extra=extra)


def stress6():
    s = utils.getStress()
    return [s[0, 0], s[1, 1], s[2, 2], 0.5 * (s[1, 2] + s[2, 1]),
            0.5 * (s[0, 2] + s[2, 0]), 0.5 * (s[0, 1] + s[1, 0])]


def unbalanced():
    """noncoax's ratio: mean |resultant| over spheres / mean |contact force|."""
    fs = [(i.phys.normalForce + i.phys.shearForce).norm()
          for i in O.interactions if i.isReal and i.phys.normalForce.norm() > 0]
    if not fs:
        return float('nan')
    r = sum(O.forces.f(b.id).norm() for b in O.bodies)
    return (r / N) / (sum(fs) / len(fs))


info = build()
s, ref = stress6(), S['stress']
scale = max(abs(v) for v in ref[:3])
info.update(state=S['state'], spheres=N,
            stress_yade=s, stress_noncoax=ref,
            stress_rel_error=max(abs(a - b) for a, b in zip(s, ref)) / scale,
            unbalanced_yade=unbalanced(), unbalanced_noncoax=S['unbalanced'])
info['unbalanced_rel_error'] = abs(info['unbalanced_yade'] - S['unbalanced']) / S['unbalanced']
text = json.dumps(info, indent=1)
print(text, flush=True)
if ARGS['out']:
    with open(ARGS['out'], 'w') as f:
        f.write(text + '\n')
