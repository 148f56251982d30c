//! YADE: the text of the snippet of `docs/import.md` read as a packing
//! ([`read`]), and, written, a stored state and its probe plan for YADE (`noncoax export RUN STATE
//! --format yade`): one JSON file that `tools/yade/noncoax_probe.py`
//! rebuilds in YADE, contact by contact, and probes with this engine's
//! procedure, so that the same state can be put through both engines.
//!
//! What the file holds, in the units of the scene:
//! - the contact law (`E`, `k_t/k_n`), the time step, the damping and the
//!   areal density;
//! - the cell `H` (columns the cell vectors) and its velocity gradient `L`;
//! - every disc: position as the engine keeps it (unwrapped: the images of
//!   the contacts refer to these positions), radius, absolute velocity
//!   `v + L·x`, angular velocity, the 2D mass `ρπr²` and inertia `m r²/2`
//!   (YADE's own sphere masses differ, so the script sets them by hand);
//! - every pair in contact at these positions: discs `a < b`, the lattice
//!   image of `b`, the overlap, the normal force `k_n·δ` and the tangential
//!   spring force `f_t` along `t = e_z × n` (force of `a` on `b`);
//! - the Love–Weber stress and the unbalanced-force ratio of exactly these
//!   forces, which YADE must find on its first force evaluation;
//! - the probe plan: for each probe run of the scene on this state, the
//!   result file it answers, the target increment, the friction, the ramp,
//!   the step cap, the equilibrium test, the servo's gains, the probe's time
//!   step and damping, all from
//!   [`probe::probes::setup`], the function this engine's probes run.

use crate::import::{FilePacking, number};
use anyhow::{Context, Result, bail};
use dem_cell::{Assembly, CellDim, Control, Target, Tensor, love_weber_in};
use dem_core::{Dim, Friction, Mat2, Matrix, Vec2, Vector};
use loading::StateRecord;
use probe::probes::{self, Kind, ProbeSetup, Probed, Task, Twin};
use run_folder::RunDir;
use scene::Scene;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of the file.
pub const FORMAT: &str = "noncoax-yade";
/// Its version.
pub const VERSION: u32 = 1;

/// The whole file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct YadeState {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// Which state of which scene.
    pub title: String,
    /// The state's name.
    pub state: String,
    /// Contact modulus `E` (force per length): `k_n = E·2 r_a r_b/(r_a + r_b)`.
    pub young: f64,
    /// `k_t/k_n`.
    pub stiffness_ratio: f64,
    /// Friction coefficient the state was stored with (`null`: no sliding).
    pub friction: Option<f64>,
    /// Time step.
    pub dt: f64,
    /// Cundall's local damping `λ`.
    pub damping: f64,
    /// Areal density `ρ` of the discs.
    pub density: f64,
    /// The cell `H`, rows `[[H_xx, H_xy], [H_yx, H_yy]]`: its columns are the
    /// cell vectors.
    pub cell: [[f64; 2]; 2],
    /// Velocity gradient `L`, rows as `cell`.
    pub velocity_gradient: [[f64; 2]; 2],
    /// The discs.
    pub discs: YadeDiscs,
    /// The pairs in contact.
    pub contacts: YadeContacts,
    /// Love–Weber stress of these contact forces, tension positive,
    /// tensor components `[xx, yy, xy]`.
    pub stress: [f64; 3],
    /// Their unbalanced-force ratio: mean resultant force on a disc over the
    /// mean contact force.
    pub unbalanced: f64,
    /// The probes of the scene on this state.
    pub probes: Vec<YadeProbe>,
}

/// The discs, one entry per disc in every array.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct YadeDiscs {
    /// Centre x (unwrapped).
    pub x: Vec<f64>,
    /// Centre y (unwrapped).
    pub y: Vec<f64>,
    /// Radius.
    pub radius: Vec<f64>,
    /// Absolute velocity x, `v + L·x`.
    pub vx: Vec<f64>,
    /// Absolute velocity y.
    pub vy: Vec<f64>,
    /// Angular velocity about z, counter-clockwise positive.
    pub omega: Vec<f64>,
    /// Mass `ρπr²`.
    pub mass: Vec<f64>,
    /// Moment of inertia `m r²/2`.
    pub inertia: Vec<f64>,
}

