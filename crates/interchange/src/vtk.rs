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
//! A 3D state (`dimension = 3`) is written the same way with the files'
//! own names: its spheres in `<state>-discs.vtu` (no `angle`; the angular
//! velocity a vector; the stress `(1/V_i) Σ_c f_ic ⊗ (x_c − x_i)` over the
//! sphere's volume, the pressure `−tr/3`), the contacts' `tangential_force`
//! the spring vector, and the cell one `VTK_HEXAHEDRON` with its `volume`
//! ([`VtkDim`] holds what differs).
//!
//! The disc stress is `σ_i = (1/(π r_i²)) Σ_c f_ic ⊗ (x_c − x_i)` over its
//! contacts, `f_ic` the force on disc `i` and `x_c` the contact point (mid
//! overlap); tension positive. It adds up to the Love–Weber stress of the
//! cell: `Σ_i π r_i² σ_i = −Σ_c f_c ⊗ l_c = A·σ` (before symmetrisation).
//! Tensors are written as 9 components (row-major 3×3, z row and column 0),
//! vectors as 3 (z = 0).

use anyhow::{Context, Result};
use dem_cell::{Assembly, Cell, CellDim};
use dem_core::{Dim, Friction, Mat2, Mat3, Matrix, Three, Two, Vec2, Vec3, Vector};
use run_folder::File;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `VTK_VERTEX`.
const VERTEX: u8 = 1;
/// `VTK_LINE`.
const LINE: u8 = 3;
/// `VTK_QUAD`.
const QUAD: u8 = 9;
/// `VTK_HEXAHEDRON`.
const HEXAHEDRON: u8 = 12;

/// What the VTK files of a dimension write differently.
pub trait VtkDim<const K: usize>: CellDim<K> {
    /// Components of a spin as written (1 about z in the plane, 3 in space).
    const SPIN: usize;
    /// Components of a contact's tangential force (1 along `t`, or 3).
    const SPRING: usize;
    /// A vector's three components as text (z = 0 in the plane).
    fn vec3(v: Self::Vec) -> [String; 3];
    /// A spin's components as text.
    fn spin(w: Self::Spin) -> Vec<String>;
    /// A tangential force's components as text.
    fn spring(s: Self::Spring) -> Vec<String>;
    /// A tensor as 9 components, row-major 3×3.
    fn tensor9(m: &Self::Mat) -> [String; 9];
    /// `−tr/N` of a particle's stress.
    fn pressure(m: &Self::Mat) -> f64;
    /// The particle's rotation angle, where it keeps one.
    fn angle(a: Self::Angle) -> Option<f64>;
    /// The cell's corners from the origin, in the order of its one VTK cell,
    /// that cell's type, and the name of its measure (`area`, `volume`).
    fn corners(h: &Self::Mat) -> (Vec<Self::Vec>, u8, &'static str);
}

impl VtkDim<3> for Two {
    const SPIN: usize = 1;
    const SPRING: usize = 1;
    fn vec3(v: Vec2) -> [String; 3] {
        [f(v.x), f(v.y), "0".into()]
    }
    fn spin(w: f64) -> Vec<String> {
        vec![f(w)]
    }
    fn spring(s: f64) -> Vec<String> {
        vec![f(s)]
    }
    fn tensor9(m: &Mat2) -> [String; 9] {
        let z = || "0".to_owned();
        [f(m.xx), f(m.xy), z(), f(m.yx), f(m.yy), z(), z(), z(), z()]
    }
    fn pressure(m: &Mat2) -> f64 {
        -0.5 * m.trace()
    }
    fn angle(a: f64) -> Option<f64> {
        Some(a)
    }
    fn corners(h: &Mat2) -> (Vec<Vec2>, u8, &'static str) {
        let (ca, cb) = (h.column(0), h.column(1));
        (vec![Vec2::ZERO, ca, ca + cb, cb], QUAD, "area")
    }
}

impl VtkDim<6> for Three {
    const SPIN: usize = 3;
    const SPRING: usize = 3;
    fn vec3(v: Vec3) -> [String; 3] {
        [f(v.x), f(v.y), f(v.z)]
    }
    fn spin(w: Vec3) -> Vec<String> {
        Three::vec3(w).to_vec()
    }
    fn spring(s: Vec3) -> Vec<String> {
        Three::vec3(s).to_vec()
    }
    fn tensor9(m: &Mat3) -> [String; 9] {
        let r = m.m;
        std::array::from_fn(|k| f(r[k / 3][k % 3]))
    }
    fn pressure(m: &Mat3) -> f64 {
        -m.trace() / 3.0
    }
    fn angle((): ()) -> Option<f64> {
        None
    }
    fn corners(h: &Mat3) -> (Vec<Vec3>, u8, &'static str) {
        let (a, b, c) = (h.column(0), h.column(1), h.column(2));
        let o = Vec3::ZERO;
        // VTK's hexahedron: the bottom face, then the top face above it.
        (
            vec![o, a, a + b, b, c, a + c, a + b + c, b + c],
            HEXAHEDRON,
            "volume",
        )
    }
}

/// The per-disc fields of a state that the VTK files hold.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscFields<D: Dim = Two> {
    /// Centres wrapped into the cell.
    pub pos: Vec<D::Vec>,
    /// Absolute velocities `v_fluct + L·x` at the wrapped centres.
    pub vel: Vec<D::Vec>,
    /// Contacts per disc.
    pub contacts: Vec<u32>,
    /// Average stress of each disc (unsymmetrised).
    pub stress: Vec<D::Mat>,
}

