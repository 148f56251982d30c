# -*- coding: utf-8 -*-
"""The source's recipe in 3D, run by YADE's own periodic-cell controller,
for a comparison of the states it prepares with noncoax's.

    yade -j 1 -n -x tools/yade/recipe3d.py out=FILE.json [n=1000] [seed=1]
        [lode=0.5] [inertial=1e-4] [ratios=0.35,0.7,0.9]

The scene is `quick3d`'s (docs/physics.md, "Spheres"): n spheres with radii
uniform in [0.5, 1] (YADE's makeCloud, random sequential addition in a
periodic cube at solid fraction 0.3), density 1, FrictMat(young=1,
poisson=1): k_n = 2E r1 r2/(r1 + r2) = k_t, noncoax's linear law; Cundall
damping 0.2 (NewtonIntegrator); the time step 0.15 of sqrt(m_min/k_max).

1. Frictionless isotropic compaction to p0 = 5e-3 k_bar/d_bar (the
   stiffness number 200) by PeriTriaxController (dynCell, stressMask 7),
   until YADE's unbalanced force is below 1e-4 and every stress within
   1e-4 of its goal; the compacted state `iso` is recorded.
2. Friction mu = 0.577, then loading at constant mean stress and Lode
   parameter b: the cell's zz strain driven at the strain rate of the
   inertial number (I d_bar^-1 sqrt(p0/rho)), xx and yy stress-controlled by
   the same controller with goals set every 10 steps from the measured
   sigma_zz so that p = p0 and b hold (x intermediate, y minor, as
   noncoax's loading); the curve (axial strain -e_zz, p, q, eta, b,
   porosity) recorded every 200 steps.
3. At each stored ratio eta: every component stress-controlled at
   p = p0, q = eta p0 and b, held until the same tolerances; the state
   recorded (porosity, coordination with and without rattlers, the
   contact-normal fabric and its anisotropy, unbalanced force), then the
   loading goes on.

Measures as noncoax's (dem_cell::summary): tension-positive Love-Weber
stress, q = sqrt(3/2 s:s), rattlers the spheres left with fewer than two
contacts (removed repeatedly), anisotropy 15/2 sqrt(3/2 a':a') of
a' = dev Phi. The output is one JSON file: the recorded states and the
curve.
"""
import json
import math
import sys
import time

import numpy as np
from yade import *  # noqa: F401,F403 (YADE's own namespace: O, Matrix3, ...)
from yade import pack, utils

ARGS = dict(out='', n='1000', seed='1', lode='0.5', inertial='1e-4', ratios='0.35,0.7,0.9')
for a in sys.argv[1:]:
    k, _, v = a.partition('=')
    if k not in ARGS:
        raise SystemExit('unknown argument %r: use %s' % (k, ', '.join(ARGS)))
    ARGS[k] = v
if not ARGS['out']:
    raise SystemExit('out=FILE.json is required')
N = int(ARGS['n'])
SEED = int(ARGS['seed'])
B = float(ARGS['lode'])
RATIOS = [float(x) for x in ARGS['ratios'].split(',')]
R_MIN, R_MAX, RHO, E, MU, DAMPING = 0.5, 1.0, 1.0, 1.0, 0.577, 0.2
RBAR = 0.5 * (R_MIN + R_MAX)
P0 = 5e-3 * E * RBAR / (2 * RBAR)
RATE = float(ARGS['inertial']) * math.sqrt(P0 / RHO) / (2 * RBAR)
COMPACTION_RATE = 0.01 * math.sqrt(P0 / RHO) / (2 * RBAR)
SERVO_RATE = 1e-3 * math.sqrt(P0 / RHO) / (2 * RBAR)
TOL = 1e-4


def log(*a):
    print('[noncoax]', *a, flush=True)


def stress():
    """Tension-positive Love-Weber stress [xx, yy, zz, yz, xz, xy]."""
    s = utils.getStress()
    return np.array([s[0, 0], s[1, 1], s[2, 2], 0.5 * (s[1, 2] + s[2, 1]),
                     0.5 * (s[0, 2] + s[2, 0]), 0.5 * (s[0, 1] + s[1, 0])])


