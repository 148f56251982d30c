//! What the loading programme does differently in the plane and in space:
//! the cell of a loose packing, the stress path of the isobaric loading and
//! its stored states, and the row of the loading curve. The programme
//! itself (`programme`) is written once over [`Recipe`].
//!
//! In the plane, `σxx` follows the pressure `p0` while `yy` is compressed
//! at the loading rate, without shear; the stored state at `η` is
//! `(−p0(1 − η), −p0(1 + η), 0)`. In space, `zz` (the major axis) is
//! compressed while `xx` and `yy` hold the mean stress `p0` and the Lode
//! parameter `b` (with `x` the intermediate axis, `y` the minor one), without
//! shear; the stored state at `η` has `p = p0`, `q = η·p0` and that `b`.

use crate::StageError;
use crate::checkpointed::Measured;
use crate::programme::{LoadingRow, StateRecord};
use bincode::{Decode, Encode};
use dem_cell::{Assembly, CellDim, Control, SphereAssembly, StageOutcome, Target, Tensor};
use dem_core::{Mat2, Mat3, Stepper, Three, Two};
use plasticity::{Sym2, Sym3};
use run_folder::RunDir;
use scene::Scene;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// What the programme reads back from a row of its loading curve.
pub trait CurveRow {
    /// The name of the state stored at the row, or empty.
    fn stored(&self) -> &str;
    /// The axial strain, positive in compression.
    fn axial_strain(&self) -> f64;
    /// The stress ratio `η = q/p`.
    fn eta(&self) -> f64;
}

impl CurveRow for LoadingRow {
    fn stored(&self) -> &str {
        &self.stored
    }
    fn axial_strain(&self) -> f64 {
        self.axial_strain
    }
    fn eta(&self) -> f64 {
        self.eta
    }
}

impl CurveRow for SphereLoadingRow {
    fn stored(&self) -> &str {
        &self.stored
    }
    fn axial_strain(&self) -> f64 {
        self.axial_strain
    }
    fn eta(&self) -> f64 {
        self.eta
    }
}

/// The loading programme's part of a dimension.
pub trait Recipe<const K: usize>: CellDim<K> {
    /// The kind of the loading's checkpoint.
    const LOADING_KIND: &'static str;
    /// A row of the loading curve (`loading.csv`).
    type Row: CurveRow
        + Clone
        + std::fmt::Debug
        + PartialEq
        + Serialize
        + DeserializeOwned
        + Encode
        + Decode<()>;
    /// The stress of a stored state as `states.json` lists it.
    type Components: Copy
        + std::fmt::Debug
        + PartialEq
        + Serialize
        + DeserializeOwned
        + Encode
        + Decode<()>;

    /// The square (cubic) cell of side `side`.
    fn square(side: f64) -> Self::Mat;
    /// The stress at ratio `eta` on the isobaric path at `p0` (Lode
    /// parameter `lode` in space).
    fn target_stress(p0: f64, eta: f64, lode: f64) -> Self::Sym;
    /// The controls of the isobaric loading at the strain rate `rate`.
    fn loading_at(p0: f64, rate: f64, lode: f64) -> [Control; K];
    /// The axial strain, positive in compression: `−ε_yy` in the plane,
    /// `−ε_zz` in space.
    fn axial_strain(eps: &Self::Sym) -> f64;
    /// The row of the loading curve of what was measured.
    fn row(m: &Measured<Self, K>, unbalanced: f64, stored: &str) -> Self::Row;
    /// The tensor components of a stress, for `states.json`.
    fn stress_components(sigma: &Self::Sym) -> Self::Components;
    /// The imported packing of `run` as the start of a compaction
    /// (`packing.source`): discs only.
    fn imported(scene: &Scene, run: &RunDir) -> Result<Assembly<Self, K>, StageError>;
    /// The imported state of `run` relaxed at its own stress: discs only.
    fn relaxed_import(
        scene: &Scene,
        run: &RunDir,
        stepper: &mut Stepper<Self>,
    ) -> Result<(Assembly<Self, K>, StageOutcome), StageError>;
    /// The records as the probe stages read them (the plane's; empty in
    /// space, whose states are not probed yet).
    fn plane_records(records: &[StateRecord<Self::Components>]) -> Vec<StateRecord>;
}

impl Recipe<3> for Two {
    const LOADING_KIND: &'static str = "noncoax/loading";
    type Row = LoadingRow;
    type Components = [f64; 3];

