# -*- coding: utf-8 -*-
"""Rebuild a noncoax state in YADE and probe it with noncoax's procedure.

    yade -j 1 -n -x tools/yade/noncoax_probe.py state=FILE out=DIR [only=NAMES] [check=1]

FILE is written by `noncoax export RUN STATE --format yade`; DIR receives
one result file per probe run, in the format of RUN/probes/<state>/ (a probe
whose file exists is skipped, so an interrupted set resumes). With check=1
the script only rebuilds the state, compares YADE's first force evaluation
with the file's stress and unbalanced-force ratio, prints the comparison as
JSON and stops. `only=d0000-total.json,d0000-elastic.json` limits the runs.

The rebuild, contact by contact:
- discs as spheres with the out-of-plane translation and both in-plane
  rotations blocked, noncoax's 2D mass rho*pi*r^2 and inertia m*r^2/2 set by
  hand (YADE would give spheres 4/3*pi*r^3*rho and 2/5*m*r^2), positions,
  velocities and spins as in the file;
- the periodic cell H of the file, with a z edge Lz of ten largest radii
  (the 2D stress is YADE's stress times Lz);
- FrictMat(young=E, poisson=kt/kn): kn = 2E r1 r2/(r1+r2) and ks = (kt/kn) kn,
  noncoax's linear law; Ig2_Sphere_Sphere_ScGeom without the "granular
  ratcheting" correction, so that the tangential slip is taken at the
  contact point in the middle of the overlap, with lever arms r - delta/2,
  as in noncoax; Law2_ScGeom_FrictPhys_CundallStrack; NewtonIntegrator's
  Cundall damping, the same form as noncoax's;
- every contact made by YADE's own collider on a step of zero length, then
  given the tangential spring force of the file (matched by pair and
  periodic image); a second zero-length step evaluates the forces.

The probe is noncoax's (`probe::probes::setup` in the file's plan): the
stress target of xx, yy and xy moves from the state's stress to the probe's
over the ramp, a PyRunner between the contact laws and the integrator runs
noncoax's servo every step (the affine stiffness of the contact network,
refreshed every `stiffness_interval` steps, closes `gain` of the stress
error a step, each strain-rate component capped), and the probe ends at
equilibrium: at least `min_steps` steps, the unbalanced-force ratio (mean
resultant force on a disc over mean contact force) below the tolerance and
every component within `stress_tol` of its target, tested every
`check_interval` steps; or at the step cap, or when the servo has stalled.
"""
import json
import math
import os
import sys
import time

import numpy as np
from yade import *  # noqa: F401,F403 (YADE's own namespace: O, Matrix3, ...)
from yade import _utils, utils

SQ2 = math.sqrt(2.0)
ARGS = dict(state='', out='', only='', check='0')
for a in sys.argv[1:]:
    k, _, v = a.partition('=')
    if k not in ARGS:
        raise SystemExit('unknown argument %r: use state=, out=, only=, check=' % k)
    ARGS[k] = v
if not ARGS['state']:
    raise SystemExit('state=FILE is required (from noncoax export RUN STATE --format yade)')
with open(ARGS['state']) as f:
    S = json.load(f)
if S.get('format') != 'noncoax-yade' or S.get('version') != 1:
    raise SystemExit('%s is not a noncoax YADE state file of version 1' % ARGS['state'])

D = S['discs']
N = len(D['x'])
LZ = 10.0 * max(D['radius'])
BIG_TAN = 1e30  # "no sliding"


def log(*a):
    print('[noncoax]', *a, flush=True)


def tan_of(mu):
    return BIG_TAN if mu is None else float(mu)


def set_friction(mu):
    t = tan_of(mu)
    for m in O.materials:
        m.frictionAngle = math.atan(t)
    for i in O.interactions:
        if i.isReal:
            i.phys.tangensOfFrictionAngle = t


def stress2d():
    """The 2D Love-Weber stress [xx, yy, xy] (tension positive, as noncoax)."""
    s = utils.getStress() * LZ
    return np.array([s[0, 0], s[1, 1], 0.5 * (s[0, 1] + s[1, 0])])


def unbalanced():
    """noncoax's ratio: mean |resultant| over discs / mean |contact force|."""
    fs = []
    for i in O.interactions:
        if i.isReal:
            f = i.phys.normalForce + i.phys.shearForce
            if i.phys.normalForce.norm() > 0:
                fs.append(f.norm())
    if not fs:
        return float('nan')
    r = sum(O.forces.f(b.id).norm() for b in O.bodies)
    return (r / N) / (sum(fs) / len(fs))