/// The per-disc fields of `a`.
pub fn disc_fields<D: VtkDim<K>, const K: usize>(a: &Assembly<D, K>) -> DiscFields<D> {
    let d = &a.state.discs;
    let c = &a.state.contacts;
    let h = &a.cell.h;
    let n = d.len();
    let pos: Vec<D::Vec> = d.pos.iter().map(|&x| a.cell.wrap(x)).collect();
    let vel = (0..n).map(|i| d.vel[i] + a.cell.l.apply(pos[i])).collect();
    let mut contacts = vec![0u32; n];
    let mut moment = vec![D::Mat::ZERO; n];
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
        moment[ib] += D::Mat::outer(f, rb);
        moment[ia] += D::Mat::outer(f * -1.0, ra);
        contacts[ia] += 1;
        contacts[ib] += 1;
    }
    let stress = moment
        .iter()
        .zip(&d.radius)
        .map(|(m, r)| *m * (1.0 / D::measure(*r)))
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
pub fn write_state<D: VtkDim<K>, const K: usize>(
    a: &Assembly<D, K>,
    name: &str,
    dir: &Path,
) -> Result<StateFiles> {
    let in_dir = |f| dir.join(run_folder::entry(f).file_name(&[name]));
    let files = StateFiles {
        discs: in_dir(File::VtkDiscs),
        contacts: in_dir(File::VtkContacts),
        cell: in_dir(File::VtkCell),
    };
    let f = disc_fields(a);
    run_folder::write_atomic(&files.discs, discs_vtu(a, &f).as_bytes())?;
    run_folder::write_atomic(&files.contacts, contacts_vtu(a, &f).as_bytes())?;
    run_folder::write_atomic(&files.cell, cell_vtu(&a.cell).as_bytes())?;
    Ok(files)
}

/// Write the VTK files of the stored state checkpointed at `checkpoint`
/// (named `name`) into `dir`.
pub fn write_checkpoint(checkpoint: &Path, name: &str, dir: &Path) -> Result<StateFiles> {
    let a =
        Assembly::load(checkpoint).with_context(|| format!("reading {}", checkpoint.display()))?;
    write_state(&a, name, dir)
}