    fn square(side: f64) -> Mat2 {
        Mat2::diag(side, side)
    }
    fn target_stress(p0: f64, eta: f64, _: f64) -> Sym2 {
        Sym2::new(-p0 * (1.0 - eta), -p0 * (1.0 + eta), 0.0)
    }
    fn loading_at(p0: f64, rate: f64, _: f64) -> [Control; 3] {
        [
            Control::Stress(Target::Pressure(p0)),
            Control::StrainRate(-rate),
            Control::Stress(Target::Fixed(0.0)),
        ]
    }
    fn axial_strain(eps: &Sym2) -> f64 {
        -eps.yy
    }
    fn row(m: &Measured, unbalanced: f64, stored: &str) -> LoadingRow {
        let (eps, s) = (m.eps, &m.summary);
        LoadingRow {
            step: m.step,
            axial_strain: -eps.yy,
            volumetric_strain: -(eps.xx + eps.yy),
            eps_xx: eps.xx,
            eps_yy: eps.yy,
            eps_xy: eps.xy,
            sigma_xx: m.sigma.xx,
            sigma_yy: m.sigma.yy,
            sigma_xy: m.sigma.xy,
            p: m.p,
            q: m.q,
            eta: m.eta,
            porosity: s.porosity,
            coordination: s.coordination,
            coordination_no_rattlers: s.coordination_no_rattlers,
            anisotropy: s.anisotropy,
            unbalanced,
            kinetic_ratio: m.kinetic_ratio,
            stored: stored.to_owned(),
        }
    }
    fn stress_components(sigma: &Sym2) -> [f64; 3] {
        sigma.components()
    }
    fn imported(scene: &Scene, run: &RunDir) -> Result<Assembly, StageError> {
        Ok(crate::programme::imported_assembly(scene, run)?.0)
    }
    fn relaxed_import(
        scene: &Scene,
        run: &RunDir,
        stepper: &mut Stepper,
    ) -> Result<(Assembly, StageOutcome), StageError> {
        crate::programme::relaxed_import(scene, run, stepper)
    }
    fn plane_records(records: &[StateRecord]) -> Vec<StateRecord> {
        records.to_vec()
    }
}

/// The principal stresses `σ1 ≥ σ2 ≥ σ3` (compression magnitudes) of mean
/// `p`, deviator `q = sqrt(3/2·s:s)` and Lode parameter `b`:
/// `q = (σ1 − σ3)·sqrt(1 − b + b²)`.
pub fn principal_stresses(p: f64, q: f64, b: f64) -> [f64; 3] {
    let d = q / (1.0 - b + b * b).sqrt();
    let s3 = p - d * (1.0 + b) / 3.0;
    [s3 + d, s3 + b * d, s3]
}

/// The Lode parameter `b = (σ2 − σ3)/(σ1 − σ3)` of the principal stresses
/// of a stress whose principal axes are the cell's (compression
/// magnitudes; 0 where `σ1 = σ3`).
pub fn lode_of(sigma: &Sym3) -> f64 {
    let mut s = [-sigma.xx, -sigma.yy, -sigma.zz];
    s.sort_by(|a, b| b.total_cmp(a));
    let spread = s[0] - s[2];
    if spread > 0.0 {
        (s[1] - s[2]) / spread
    } else {
        0.0
    }
}

/// A row of the 3D loading curve. Strains from the compacted state,
/// stresses tension positive; `axial_strain = −ε_zz` and `volumetric_strain
/// = −tr ε` are positive in compression.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Encode, Decode)]
pub struct SphereLoadingRow {
    /// Step count.
    pub step: u64,
    /// `−ε_zz`.
    pub axial_strain: f64,
    /// `−(ε_xx + ε_yy + ε_zz)`.
    pub volumetric_strain: f64,
    /// `ε_xx`.
    pub eps_xx: f64,
    /// `ε_yy`.
    pub eps_yy: f64,
    /// `ε_zz`.
    pub eps_zz: f64,
    /// `σ_xx`.
    pub sigma_xx: f64,
    /// `σ_yy`.
    pub sigma_yy: f64,
    /// `σ_zz`.
    pub sigma_zz: f64,
    /// `σ_yz`.
    pub sigma_yz: f64,
    /// `σ_xz`.
    pub sigma_xz: f64,
    /// `σ_xy`.
    pub sigma_xy: f64,
    /// Pressure `p = −tr σ/3`.
    pub p: f64,
    /// `q = sqrt(3/2·s:s)`.
    pub q: f64,
    /// `η = q/p`.
    pub eta: f64,
    /// Lode parameter `b` of the principal stresses.
    pub lode: f64,
    /// Porosity.
    pub porosity: f64,
    /// Coordination number.
    pub coordination: f64,
    /// Coordination number without rattlers.
    pub coordination_no_rattlers: f64,
    /// Fabric anisotropy `15/2·sqrt(3/2·dev Φ:dev Φ)`.
    pub anisotropy: f64,
    /// Unbalanced-force ratio.
    pub unbalanced: f64,
    /// Kinetic energy over `p0·V`.
    pub kinetic_ratio: f64,
    /// Name of the state stored at this row, or empty.
    pub stored: String,
}