/// The pairs in contact, one entry per contact in every array.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct YadeContacts {
    /// First disc (the smaller index).
    pub a: Vec<u32>,
    /// Second disc.
    pub b: Vec<u32>,
    /// Lattice image of `b`: the branch vector is `x_b + H·image − x_a`.
    pub image: Vec<[i32; 2]>,
    /// Overlap `r_a + r_b − |l|` (> 0).
    pub overlap: Vec<f64>,
    /// Normal force `k_n·δ`.
    pub normal_force: Vec<f64>,
    /// Tangential spring force along `t = e_z × n`.
    pub tangential_force: Vec<f64>,
}

/// One probe run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct YadeProbe<C = [f64; 3]> {
    /// The task, as in a result file.
    pub task: Task,
    /// Result file name in `RUN/probes/<state>/`.
    pub file: String,
    /// Stress at the start, `[xx, yy, xy]` (in space `[xx, yy, zz, yz, xz,
    /// xy]`; the servo's last measurement).
    pub sigma0: C,
    /// Target increment, in the same components.
    pub target: C,
    /// Friction coefficient (`null`: no sliding).
    pub friction: Option<f64>,
    /// `"linear"` or `"cosine"`: how the target moves from `sigma0` to
    /// `sigma0 + target`.
    pub ramp_shape: String,
    /// Steps of the ramp.
    pub ramp_steps: u64,
    /// Step cap.
    pub max_steps: u64,
    /// Earliest step at which equilibrium ends the probe.
    pub min_steps: u64,
    /// Steps between equilibrium checks.
    pub check_interval: u64,
    /// Equilibrium: unbalanced-force ratio below this, and every stress
    /// component within `stress_tol` of its target.
    pub unbalanced_tol: f64,
    /// The servo's gains, caps and tolerances during the probe
    /// (`dem_cell::ServoConfig`, with its own field names: `gain`,
    /// `max_rate`, `stiffness_interval`, `stiffness_floor`, `stress_tol` —
    /// relative to `max(p, |target_ii|/2)` over the normal components — and
    /// `stall_steps`).
    pub servo: dem_cell::ServoConfig,
    /// Time step of the probe.
    pub dt: f64,
    /// Cundall damping of the probe.
    pub damping: f64,
}

fn rows(m: &Mat2) -> [[f64; 2]; 2] {
    [[m.xx, m.xy], [m.yx, m.yy]]
}

fn mu(f: Friction) -> Option<f64> {
    match f {
        Friction::NoSliding => None,
        f => Some(f.mu()),
    }
}

/// One pair in contact in a force evaluation without motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtRest<D: Dim> {
    /// First particle.
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Lattice offset of `b`'s image.
    pub image: D::Image,
    /// Overlap `r_a + r_b − |l|`.
    pub overlap: f64,
    /// Normal force `k_n·overlap`.
    pub normal_force: f64,
    /// Tangential spring force as carried (zero without friction).
    pub spring: D::Spring,
}

/// The contact forces of `a` at its current positions, as a YADE force
/// evaluation without motion finds them, in either dimension: every
/// tracked pair that overlaps, its normal force from the overlap and its
/// tangential spring force as carried. Returns the contacts, their
/// Love–Weber stress and unbalanced-force ratio.
pub fn forces_at_rest<D: CellDim<K>, const K: usize>(
    a: &Assembly<D, K>,
) -> (Vec<AtRest<D>>, D::Sym, f64) {
    let s = &a.state;
    let c = &s.contacts;
    let (pos, r) = (&s.discs.pos, &s.discs.radius);
    let h = &a.cell.h;
    let law = s.params.law;
    let mut out = Vec::new();
    let mut resultant = vec![D::Vec::ZERO; s.discs.len()];
    let mut moment = D::Mat::ZERO;
    let mut force_sum = 0.0;
    for k in 0..c.len() {
        let p = c.pair(k);
        let (ra, rb) = (r[p.a as usize], r[p.b as usize]);
        let l = c.branch(k, pos, h);
        let dist = l.norm();
        let overlap = ra + rb - dist;
        if overlap <= 0.0 {
            continue;
        }
        let n = l * (1.0 / dist);
        let normal_force = law.normal_stiffness(ra, rb) * overlap;
        let spring = if law.friction == Friction::Frictionless {
            D::Spring::ZERO
        } else {
            p.ft
        };
        let f = D::contact_force(n, normal_force, spring);
        resultant[p.b as usize] += f;
        resultant[p.a as usize] -= f;
        moment += D::Mat::outer(f, l);
        force_sum += f.norm();
        out.push(AtRest {
            a: p.a,
            b: p.b,
            image: p.image,
            overlap,
            normal_force,
            spring,
        });
    }
    let (sigma, _) = love_weber_in::<D, K>(&moment, h.det());
    let unbalanced = if out.is_empty() || force_sum <= 0.0 {
        f64::NAN
    } else {
        let sum: f64 = resultant.iter().map(|f| f.norm()).sum();
        (sum / s.discs.len() as f64) / (force_sum / out.len() as f64)
    };
    (out, sigma, unbalanced)
}

