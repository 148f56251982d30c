//! A stored 3D state for YADE (`noncoax export RUN STATE --format yade` of
//! a run with `dimension = 3`): the spheres, the triply periodic cell, the
//! law's parameters, every contact with its tangential spring, the stress
//! and unbalanced-force ratio of the first force evaluation, and the probe
//! plan of the scene on the state, which `tools/yade/noncoax_probe3d.py`
//! rebuilds contact by contact in YADE, compares and probes
//! (`docs/validation.md`, "The same 3D state in YADE").
//!
//! Conventions: tension positive; stress components `[xx, yy, zz, yz, xz,
//! xy]`; a contact is the pair `a < b` with `b`'s image at `x_b + H·image`,
//! its `tangential_force` the spring force of `a` on `b` (YADE's
//! `shearForce` of the interaction with `id1 = a`; its opposite where YADE
//! takes `b` first); positions are the engine's, unwrapped; velocities are
//! absolute (fluctuation plus `L·x`).

use crate::yade::{YadeProbe, forces_at_rest, probe_plan};
use anyhow::{Context, Result, bail};
use dem_cell::{SphereAssembly, Tensor};
use dem_core::{Friction, Vec3};
use loading::StateRecord;
use run_folder::RunDir;
use serde::{Deserialize, Serialize};

/// The file's format name.
pub const FORMAT: &str = "noncoax-yade3d";
/// Its version.
pub const VERSION: u32 = 1;

/// The spheres, one array per quantity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spheres {
    /// Centres.
    pub x: Vec<f64>,
    /// Centres.
    pub y: Vec<f64>,
    /// Centres.
    pub z: Vec<f64>,
    /// Radii.
    pub radius: Vec<f64>,
    /// Absolute velocities.
    pub v: Vec<[f64; 3]>,
    /// Angular velocities.
    pub spin: Vec<[f64; 3]>,
    /// Masses `ρ·4/3·π·r³`.
    pub mass: Vec<f64>,
    /// Moments of inertia `2/5·m·r²`.
    pub inertia: Vec<f64>,
}

/// The contacts of the first force evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Contacts {
    /// First sphere.
    pub a: Vec<u32>,
    /// Second sphere.
    pub b: Vec<u32>,
    /// Lattice offset of `b`'s image.
    pub image: Vec<[i32; 3]>,
    /// Overlap `r_a + r_b − |l|`.
    pub overlap: Vec<f64>,
    /// Normal force `k_n·overlap`.
    pub normal_force: Vec<f64>,
    /// Tangential spring force of `a` on `b`.
    pub tangential_force: Vec<[f64; 3]>,
}

/// The file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct State3 {
    /// [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// What it is.
    pub title: String,
    /// The state's name.
    pub state: String,
    /// `E`: `k_n = E·2r_a r_b/(r_a + r_b)`.
    pub young: f64,
    /// `k_t/k_n`.
    pub stiffness_ratio: f64,
    /// `μ`, or `None` for no sliding.
    pub friction: Option<f64>,
    /// Time step.
    pub dt: f64,
    /// Cundall damping.
    pub damping: f64,
    /// The cell `H`, rows (columns are the cell vectors).
    pub cell: [[f64; 3]; 3],
    /// The velocity gradient, rows.
    pub velocity_gradient: [[f64; 3]; 3],
    /// The spheres.
    pub spheres: Spheres,
    /// The contacts.
    pub contacts: Contacts,
    /// Love–Weber stress of the first force evaluation.
    pub stress: [f64; 6],
    /// Unbalanced-force ratio of that evaluation: mean resultant on a
    /// sphere over mean contact force.
    pub unbalanced: f64,
    /// The probe runs of the scene on this state, as the plane's file has
    /// them (`crate::yade::YadeProbe`, with six stress components).
    #[serde(default)]
    pub probes: Vec<YadeProbe<[f64; 6]>>,
}

fn arr(v: Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The contacts of `a` at its current positions as a force evaluation
/// without motion finds them (`crate::yade::forces_at_rest`), their stress
/// and unbalanced-force ratio.
pub fn contacts_at_rest(a: &SphereAssembly) -> (Contacts, [f64; 6], f64) {
    let (contacts, sigma, unbalanced) = forces_at_rest(a);
    let out = Contacts {
        a: contacts.iter().map(|c| c.a).collect(),
        b: contacts.iter().map(|c| c.b).collect(),
        image: contacts.iter().map(|c| c.image).collect(),
        overlap: contacts.iter().map(|c| c.overlap).collect(),
        normal_force: contacts.iter().map(|c| c.normal_force).collect(),
        tangential_force: contacts.iter().map(|c| arr(c.spring)).collect(),
    };
    (out, sigma.components(), unbalanced)
}

/// The file of the sphere assembly `a`, with `probes` to run on it.
pub fn state_file(
    a: &SphereAssembly,
    name: &str,
    title: &str,
    probes: Vec<YadeProbe<[f64; 6]>>,
) -> State3 {
    let s = &a.state;
    let d = &s.discs;
    let l = &a.cell.l;
    let (contacts, stress, unbalanced) = contacts_at_rest(a);
    State3 {
        format: FORMAT.to_owned(),
        version: VERSION,
        title: title.to_owned(),
        state: name.to_owned(),
        young: s.params.law.young,
        stiffness_ratio: s.params.law.stiffness_ratio,
        friction: match s.params.law.friction {
            Friction::NoSliding => None,
            f => Some(f.mu()),
        },
        dt: s.params.dt,
        damping: s.params.damping,
        cell: a.cell.h.m,
        velocity_gradient: l.m,
        spheres: Spheres {
            x: d.pos.iter().map(|p| p.x).collect(),
            y: d.pos.iter().map(|p| p.y).collect(),
            z: d.pos.iter().map(|p| p.z).collect(),
            radius: d.radius.clone(),
            v: d.pos
                .iter()
                .zip(&d.vel)
                .map(|(&x, &v)| arr(v + l.apply(x)))
                .collect(),
            spin: d.spin.iter().map(|&w| arr(w)).collect(),
            mass: d.mass.clone(),
            inertia: d.inertia.clone(),
        },
        contacts,
        stress,
        unbalanced,
        probes,
    }
}

/// The YADE file of the 3D state `state` of `run` (JSON; every number
/// reads back to the same `f64`).
pub fn export(run: &RunDir, state: &str, twins: bool) -> Result<String> {
    let records: Vec<StateRecord<[f64; 6]>> = run.read_json(run_folder::File::States, &[])?;
    let Some(record) = records.iter().find(|r| r.name == state) else {
        let names: Vec<&str> = records.iter().map(|r| r.name.as_str()).collect();
        bail!(
            "the run has no state `{state}`; its states: {}",
            names.join(", ")
        );
    };
    let path = run.require(run_folder::File::StateCheckpoint, &[state])?;
    let a = SphereAssembly::open(&path).with_context(|| format!("reading {}", path.display()))?;
    let scene = scene::run_scene(run)?.scene;
    let title = format!("noncoax 3D state {state} of scene {}", scene.name);
    let probes = probe_plan(&a, &scene, record, twins)?;
    Ok(serde_json::to_string(&state_file(
        &a, state, &title, probes,
    ))?)
}