/// Other codes' packings are imported in the plane only.
fn no_import() -> StageError {
    StageError::Scene(
        "packing.source: a 3D scene starts from a random packing (imports are of discs)".into(),
    )
}

impl Recipe<6> for Three {
    const LOADING_KIND: &'static str = "noncoax/loading3d";
    type Row = SphereLoadingRow;
    type Components = [f64; 6];

    fn square(side: f64) -> Mat3 {
        Mat3::diag(side, side, side)
    }
    fn target_stress(p0: f64, eta: f64, lode: f64) -> Sym3 {
        let [s1, s2, s3] = principal_stresses(p0, eta * p0, lode);
        Sym3::new(-s2, -s3, -s1, 0.0, 0.0, 0.0)
    }
    fn loading_at(p0: f64, rate: f64, lode: f64) -> [Control; 6] {
        let fixed = |v| Control::Stress(Target::Fixed(v));
        [
            Control::Stress(Target::Lode { p: p0, b: lode }),
            Control::Stress(Target::Lode { p: p0, b: lode }),
            Control::StrainRate(-rate),
            fixed(0.0),
            fixed(0.0),
            fixed(0.0),
        ]
    }
    fn axial_strain(eps: &Sym3) -> f64 {
        -eps.zz
    }
    fn row(m: &Measured<Three, 6>, unbalanced: f64, stored: &str) -> SphereLoadingRow {
        let (e, s, g) = (m.eps, &m.summary, m.sigma);
        SphereLoadingRow {
            step: m.step,
            axial_strain: -e.zz,
            volumetric_strain: -(e.xx + e.yy + e.zz),
            eps_xx: e.xx,
            eps_yy: e.yy,
            eps_zz: e.zz,
            sigma_xx: g.xx,
            sigma_yy: g.yy,
            sigma_zz: g.zz,
            sigma_yz: g.yz,
            sigma_xz: g.xz,
            sigma_xy: g.xy,
            p: m.p,
            q: m.q,
            eta: m.eta,
            lode: lode_of(&g),
            porosity: s.porosity,
            coordination: s.coordination,
            coordination_no_rattlers: s.coordination_no_rattlers,
            anisotropy: s.anisotropy,
            unbalanced,
            kinetic_ratio: m.kinetic_ratio,
            stored: stored.to_owned(),
        }
    }
    fn stress_components(sigma: &Sym3) -> [f64; 6] {
        sigma.components()
    }
    fn imported(_: &Scene, _: &RunDir) -> Result<SphereAssembly, StageError> {
        Err(no_import())
    }
    fn relaxed_import(
        _: &Scene,
        _: &RunDir,
        _: &mut Stepper<Three>,
    ) -> Result<(SphereAssembly, StageOutcome), StageError> {
        Err(no_import())
    }
    fn plane_records(_: &[StateRecord<[f64; 6]>]) -> Vec<StateRecord> {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_principal_stresses_have_the_mean_deviator_and_lode_asked_for() {
        for (p, q, b) in [
            (1.0, 0.6, 0.5),
            (2.0, 1.5, 0.0),
            (1.0, 0.3, 1.0),
            (3.0, 1.0, 0.2),
        ] {
            let s = principal_stresses(p, q, b);
            let sigma = Sym3::new(-s[1], -s[2], -s[0], 0.0, 0.0, 0.0);
            assert!((sigma.pressure() - p).abs() < 1e-14 * p);
            assert!((sigma.q() - q).abs() < 1e-14 * p);
            assert!((lode_of(&sigma) - b).abs() < 1e-14, "{s:?}");
            assert!(s[0] >= s[1] && s[1] >= s[2]);
            // The servo's target for x and y from the measured σ1 gives
            // the same σ2 and σ3.
            let t = Target::Lode { p, b };
            assert!((t.value(0, 0, &sigma) - sigma.xx).abs() < 1e-14 * p);
            assert!((t.value(0, 1, &sigma) - sigma.yy).abs() < 1e-14 * p);
        }
    }
}
