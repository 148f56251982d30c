# -*- coding: utf-8 -*-
"""Rebuild a noncoax 3D state in YADE, contact by contact, and probe it with
noncoax's procedure.

    yade -j 1 -n -x tools/yade/noncoax_probe3d.py state=FILE check=OUT.json
    yade -j 1 -n -x tools/yade/noncoax_probe3d.py state=FILE out=DIR [only=NAMES]
    yade -j 1 -n -x tools/yade/noncoax_probe3d.py state=FILE bench=STEPS

FILE is written by `noncoax export RUN STATE --format yade` of a run with
`dimension = 3`. With check=, the script rebuilds the state and writes (and
prints) a JSON object: the contacts of the file and those YADE found,
matched by pair and image; YADE's Love-Weber stress and unbalanced-force
ratio against the file's, and their largest relative differences.
With out=, it runs the file's probe plan and writes one result file per
probe run into DIR, in the format of RUN/probes/<state>/ (a probe whose
file exists is skipped, so an interrupted set resumes);
`only=d0000-total.json,d0000-elastic.json` limits the runs. With bench=,
it times STEPS steps of the rebuilt state with the file's friction, time
step and damping and prints the particle-steps per second and the contacts
per sphere (`noncoax bench --dimension 3 --yade FILE` writes the
benchmark's packing; docs/performance.md).

The rebuild:
- spheres at the file's (unwrapped) positions, with its masses and inertias
  (YADE's own for spheres: rho*4/3*pi*r^3 and 2/5*m*r^2), velocities and
  spins; the periodic cell H of the file, its velocity gradient;
- FrictMat(young=E, poisson=kt/kn): kn = 2E r1 r2/(r1+r2) and ks = (kt/kn) kn,
  noncoax's linear law; Ig2_Sphere_Sphere_ScGeom without the "granular
  ratcheting" correction (the contact point in the middle of the overlap,
  lever arms r - delta/2, as in noncoax); Law2_ScGeom_FrictPhys_CundallStrack;
  NewtonIntegrator's Cundall damping, the same form as noncoax's;
- every contact made by YADE's own collider on a step of zero length, then
  given the file's tangential spring force: YADE's shearForce is the force
  on id2, so it is the file's force of a on b where id1 = a and its
  opposite where YADE takes b first; a second zero-length step evaluates
  the forces with them.

The probe is noncoax's (`probe::probes::setup` in the file's plan), as in
the plane's script (noncoax_probe.py) with six stress components: the
target of xx, yy, zz, yz, xz and xy moves from the state's stress to the
probe's over the ramp, a PyRunner between the contact laws and the
integrator runs noncoax's servo every step (the affine stiffness of the
contact network, noncoax's formula over YADE's contacts, refreshed every
`stiffness_interval` steps, closes `gain` of the stress error a step, each
strain-rate component capped), and the probe ends at equilibrium: at least
`min_steps` steps, the unbalanced-force ratio below the tolerance and every
component within `stress_tol` of its target, tested every `check_interval`
steps; or at the step cap, or when the servo has stalled.
"""
import json
import math
import os
import sys
import time

import numpy as np
from yade import *  # noqa: F401,F403 (YADE's own namespace: O, Matrix3, ...)
from yade import utils

SQ2 = math.sqrt(2.0)
ARGS = dict(state='', out='', only='', check='', bench='')
for a in sys.argv[1:]:
    k, _, v = a.partition('=')
    if k not in ARGS:
        raise SystemExit('unknown argument %r: use state=, check=, bench= or out=, only=' % k)
    ARGS[k] = v
if not ARGS['state']:
    raise SystemExit('state=FILE is required (noncoax export RUN STATE --format yade)')
with open(ARGS['state']) as f:
    S = json.load(f)
if S.get('format') != 'noncoax-yade3d' or S.get('version') != 1:
    raise SystemExit('%s is not a noncoax 3D YADE state file of version 1' % ARGS['state'])

B = S['spheres']
N = len(B['x'])


def tan_of(mu):
    return 1e30 if mu is None else float(mu)


def build(mu, damping):
    O.reset()
    O.periodic = True
    H = S['cell']
    O.cell.hSize = Matrix3(*[H[i][j] for i in range(3) for j in range(3)])
    L = S['velocity_gradient']
    mat = O.materials.append(FrictMat(young=S['young'], poisson=S['stiffness_ratio'],
                                      frictionAngle=math.atan(tan_of(mu)), density=1.0))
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
        NewtonIntegrator(damping=damping, gravity=(0, 0, 0)),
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
    O.dt = S['dt']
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


def mandel(t):
    return np.array([t[0], t[1], t[2], SQ2 * t[3], SQ2 * t[4], SQ2 * t[5]])


def sym_mandel(u, v):
    """Mandel vectors of sym(u v) for rows u, v."""
    r = SQ2 * 0.5
    return np.stack([u[:, 0] * v[:, 0], u[:, 1] * v[:, 1], u[:, 2] * v[:, 2],
                     r * (u[:, 1] * v[:, 2] + u[:, 2] * v[:, 1]),
                     r * (u[:, 0] * v[:, 2] + u[:, 2] * v[:, 0]),
                     r * (u[:, 0] * v[:, 1] + u[:, 1] * v[:, 0])], axis=1)