def invariants(s):
    m = np.array([[s[0], s[5], s[4]], [s[5], s[1], s[3]], [s[4], s[3], s[2]]])
    p = -np.trace(m) / 3.0
    dev = m + p * np.eye(3)
    q = math.sqrt(1.5 * np.sum(dev * dev))
    c = np.sort(-np.linalg.eigvalsh(m))[::-1]  # compression magnitudes, largest first
    b = (c[1] - c[2]) / (c[0] - c[2]) if c[0] > c[2] else 0.0
    return p, q, b


def principal(p, q, b):
    """sigma1 >= sigma2 >= sigma3 (compression) of mean p, deviator q, Lode b."""
    # q = sigma1 - sigma3 times sqrt(1 - b + b^2); p = (s1 + s2 + s3)/3.
    d = q / math.sqrt(1.0 - b + b * b)
    s3 = p - d * (1.0 + b) / 3.0
    return s3 + d, s3 + b * d, s3


def summary():
    """Porosity, coordination with and without rattlers, fabric, anisotropy."""
    pairs, normals = [], []
    for i in O.interactions:
        if i.isReal and i.phys.normalForce.norm() > 0:
            pairs.append((i.id1, i.id2))
            g = i.geom.normal
            normals.append((g[0], g[1], g[2]))
    count = np.zeros(N, dtype=int)
    for a, b in pairs:
        count[a] += 1
        count[b] += 1
    kept = np.ones(N, dtype=bool)
    while True:
        c = np.zeros(N, dtype=int)
        for a, b in pairs:
            if kept[a] and kept[b]:
                c[a] += 1
                c[b] += 1
        drop = kept & (c < 2)
        if not drop.any():
            break
        kept &= ~drop
    kept_pairs = sum(1 for a, b in pairs if kept[a] and kept[b])
    nv = np.array(normals)
    phi = nv.T @ nv / len(nv)
    dev = phi - np.trace(phi) / 3.0 * np.eye(3)
    solid = sum(4.0 / 3.0 * math.pi * b.shape.radius ** 3 for b in O.bodies)
    return dict(porosity=1.0 - solid / O.cell.volume, contacts=len(pairs),
                coordination=2.0 * len(pairs) / N,
                coordination_no_rattlers=2.0 * kept_pairs / max(1, kept.sum()),
                rattlers=int(N - kept.sum()),
                anisotropy=7.5 * math.sqrt(1.5 * np.sum(dev * dev)),
                fabric_principal=sorted(np.linalg.eigvalsh(phi).tolist(), reverse=True))


def axial_strain():
    return -(math.log(O.cell.trsf[2, 2]))


def set_friction(mu):
    t = math.tan(math.atan(mu))
    for m in O.materials:
        m.frictionAngle = math.atan(mu)
    for i in O.interactions:
        if i.isReal:
            i.phys.tangensOfFrictionAngle = t


def build():
    sp = pack.SpherePack()
    solid = N * 4.0 / 3.0 * math.pi * (R_MAX ** 4 - R_MIN ** 4) / (4 * (R_MAX - R_MIN))
    side = (solid / 0.3) ** (1.0 / 3.0)
    sp.makeCloud((0, 0, 0), (side, side, side), rMean=RBAR, rRelFuzz=(R_MAX - R_MIN) / (R_MAX + R_MIN),
                 num=N, periodic=True, seed=SEED, distributeMass=False)
    if len(sp) != N:
        raise SystemExit('makeCloud placed %d of %d spheres' % (len(sp), N))
    O.periodic = True
    O.cell.hSize = Matrix3(side, 0, 0, 0, side, 0, 0, 0, side)
    mat = O.materials.append(FrictMat(young=E, poisson=1.0, frictionAngle=0.0, density=RHO))
    sp.toSimulation(material=mat)
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb()]),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=False)],
                        [Ip2_FrictMat_FrictMat_FrictPhys()],
                        [Law2_ScGeom_FrictPhys_CundallStrack()]),
        PeriTriaxController(label='tri', dynCell=True, goal=(-P0, -P0, -P0), stressMask=7,
                            maxStrainRate=(COMPACTION_RATE,) * 3, maxUnbalanced=TOL,
                            relStressTol=TOL, doneHook='noncoax_done()'),
        NewtonIntegrator(damping=DAMPING, gravity=(0, 0, 0)),
        PyRunner(command='noncoax_every()', iterPeriod=10, label='every'),
    ]
    m_min = RHO * 4.0 / 3.0 * math.pi * min(b.shape.radius for b in O.bodies) ** 3
    O.dt = 0.15 * math.sqrt(m_min / (E * R_MAX))


