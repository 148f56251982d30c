//! VTK XML unstructured grids (`.vtu`, ASCII) of a stored state, to open
//! the packing in ParaView:
//!
//! - `<state>-discs.vtu`: one `VTK_VERTEX` cell per disc at its centre
//!   (wrapped into the cell), with point data `id`, `radius`, `mass`,
//!   `velocity` (absolute, `v = v_fluct + L·x`), `fluctuation_velocity`,
//!   `angular_velocity` (about z), `angle`, `contacts` (count), `force`
//!   (resultant contact force of the last step), `stress` (the disc's
//!   average stress, below) and `pressure` (`−tr/2` of it);
//! - `<state>-contacts.vtu`: one `VTK_LINE` cell per contact from the
//!   centre of disc `a` to `x_a + l` (`l` the branch vector with the
//!   periodic shift, so a contact across the boundary ends outside the cell
//!   instead of spanning it), with cell data `disc_a`, `disc_b`,
//!   `normal_force`, `tangential_force` (signed, along `t = e_z × n`),
//!   `force` (the force `a` exerts on `b`), `branch`, `periodic` (1 where the
//!   contact crosses the boundary) and `mobilised_friction` `|f_t|/(μ·f_n)`
//!   (with Coulomb friction only);
//! - `<state>-cell.vtu`: the periodic cell as one `VTK_QUAD`.
//!
//! The disc stress is `σ_i = (1/(π r_i²)) Σ_c f_ic ⊗ (x_c − x_i)` over its
//! contacts, `f_ic` the force on disc `i` and `x_c` the contact point (mid
//! overlap); tension positive. It adds up to the Love–Weber stress of the
//! cell: `Σ_i π r_i² σ_i = −Σ_c f_c ⊗ l_c = A·σ` (before symmetrisation).
//! Tensors are written as 9 components (row-major 3×3, z row and column 0),
//! vectors as 3 (z = 0).

use anyhow::{Context, Result};
use dem_cell::Assembly;
use dem_core::{Friction, Mat2, Vec2};
use run_folder::File;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `VTK_VERTEX`.
const VERTEX: u8 = 1;
/// `VTK_LINE`.
const LINE: u8 = 3;
/// `VTK_QUAD`.
const QUAD: u8 = 9;

/// The per-disc fields of a state that the VTK files hold.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscFields {
    /// Centres wrapped into the cell.
    pub pos: Vec<Vec2>,
    /// Absolute velocities `v_fluct + L·x` at the wrapped centres.
    pub vel: Vec<Vec2>,
    /// Contacts per disc.
    pub contacts: Vec<u32>,
    /// Average stress of each disc (unsymmetrised).
    pub stress: Vec<Mat2>,
}

/// The per-disc fields of `a`.
pub fn disc_fields(a: &Assembly) -> DiscFields {
    let d = &a.state.discs;
    let c = &a.state.contacts;
    let h = &a.cell.h;
    let n = d.len();
    let pos: Vec<Vec2> = d.pos.iter().map(|&x| a.cell.wrap(x)).collect();
    let vel = (0..n).map(|i| d.vel[i] + a.cell.l.apply(pos[i])).collect();
    let mut contacts = vec![0u32; n];
    let mut moment = vec![Mat2::ZERO; n];
    for k in c.active() {
        let (ia, ib) = (c.a()[k] as usize, c.b()[k] as usize);
        let l = c.branch(k, &d.pos, h);
        let dist = l.norm();
        let nrm = l * (1.0 / dist);
        let overlap = d.radius[ia] + d.radius[ib] - dist;
        // Contact point relative to each centre.
        let ra = nrm * (d.radius[ia] - 0.5 * overlap);
        let rb = ra - l;
        let f = c.force_on_b(k, &d.pos, h);
        moment[ib] += f.outer(rb);
        moment[ia] += (f * -1.0).outer(ra);
        contacts[ia] += 1;
        contacts[ib] += 1;
    }
    let stress = moment
        .iter()
        .zip(&d.radius)
        .map(|(m, r)| *m * (1.0 / (std::f64::consts::PI * r * r)))
        .collect();
    DiscFields {
        pos,
        vel,
        contacts,
        stress,
    }
}

/// The three files written for a state.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StateFiles {
    /// `<state>-discs.vtu`.
    pub discs: PathBuf,
    /// `<state>-contacts.vtu`.
    pub contacts: PathBuf,
    /// `<state>-cell.vtu`.
    pub cell: PathBuf,
}