/// [`forces_at_rest`] of discs, as the file lists them.
pub fn contacts_at_rest(a: &Assembly) -> (YadeContacts, [f64; 3], f64) {
    let (contacts, sigma, unbalanced) = forces_at_rest(a);
    let out = YadeContacts {
        a: contacts.iter().map(|c| c.a).collect(),
        b: contacts.iter().map(|c| c.b).collect(),
        image: contacts.iter().map(|c| c.image).collect(),
        overlap: contacts.iter().map(|c| c.overlap).collect(),
        normal_force: contacts.iter().map(|c| c.normal_force).collect(),
        tangential_force: contacts.iter().map(|c| c.spring).collect(),
    };
    (out, sigma.components(), unbalanced)
}

fn plan<D: Probed<K>, const K: usize>(
    task: &Task,
    setup: &ProbeSetup<D::Sym, K>,
) -> Result<YadeProbe<D::Components>> {
    let st = &setup.stage;
    let (shape, steps) = match st.controls[0] {
        Control::Stress(Target::Ramp { steps, .. }) => ("linear", steps),
        Control::Stress(Target::CosineRamp { steps, .. }) => ("cosine", steps),
        other => bail!("a probe's xx control is a ramp of its stress target, not {other:?}"),
    };
    Ok(YadeProbe {
        task: task.clone(),
        file: task.file_name(),
        sigma0: D::stress_components(&setup.sigma0),
        target: D::stress_components(&setup.target),
        friction: mu(st.friction),
        ramp_shape: shape.to_owned(),
        ramp_steps: steps,
        max_steps: st.max_steps,
        min_steps: st.min_steps,
        check_interval: st.check_interval,
        unbalanced_tol: st.unbalanced_tol,
        servo: setup.servo,
        dt: setup.dt,
        damping: setup.damping,
    })
}

/// The probe runs of `scene` on the stored state `record`, loaded as `a`,
/// as YADE runs them. With `twins`, every direction also gets its dynamic
/// elastic twin, whatever `probes.elastic` says (YADE has no static solve).
pub fn probe_plan<D: Probed<K>, const K: usize>(
    a: &Assembly<D, K>,
    scene: &Scene,
    record: &StateRecord<D::Components>,
    twins: bool,
) -> Result<Vec<YadeProbe<D::Components>>> {
    let mut tasks = probes::tasks(scene, &[record]);
    if twins && !tasks.iter().any(|t| t.twin == Twin::Elastic) {
        let mut with = Vec::with_capacity(2 * tasks.len());
        for t in tasks {
            let twin = (t.kind == Kind::Direction).then(|| Task {
                twin: Twin::Elastic,
                ..t.clone()
            });
            with.push(t);
            with.extend(twin);
        }
        tasks = with;
    }
    tasks
        .iter()
        .map(|t| {
            let setup = probes::setup_in(scene, t, a)
                .with_context(|| format!("the probe plan of {}", t.file_name()))?;
            plan::<D, K>(t, &setup)
        })
        .collect()
}