/// [`write_checkpoint`] of a 3D state.
pub fn write_checkpoint3(checkpoint: &Path, name: &str, dir: &Path) -> Result<StateFiles> {
    let a = dem_cell::SphereAssembly::open(checkpoint)
        .with_context(|| format!("reading {}", checkpoint.display()))?;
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

fn header(points: usize, cells: usize) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"{points}\" NumberOfCells=\"{cells}\">\n"
    )
}

const FOOTER: &str = "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";

fn points<D: VtkDim<K>, const K: usize>(out: &mut String, pts: &[D::Vec]) {
    out.push_str("      <Points>\n");
    array(
        out,
        "Float64",
        Some("Points"),
        3,
        pts.iter().flat_map(|&p| D::vec3(p)),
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

fn discs_vtu<D: VtkDim<K>, const K: usize>(a: &Assembly<D, K>, fl: &DiscFields<D>) -> String {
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
        fl.vel.iter().flat_map(|&v| D::vec3(v)),
    );
    array(
        &mut out,
        "Float64",
        Some("fluctuation_velocity"),
        3,
        d.vel.iter().flat_map(|&v| D::vec3(v)),
    );
    array(
        &mut out,
        "Float64",
        Some("angular_velocity"),
        D::SPIN,
        d.spin.iter().flat_map(|&w| D::spin(w)),
    );
    let angles: Option<Vec<f64>> = d.angle.iter().map(|&a| D::angle(a)).collect();
    if let Some(angles) = angles {
        array(
            &mut out,
            "Float64",
            Some("angle"),
            1,
            angles.iter().map(|&w| f(w)),
        );
    }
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
        d.force.iter().flat_map(|&v| D::vec3(v)),
    );
    array(
        &mut out,
        "Float64",
        Some("stress"),
        9,
        fl.stress.iter().flat_map(D::tensor9),
    );
    array(
        &mut out,
        "Float64",
        Some("pressure"),
        1,
        fl.stress.iter().map(|m| f(D::pressure(m))),
    );
    out.push_str("      </PointData>\n");
    points::<D, K>(&mut out, &fl.pos);
    cells(&mut out, &(0..n).collect::<Vec<_>>(), 1, VERTEX);
    out.push_str(FOOTER);
    out
}

fn contacts_vtu<D: VtkDim<K>, const K: usize>(a: &Assembly<D, K>, fl: &DiscFields<D>) -> String {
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
        D::SPRING,
        active.iter().flat_map(|&k| D::spring(c.ft[k])),
    );
    array(
        &mut out,
        "Float64",
        Some("force"),
        3,
        force.iter().flat_map(|&v| D::vec3(v)),
    );
    array(
        &mut out,
        "Float64",
        Some("branch"),
        3,
        branch.iter().flat_map(|&v| D::vec3(v)),
    );
    array(
        &mut out,
        "UInt8",
        Some("periodic"),
        1,
        active
            .iter()
            .map(|&k| u8::from(c.image()[k] != D::Image::default()).to_string()),
    );
    if let Friction::Coulomb(mu) = a.state.params.law.friction {
        array(
            &mut out,
            "Float64",
            Some("mobilised_friction"),
            1,
            active
                .iter()
                .map(|&k| f(c.ft[k].norm() / (mu * c.normal_force[k]))),
        );
    }
    out.push_str("      </CellData>\n");
    points::<D, K>(&mut out, &pts);
    cells(&mut out, &(0..2 * m).collect::<Vec<_>>(), 2, LINE);
    out.push_str(FOOTER);
    out
}

fn cell_vtu<D: VtkDim<K>, const K: usize>(cell: &Cell<D>) -> String {
    let (corners, ty, measure) = D::corners(&cell.h);
    let n = corners.len();
    let mut out = header(n, 1);
    out.push_str("      <CellData>\n");
    array(
        &mut out,
        "Float64",
        Some(measure),
        1,
        std::iter::once(f(cell.volume())),
    );
    out.push_str("      </CellData>\n");
    points::<D, K>(&mut out, &corners);
    cells(&mut out, &(0..n).collect::<Vec<_>>(), n, ty);
    out.push_str(FOOTER);
    out
}