/// Write the VTK files of state `name` of assembly `a` into `dir`.
pub fn write_state(a: &Assembly, name: &str, dir: &Path) -> Result<StateFiles> {
    let in_dir = |f| dir.join(run_folder::entry(f).file_name(&[name]));
    let files = StateFiles {
        discs: in_dir(File::VtkDiscs),
        contacts: in_dir(File::VtkContacts),
        cell: in_dir(File::VtkCell),
    };
    let f = disc_fields(a);
    run_folder::write_atomic(&files.discs, discs_vtu(a, &f).as_bytes())?;
    run_folder::write_atomic(&files.contacts, contacts_vtu(a, &f).as_bytes())?;
    run_folder::write_atomic(&files.cell, cell_vtu(a).as_bytes())?;
    Ok(files)
}

/// Write the VTK files of the stored state checkpointed at `checkpoint`
/// (named `name`) into `dir`.
pub fn write_checkpoint(checkpoint: &Path, name: &str, dir: &Path) -> Result<StateFiles> {
    let a =
        Assembly::load(checkpoint).with_context(|| format!("reading {}", checkpoint.display()))?;
    write_state(&a, name, dir)
}

/// A data array of `components` per tuple.
fn array<I: IntoIterator<Item = String>>(
    out: &mut String,
    ty: &str,
    name: Option<&str>,
    components: usize,
    values: I,
) {
    let name = name.map_or(String::new(), |n| format!(" Name=\"{n}\""));
    let _ = writeln!(
        out,
        "        <DataArray type=\"{ty}\"{name} NumberOfComponents=\"{components}\" format=\"ascii\">"
    );
    let mut line = String::new();
    for (i, v) in values.into_iter().enumerate() {
        if i % (6 * components.max(1)) == 0 && !line.is_empty() {
            let _ = writeln!(out, "          {}", line.trim_end());
            line.clear();
        }
        line.push_str(&v);
        line.push(' ');
    }
    if !line.is_empty() {
        let _ = writeln!(out, "          {}", line.trim_end());
    }
    out.push_str("        </DataArray>\n");
}

fn f(v: f64) -> String {
    format!("{v:e}")
}

fn vec3(v: Vec2) -> [String; 3] {
    [f(v.x), f(v.y), "0".into()]
}

fn tensor9(m: &Mat2) -> [String; 9] {
    let z = || "0".to_owned();
    [f(m.xx), f(m.xy), z(), f(m.yx), f(m.yy), z(), z(), z(), z()]
}

fn header(points: usize, cells: usize) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"{points}\" NumberOfCells=\"{cells}\">\n"
    )
}

const FOOTER: &str = "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";

fn points(out: &mut String, pts: &[Vec2]) {
    out.push_str("      <Points>\n");
    array(
        out,
        "Float64",
        Some("Points"),
        3,
        pts.iter().flat_map(|&p| vec3(p)),
    );
    out.push_str("      </Points>\n");
}

fn cells(out: &mut String, connectivity: &[usize], per_cell: usize, ty: u8) {
    let n = connectivity.len() / per_cell.max(1);
    out.push_str("      <Cells>\n");
    array(
        out,
        "Int64",
        Some("connectivity"),
        1,
        connectivity.iter().map(|c| c.to_string()),
    );
    array(
        out,
        "Int64",
        Some("offsets"),
        1,
        (1..=n).map(|i| (i * per_cell).to_string()),
    );
    array(
        out,
        "UInt8",
        Some("types"),
        1,
        (0..n).map(|_| ty.to_string()),
    );
    out.push_str("      </Cells>\n");
}