def build(mu, damping=None):
    """The state of the file in a fresh scene, its contacts' spring forces set."""
    O.reset()
    O.periodic = True
    H = S['cell']
    O.cell.hSize = Matrix3(H[0][0], H[0][1], 0, H[1][0], H[1][1], 0, 0, 0, LZ)
    L = S['velocity_gradient']
    mat = O.materials.append(FrictMat(young=S['young'], poisson=S['stiffness_ratio'],
                                      frictionAngle=math.atan(tan_of(mu)), density=1.0))
    for k in range(N):
        b = utils.sphere((D['x'][k], D['y'][k], 0.5 * LZ), D['radius'][k], material=mat)
        b.state.blockedDOFs = 'zXY'
        b.state.mass = D['mass'][k]
        b.state.inertia = Vector3(D['inertia'][k], D['inertia'][k], D['inertia'][k])
        # The fluctuation velocity: YADE adds L.x when the cell's velocity
        # gradient is set below (v += dL.x on the first step).
        x, y = D['x'][k], D['y'][k]
        b.state.vel = Vector3(D['vx'][k] - (L[0][0] * x + L[0][1] * y),
                              D['vy'][k] - (L[1][0] * x + L[1][1] * y), 0)
        b.state.angVel = Vector3(0, 0, D['omega'][k])
        O.bodies.append(b)
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb()]),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=False)],
                        [Ip2_FrictMat_FrictMat_FrictPhys()],
                        [Law2_ScGeom_FrictPhys_CundallStrack()]),
        NewtonIntegrator(damping=S['damping'] if damping is None else damping, gravity=(0, 0, 0)),
    ]
    O.cell.velGrad = Matrix3(L[0][0], L[0][1], 0, L[1][0], L[1][1], 0, 0, 0, 0)
    # A step of zero length: the collider and the geometry make the contacts
    # at the file's positions, nothing moves.
    O.dt = 0.0
    O.run(1, True)
    C = S['contacts']
    ft = {}
    for a, b, im, t in zip(C['a'], C['b'], C['image'], C['tangential_force']):
        ft[(a, b, im[0], im[1])] = t
    found = 0
    extra = 0
    for i in O.interactions:
        if not i.isReal:
            continue
        c = i.cellDist
        if i.id1 < i.id2:
            key = (i.id1, i.id2, c[0], c[1])
        else:
            key = (i.id2, i.id1, -c[0], -c[1])
        if key not in ft:
            extra += 1
            continue
        found += 1
        n = i.geom.normal
        t = ft[key]
        # The spring force along e_z x n, n from id1 to id2: the same scalar
        # whichever disc YADE takes first (see docs/validation.md).
        i.phys.shearForce = Vector3(-n[1] * t, n[0] * t, 0)
    # A second step of zero length evaluates the forces with the springs.
    O.run(1, True)
    O.dt = S['dt']
    return dict(contacts_file=len(C['a']), contacts_matched=found, contacts_extra=extra)


def check():
    info = build(S['friction'])
    s = stress2d()
    ref = np.array(S['stress'])
    scale = np.abs(ref[:2]).max()
    info.update(stress_yade=s.tolist(), stress_noncoax=ref.tolist(),
                stress_rel_error=float(np.abs(s - ref).max() / scale),
                unbalanced_yade=unbalanced(), unbalanced_noncoax=S['unbalanced'])
    info['unbalanced_rel_error'] = abs(info['unbalanced_yade'] - S['unbalanced']) / S['unbalanced']
    fast, slow = affine_stiffness(), affine_stiffness_by_contacts()
    info['affine_stiffness'] = fast.tolist()
    info['affine_stiffness_rel_error'] = float(np.abs(fast - slow).max() / np.abs(slow).max())
    return info


def affine_stiffness_by_contacts():
    """noncoax's affine stiffness on Mandel vectors, contact by contact:
    (1/A) sum |l|^2 (kn N N + kt T T), N = n n and T = sym(t n) in Mandel
    form (slow: a Python loop; the check compares the fast one with it)."""
    K = np.zeros((3, 3))
    H = O.cell.hSize
    area = abs(H[0, 0] * H[1, 1] - H[0, 1] * H[1, 0])
    for i in O.interactions:
        if not i.isReal or i.phys.normalForce.norm() <= 0:
            continue
        n = i.geom.normal
        nx, ny = n[0], n[1]
        l2 = (i.geom.refR1 + i.geom.refR2 - i.geom.penetrationDepth) ** 2
        nv = np.array([nx * nx, ny * ny, SQ2 * nx * ny])
        K += np.outer(nv, nv) * (i.phys.kn * l2)
        tx, ty = -ny, nx
        tv = np.array([tx * nx, ty * ny, SQ2 * 0.5 * (tx * ny + ty * nx)])
        K += np.outer(tv, tv) * (i.phys.ks * l2)
    return K / area


def affine_stiffness():
    """The same from YADE's own tangent operator (Kruyt and Rothenburg's
    affine stiffness, Voigt order xx yy zz yz zx xy, engineering shear, over
    the 3D volume): its upper triangle in 2D Mandel form, times Lz."""
    T = _utils.getStressAndTangent(symmetry=True)[1]
    r2 = SQ2
    K = np.array([[T[0, 0], T[0, 1], r2 * T[0, 5]],
                  [T[0, 1], T[1, 1], r2 * T[1, 5]],
                  [r2 * T[0, 5], r2 * T[1, 5], 2.0 * T[5, 5]]])
    return K * LZ