/// The file of state `name` of `scene`, loaded as `a`, with the probe runs
/// of `scene` on it. With `twins`, every direction also gets its dynamic
/// elastic twin, whatever `probes.elastic` says (YADE has no static solve).
pub fn yade_state(
    a: &Assembly,
    scene: &Scene,
    record: &StateRecord,
    title: &str,
    twins: bool,
) -> Result<YadeState> {
    let s = &a.state;
    let d = &s.discs;
    let l = &a.cell.l;
    let vel: Vec<Vec2> = d
        .pos
        .iter()
        .zip(&d.vel)
        .map(|(&x, &v)| v + l.apply(x))
        .collect();
    let (contacts, stress, unbalanced) = contacts_at_rest(a);
    let probes = probe_plan(a, scene, record, twins)?;
    Ok(YadeState {
        format: FORMAT.to_owned(),
        version: VERSION,
        title: title.to_owned(),
        state: record.name.clone(),
        young: s.params.law.young,
        stiffness_ratio: s.params.law.stiffness_ratio,
        friction: mu(s.params.law.friction),
        dt: s.params.dt,
        damping: s.params.damping,
        density: scene.packing.density,
        cell: rows(&a.cell.h),
        velocity_gradient: rows(l),
        discs: YadeDiscs {
            x: d.pos.iter().map(|p| p.x).collect(),
            y: d.pos.iter().map(|p| p.y).collect(),
            radius: d.radius.clone(),
            vx: vel.iter().map(|v| v.x).collect(),
            vy: vel.iter().map(|v| v.y).collect(),
            omega: d.spin.clone(),
            mass: d.mass.clone(),
            inertia: d.inertia.clone(),
        },
        contacts,
        stress,
        unbalanced,
        probes,
    })
}

/// The text of the file (JSON; every number reads back to the same `f64`).
pub fn to_text(y: &YadeState) -> Result<String> {
    Ok(serde_json::to_string(y)?)
}

/// Read a file written by [`to_text`], checking its format and version.
pub fn from_text(text: &str) -> Result<YadeState> {
    let y: YadeState = serde_json::from_str(text).context("not a noncoax YADE state file")?;
    if y.format != FORMAT || y.version != VERSION {
        bail!(
            "a `{}` file of version {}; this build reads `{FORMAT}` version {VERSION}",
            y.format,
            y.version
        );
    }
    Ok(y)
}

/// The YADE file of state `state` of `run`.
pub fn export(run: &RunDir, state: &str, twins: bool) -> Result<String> {
    let records: Vec<StateRecord> = run.read_json(run_folder::File::States, &[])?;
    let Some(record) = records.iter().find(|r| r.name == state) else {
        let names: Vec<&str> = records.iter().map(|r| r.name.as_str()).collect();
        bail!(
            "the run has no state `{state}`; its states: {}",
            names.join(", ")
        );
    };
    let path = run.require(run_folder::File::StateCheckpoint, &[state])?;
    let a = Assembly::load(&path).with_context(|| format!("reading {}", path.display()))?;
    let scene = scene::run_scene(run)?.scene;
    let title = format!("noncoax state {state} of scene {}", scene.name);
    to_text(&yade_state(&a, &scene, record, &title, twins)?)
}

/// Read the text the YADE snippet of `docs/import.md` writes, of file
/// `path`.
pub fn read(text: &str, path: &Path) -> Result<FilePacking> {
    let mut p = FilePacking {
        path: path.to_owned(),
        wrap: true,
        ..FilePacking::default()
    };
    let mut cell = None;
    for (i, line) in text.lines().enumerate() {
        let line_no = i as u64 + 1;
        let w: Vec<&str> = line
            .split('#')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .collect();
        let num = |k: usize, field: &str| number(path, line_no, field, w[k]);
        match w.as_slice() {
            [] => {}
            ["cell", _, _, _, _] => {
                cell = Some(Mat2::new(
                    num(1, "hxx")?,
                    num(2, "hxy")?,
                    num(3, "hyx")?,
                    num(4, "hyy")?,
                ));
            }
            [_, _, _] | [_, _, _, _, _, _] => {
                let (vel, spin) = if w.len() == 6 {
                    (Vec2::new(num(3, "vx")?, num(4, "vy")?), num(5, "wz")?)
                } else {
                    (Vec2::ZERO, 0.0)
                };
                p.push(
                    line_no,
                    Vec2::new(num(0, "x")?, num(1, "y")?),
                    num(2, "r")?,
                    vel,
                    spin,
                    0.0,
                );
            }
            _ => bail!(
                "{}, line {line_no}: expected `cell hxx hxy hyx hyy` or `x y r [vx vy wz]`, found {} values",
                path.display(),
                w.len()
            ),
        }
    }
    let Some(cell) = cell else {
        bail!(
            "{}: no `cell hxx hxy hyx hyy` line (O.cell.hSize)",
            path.display()
        )
    };
    p.cell = cell;
    Ok(p)
}