fn discs_vtu(a: &Assembly, fl: &DiscFields) -> String {
    let d = &a.state.discs;
    let n = d.len();
    let mut out = header(n, n);
    out.push_str("      <PointData Scalars=\"radius\" Vectors=\"velocity\" Tensors=\"stress\">\n");
    array(
        &mut out,
        "Int64",
        Some("id"),
        1,
        (0..n).map(|i| i.to_string()),
    );
    array(
        &mut out,
        "Float64",
        Some("radius"),
        1,
        d.radius.iter().map(|&r| f(r)),
    );
    array(
        &mut out,
        "Float64",
        Some("mass"),
        1,
        d.mass.iter().map(|&m| f(m)),
    );
    array(
        &mut out,
        "Float64",
        Some("velocity"),
        3,
        fl.vel.iter().flat_map(|&v| vec3(v)),
    );
    array(
        &mut out,
        "Float64",
        Some("fluctuation_velocity"),
        3,
        d.vel.iter().flat_map(|&v| vec3(v)),
    );
    array(
        &mut out,
        "Float64",
        Some("angular_velocity"),
        1,
        d.spin.iter().map(|&w| f(w)),
    );
    array(
        &mut out,
        "Float64",
        Some("angle"),
        1,
        d.angle.iter().map(|&w| f(w)),
    );
    array(
        &mut out,
        "Int32",
        Some("contacts"),
        1,
        fl.contacts.iter().map(|c| c.to_string()),
    );
    array(
        &mut out,
        "Float64",
        Some("force"),
        3,
        d.force.iter().flat_map(|&v| vec3(v)),
    );
    array(
        &mut out,
        "Float64",
        Some("stress"),
        9,
        fl.stress.iter().flat_map(tensor9),
    );
    array(
        &mut out,
        "Float64",
        Some("pressure"),
        1,
        fl.stress.iter().map(|m| f(-0.5 * m.trace())),
    );
    out.push_str("      </PointData>\n");
    points(&mut out, &fl.pos);
    cells(&mut out, &(0..n).collect::<Vec<_>>(), 1, VERTEX);
    out.push_str(FOOTER);
    out
}

fn contacts_vtu(a: &Assembly, fl: &DiscFields) -> String {
    let d = &a.state.discs;
    let c = &a.state.contacts;
    let h = &a.cell.h;
    let active: Vec<usize> = c.active().collect();
    let m = active.len();
    let mut pts = Vec::with_capacity(2 * m);
    let mut branch = Vec::with_capacity(m);
    let mut force = Vec::with_capacity(m);
    for &k in &active {
        let l = c.branch(k, &d.pos, h);
        let xa = fl.pos[c.a()[k] as usize];
        pts.push(xa);
        pts.push(xa + l);
        branch.push(l);
        force.push(c.force_on_b(k, &d.pos, h));
    }
    let mut out = header(2 * m, m);
    out.push_str("      <CellData Scalars=\"normal_force\" Vectors=\"force\">\n");
    array(
        &mut out,
        "Int64",
        Some("disc_a"),
        1,
        active.iter().map(|&k| c.a()[k].to_string()),
    );
    array(
        &mut out,
        "Int64",
        Some("disc_b"),
        1,
        active.iter().map(|&k| c.b()[k].to_string()),
    );
    array(
        &mut out,
        "Float64",
        Some("normal_force"),
        1,
        active.iter().map(|&k| f(c.normal_force[k])),
    );
    array(
        &mut out,
        "Float64",
        Some("tangential_force"),
        1,
        active.iter().map(|&k| f(c.ft[k])),
    );
    array(
        &mut out,
        "Float64",
        Some("force"),
        3,
        force.iter().flat_map(|&v| vec3(v)),
    );
    array(
        &mut out,
        "Float64",
        Some("branch"),
        3,
        branch.iter().flat_map(|&v| vec3(v)),
    );
    array(
        &mut out,
        "UInt8",
        Some("periodic"),
        1,
        active
            .iter()
            .map(|&k| u8::from(c.image()[k] != [0, 0]).to_string()),
    );
    if let Friction::Coulomb(mu) = a.state.params.law.friction {
        array(
            &mut out,
            "Float64",
            Some("mobilised_friction"),
            1,
            active
                .iter()
                .map(|&k| f(c.ft[k].abs() / (mu * c.normal_force[k]))),
        );
    }
    out.push_str("      </CellData>\n");
    points(&mut out, &pts);
    cells(&mut out, &(0..2 * m).collect::<Vec<_>>(), 2, LINE);
    out.push_str(FOOTER);
    out
}

fn cell_vtu(a: &Assembly) -> String {
    let h = &a.cell.h;
    let (ca, cb) = (h.column(0), h.column(1));
    let corners = [Vec2::ZERO, ca, ca + cb, cb];
    let mut out = header(4, 1);
    out.push_str("      <CellData>\n");
    array(
        &mut out,
        "Float64",
        Some("area"),
        1,
        std::iter::once(f(a.cell.area())),
    );
    out.push_str("      </CellData>\n");
    points(&mut out, &corners);
    cells(&mut out, &[0, 1, 2, 3], 4, QUAD);
    out.push_str(FOOTER);
    out
}