def mvec(t):
    return np.array([t[0], t[1], SQ2 * t[2]])


class Servo:
    """noncoax's dem_cell::Servo with three ramped stress controls."""

    def __init__(self, p):
        self.p = p
        self.servo = p['servo']
        self.s0 = np.array(p['sigma0'])
        self.ds = np.array(p['target'])
        self.K = None
        self.K_at = None
        self.best = float('inf')
        self.best_at = 0
        self.error = float('inf')
        self.status = 'converging'
        self.sigma = None
        self.n = 0  # steps of the probe so far; the control of step n sees n - 1

    def target(self, k):
        p = self.p
        s = 1.0 if k >= p['ramp_steps'] else (0.0 if k <= 0 else k / p['ramp_steps'])
        if s >= 1.0:
            return self.s0 + self.ds
        if p['ramp_shape'] == 'cosine':
            s = 0.5 * (1.0 - math.cos(math.pi * s))
        return self.s0 + self.ds * s

    def __call__(self):
        p = self.p
        k = self.n
        self.n += 1
        sigma = stress2d()
        self.sigma = sigma
        if self.K_at is None or k >= self.K_at + max(1, self.servo['stiffness_interval']):
            self.K = affine_stiffness()
            self.K_at = k
        tau = self.target(k)
        err = tau - sigma
        final = self.s0 + self.ds
        scale = max(abs(0.5 * (sigma[0] + sigma[1])), 0.5 * abs(final[0]), 0.5 * abs(final[1]), 1e-300)
        K = self.K + np.eye(3) * self.servo['stiffness_floor']
        d = np.linalg.solve(K, mvec(err) * self.servo['gain'] / O.dt)
        d = np.array([d[0], d[1], d[2] / SQ2])  # tensor components
        d = np.clip(d, -self.servo['max_rate'], self.servo['max_rate'])
        O.cell.velGrad = Matrix3(d[0], d[2], 0, d[2], d[1], 0, 0, 0, 0)
        rel = float(np.abs(err).max() / scale)
        self.error = rel
        if rel < self.best * (1.0 - 1e-3):
            self.best = rel
            self.best_at = k
        if rel <= self.servo['stress_tol']:
            self.status = 'reached'
        elif k > self.best_at + self.servo['stall_steps']:
            self.status = 'stalled'
        else:
            self.status = 'converging'


def probe(p):
    build(p['friction'], p.get('damping'))
    O.dt = p.get('dt', S['dt'])
    h0 = np.array(O.cell.hSize)[:2, :2]
    servo = Servo(p)
    import builtins
    builtins.noncoax_servo = servo
    eng = list(O.engines)
    at = [k for k, e in enumerate(eng) if isinstance(e, NewtonIntegrator)][0]
    eng.insert(at, PyRunner(command='noncoax_servo()', iterPeriod=1))
    O.engines = eng
    interval = max(1, p['check_interval'])
    steps = 0
    converged = False
    unb = None
    t0 = time.time()
    while steps < p['max_steps']:
        chunk = min(interval - steps % interval, p['max_steps'] - steps)
        O.run(chunk, True)
        steps += chunk
        unb = unbalanced()
        if steps >= p['min_steps'] and unb < p['unbalanced_tol'] and servo.status == 'reached':
            converged = True
            break
        if servo.status == 'stalled':
            break
    h = np.array(O.cell.hSize)[:2, :2]
    F = h @ np.linalg.inv(h0)
    eps = 0.5 * (F + F.T) - np.eye(2)
    task = p['task']
    return dict(task=task, sigma0=p['sigma0'], target=p['target'],
                dsigma=(servo.sigma - servo.s0).tolist(),
                deps=[eps[0, 0], eps[1, 1], eps[0, 1]], steps=steps,
                converged=bool(converged or task['kind'] == 'null'),
                unbalanced=unb, stress_error=servo.error), time.time() - t0


if ARGS['check'] == '1':
    print(json.dumps(check(), indent=1))
    sys.exit(0)
if not ARGS['out']:
    raise SystemExit('out=DIR is required')
os.makedirs(ARGS['out'], exist_ok=True)
only = set(x for x in ARGS['only'].split(',') if x)
todo = [p for p in S['probes'] if (not only or p['file'] in only)]
for j, p in enumerate(todo):
    path = os.path.join(ARGS['out'], p['file'])
    if os.path.exists(path):
        continue
    r, wall = probe(p)
    tmp = path + '.tmp'
    with open(tmp, 'w') as f:
        json.dump(r, f)
    os.replace(tmp, path)
    log('%s %d/%d: %d steps, converged %s, unbalanced %.2e, %.1f s' % (
        p['file'], j + 1, len(todo), r['steps'], r['converged'], r['unbalanced'] or float('nan'), wall))