def affine_stiffness():
    """noncoax's affine stiffness on Mandel vectors (CellDim::contact_modes):
    (1/V) sum |l|^2 (kn N N + kt sum_t T T), N = n n and T = sym(t n) over
    two tangents spanning the contact plane. (YADE's own
    getStressAndTangent takes one tangent, that of the shear force, so it
    is not this operator in 3D.)"""
    n, l2, kn, ks = [], [], [], []
    for i in O.interactions:
        if not i.isReal or i.phys.normalForce.norm() <= 0:
            continue
        g = i.geom.normal
        n.append((g[0], g[1], g[2]))
        l2.append((i.geom.refR1 + i.geom.refR2 - i.geom.penetrationDepth) ** 2)
        kn.append(i.phys.kn)
        ks.append(i.phys.ks)
    n, l2, kn, ks = np.array(n), np.array(l2), np.array(kn), np.array(ks)
    # Two unit tangents per contact: any spanning pair gives the same sum.
    a = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1, axis=1)[:, None]
    t2 = np.cross(n, t1)
    N, T1, T2 = sym_mandel(n, n), sym_mandel(t1, n), sym_mandel(t2, n)
    K = (N * (kn * l2)[:, None]).T @ N
    K += (T1 * (ks * l2)[:, None]).T @ T1 + (T2 * (ks * l2)[:, None]).T @ T2
    return K / O.cell.volume


def check():
    info = build(S['friction'], S['damping'])
    s, ref = stress6(), S['stress']
    scale = max(abs(v) for v in ref[:3])
    info.update(state=S['state'], spheres=N,
                stress_yade=s, stress_noncoax=ref,
                stress_rel_error=max(abs(a - b) for a, b in zip(s, ref)) / scale,
                unbalanced_yade=unbalanced(), unbalanced_noncoax=S['unbalanced'])
    info['unbalanced_rel_error'] = abs(info['unbalanced_yade'] - S['unbalanced']) / S['unbalanced']
    return info


class Servo:
    """noncoax's dem_cell::Servo with six ramped stress controls."""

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
        self.n = 0  # steps of the probe so far

    def target(self, k):
        p = self.p
        s = 1.0 if k >= p['ramp_steps'] else (0.0 if k <= 0 else k / p['ramp_steps'])
        if s >= 1.0:
            return self.s0 + self.ds
        if p['ramp_shape'] == 'cosine':
            s = 0.5 * (1.0 - math.cos(math.pi * s))
        return self.s0 + self.ds * s

    def __call__(self):
        k = self.n
        self.n += 1
        sigma = np.array(stress6())
        self.sigma = sigma
        if self.K_at is None or k >= self.K_at + max(1, self.servo['stiffness_interval']):
            self.K = affine_stiffness()
            self.K_at = k
        err = self.target(k) - sigma
        final = self.s0 + self.ds
        scale = max(abs(sigma[:3].mean()), *(0.5 * abs(final[i]) for i in range(3)), 1e-300)
        K = self.K + np.eye(6) * self.servo['stiffness_floor']
        d = np.linalg.solve(K, mandel(err) * self.servo['gain'] / O.dt)
        d = np.concatenate([d[:3], d[3:] / SQ2])  # tensor components
        d = np.clip(d, -self.servo['max_rate'], self.servo['max_rate'])
        O.cell.velGrad = Matrix3(d[0], d[5], d[4], d[5], d[1], d[3], d[4], d[3], d[2])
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
    build(p['friction'], p['damping'])
    O.dt = p['dt']
    h0 = np.array(O.cell.hSize)
    servo = Servo(p)
    import builtins
    builtins.noncoax_servo = servo
    eng = list(O.engines)
    at = [k for k, e in enumerate(eng) if isinstance(e, NewtonIntegrator)][0]
    eng.insert(at, PyRunner(command='noncoax_servo()', iterPeriod=1))
    O.engines = eng
    interval = max(1, p['check_interval'])
    steps, converged, unb = 0, False, None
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
    F = np.array(O.cell.hSize) @ np.linalg.inv(h0)
    e = 0.5 * (F + F.T) - np.eye(3)
    task = p['task']
    return dict(task=task, sigma0=p['sigma0'], target=p['target'],
                dsigma=(servo.sigma - servo.s0).tolist(),
                deps=[e[0, 0], e[1, 1], e[2, 2], e[1, 2], e[0, 2], e[0, 1]], steps=steps,
                converged=bool(converged or task['kind'] == 'null'),
                unbalanced=unb, stress_error=servo.error), time.time() - t0


if ARGS['bench']:
    build(S['friction'], S['damping'])
    steps = int(ARGS['bench'])
    t0 = time.time()
    O.run(steps, True)
    wall = time.time() - t0
    pairs = sum(1 for i in O.interactions if i.isReal and i.phys.normalForce.norm() > 0)
    print(json.dumps(dict(n=N, steps=steps, wall_s=wall, particle_steps_per_s=N * steps / wall,
                          contacts_per_particle=pairs / N)), flush=True)
    sys.exit(0)
if ARGS['check']:
    text = json.dumps(check(), indent=1)
    print(text, flush=True)
    with open(ARGS['check'], 'w') as f:
        f.write(text + '\n')
    sys.exit(0)
if not ARGS['out']:
    raise SystemExit('check=FILE, bench=STEPS or out=DIR is required')
os.makedirs(ARGS['out'], exist_ok=True)
only = set(x for x in ARGS['only'].split(',') if x)
todo = [p for p in S.get('probes', []) if (not only or p['file'] in only)]
for j, p in enumerate(todo):
    path = os.path.join(ARGS['out'], p['file'])
    if os.path.exists(path):
        continue
    r, wall = probe(p)
    tmp = path + '.tmp'
    with open(tmp, 'w') as f:
        json.dump(r, f)
    os.replace(tmp, path)
    print('[noncoax] %s %d/%d: %d steps, converged %s, unbalanced %.2e, %.1f s' % (
        p['file'], j + 1, len(todo), r['steps'], r['converged'], r['unbalanced'] or float('nan'),
        wall), flush=True)