STATE = dict(phase='compaction', done=False, target=None, curve=[], states=[], next=0, t0=time.time())


def noncoax_done():
    STATE['done'] = True


def hold(eta):
    """Every component stress-controlled at p0, q = eta p0 and b."""
    s1, s2, s3 = principal(P0, eta * P0, B)
    tri.stressMask = 7
    tri.goal = (-s2, -s3, -s1)
    tri.maxStrainRate = (SERVO_RATE,) * 3
    STATE['done'] = False


def load():
    """zz strain-driven at RATE; xx, yy at p0 and b about the measured zz."""
    tri.stressMask = 3
    tri.maxStrainRate = (SERVO_RATE, SERVO_RATE, RATE)
    STATE['done'] = False
    update_goals()


def update_goals():
    s = stress()
    s1 = -s[2]
    s3 = (3 * P0 - (1 + B) * s1) / (2 - B)
    s2 = s3 + B * (s1 - s3)
    # The zz goal: a compressive strain far beyond the curve; reached at RATE.
    tri.goal = (-s2, -s3, -0.5)


def record(name, eta):
    p, q, b = invariants(stress())
    total = axial_strain()
    rec = dict(name=name, eta_target=eta, p=p, q=q, eta=q / p, lode=b, step=O.iter,
               axial_strain=total - STATE.get('eps0', total), log_strain_zz=-total,
               unbalanced=utils.unbalancedForce(),
               wall_s=time.time() - STATE['t0'])
    rec.update(summary())
    STATE['states'].append(rec)
    log('%s: eta %.4f, b %.4f, porosity %.4f, Z %.3f, Z* %.3f, a %.3f, step %d, %.0f s' % (
        name, rec['eta'], b, rec['porosity'], rec['coordination'], rec['coordination_no_rattlers'],
        rec['anisotropy'], O.iter, rec['wall_s']))


def noncoax_every():
    ph = STATE['phase']
    if O.iter % 20000 == 0:
        p, q, b = invariants(stress())
        log('step %d, %s: p/p0 %.4f, eta %.4f, unbalanced %.2e, %.0f s' % (
            O.iter, ph, p / P0, q / p if p > 0 else 0.0, utils.unbalancedForce(),
            time.time() - STATE['t0']))
    if ph == 'compaction':
        if STATE['done']:
            record('iso', 0.0)
            set_friction(MU)
            STATE['phase'] = 'loading'
            STATE['eps0'] = axial_strain()
            load()
    elif ph == 'loading':
        update_goals()
        p, q, b = invariants(stress())
        if O.iter % 200 == 0:
            STATE['curve'].append(dict(step=O.iter, axial_strain=axial_strain() - STATE['eps0'],
                                       p=p, q=q, eta=q / p, lode=b,
                                       porosity=1.0 - sum(4.0 / 3.0 * math.pi * x.shape.radius ** 3
                                                          for x in O.bodies) / O.cell.volume))
        k = STATE['next']
        if k < len(RATIOS) and q / p >= RATIOS[k]:
            STATE['phase'] = 'holding'
            hold(RATIOS[k])
    elif ph == 'holding':
        if STATE['done']:
            k = STATE['next']
            record('eta%03d' % round(100 * RATIOS[k]), RATIOS[k])
            STATE['next'] = k + 1
            if STATE['next'] >= len(RATIOS):
                STATE['phase'] = 'finished'
                O.pause()
                return
            STATE['phase'] = 'loading'
            load()


import builtins  # noqa: E402
builtins.noncoax_done = noncoax_done
builtins.noncoax_every = noncoax_every
build()
O.run(wait=True)
doc = dict(scene=dict(n=N, seed=SEED, lode=B, inertial=float(ARGS['inertial']), p0=P0,
                      ratios=RATIOS, dt=O.dt, damping=DAMPING, mu=MU),
           yade=str(version) if 'version' in dir() else None,
           states=STATE['states'], curve=STATE['curve'], wall_s=time.time() - STATE['t0'])
with open(ARGS['out'], 'w') as f:
    json.dump(doc, f, indent=1)
log('wrote', ARGS['out'])
