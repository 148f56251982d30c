//! # noncoax-python
//!
//! One job: the native half of the Python package `noncoax` (`python/`,
//! built with maturin). It puts `plasticity` (the stress frame, the flow
//! rule, the material model and its strain-driven update, stress paths),
//! `calib` (the state fit) and `baselines` (the comparison models) behind
//! plain Python values: tensors as `[xx, yy, xy]` tensor components (shear
//! not scaled), 3×3 matrices as rows in Mandel components, a rule as the
//! tuple `(k1, k2, n1, m1)` with directions in the `(d̂, ŝ, q̂)` frame, a
//! probe set as one tuple ([`Probes`]), fit results as the JSON of the rows
//! of `fits.json` and `baselines.json`.
//!
//! The Python layer (`python/noncoax/`) turns these into NumPy arrays and
//! classes; this module holds no physics of its own. Every error of the
//! Rust crates becomes a `ValueError` carrying their message.

use calib::{FitOptions, FitRow, ProbeSample, ProbeSet, RuleForm};
use plasticity::path::{integrate as integrate_path, rotation_path as rotation_stresses};
use plasticity::{
    Compliance, Components, ElasticCompliance, ElastoPlastic, NonCoaxialRule, QBranch, StressBasis,
    Sym2, Zone,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Tensor components `[xx, yy, xy]`.
type Tensor = [f64; 3];
/// A 3×3 matrix by rows.
type Matrix = [[f64; 3]; 3];
/// A rule as `(k1, k2, n1, m1)`, directions as `[d, s, q]`.
type RuleTuple = (f64, f64, [f64; 3], [f64; 3]);
/// A 3D update as `(dsigma, tangent rows, loading)`.
type SpaceUpdateTuple = ([f64; 6], [[f64; 6]; 6], [bool; 2]);
/// A zone as `(loading, dσ_q ≥ 0)`.
type ZoneTuple = (bool, bool);

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn sym(v: Tensor) -> Sym2 {
    Sym2::new(v[0], v[1], v[2])
}

fn tensor(s: &Sym2) -> Tensor {
    [s.xx, s.yy, s.xy]
}

fn comps(v: [f64; 3]) -> Components {
    Components::new(v[0], v[1], v[2])
}

fn basis_of(sigma: Tensor) -> PyResult<StressBasis> {
    StressBasis::of(&sym(sigma)).map_err(value_error)
}

fn rule_of(r: RuleTuple) -> PyResult<NonCoaxialRule> {
    NonCoaxialRule::new(r.0, r.1, comps(r.2), comps(r.3)).map_err(value_error)
}

fn rule_tuple(r: &NonCoaxialRule) -> RuleTuple {
    (r.k1(), r.k2(), r.n1().to_array(), r.m1().to_array())
}

fn zone_tuple(z: Zone) -> ZoneTuple {
    (z.loading, z.branch == QBranch::NonNegative)
}

/// The material model: the rule and the elastic compliance (Mandel rows),
/// fixed in `x, y` or, with `measured_at`, restated in the frame of the
/// stress it was measured at so that it turns with the stress.
fn material_of(
    rule: RuleTuple,
    elastic: Matrix,
    measured_at: Option<Tensor>,
) -> PyResult<ElastoPlastic> {
    let c = Compliance::new(elastic);
    let elastic = match measured_at {
        Some(s) => ElasticCompliance::in_stress_frame_of(&c, &sym(s)).map_err(value_error)?,
        None => ElasticCompliance::Fixed(c),
    };
    ElastoPlastic::new(elastic, rule_of(rule)?).map_err(value_error)
}

/// Checks a material model: the rule, a positive-definite elastic
/// compliance, a `measured_at` stress with a frame.
#[pyfunction]
#[pyo3(signature = (rule, elastic, measured_at))]
fn material_check(rule: RuleTuple, elastic: Matrix, measured_at: Option<Tensor>) -> PyResult<()> {
    material_of(rule, elastic, measured_at).map(|_| ())
}

/// The unit tensors `(d̂, ŝ, q̂)` of the frame of `sigma`.
#[pyfunction]
fn stress_basis(sigma: Tensor) -> PyResult<(Tensor, Tensor, Tensor)> {
    let b = basis_of(sigma)?;
    let unit = |c| tensor(&b.tensor(&c));
    Ok((
        unit(Components::new(1.0, 0.0, 0.0)),
        unit(Components::new(0.0, 1.0, 0.0)),
        unit(Components::new(0.0, 0.0, 1.0)),
    ))
}

/// The components `[A_d, A_s, A_q]` of the tensor `a` on the frame of `sigma`.
#[pyfunction]
fn components(sigma: Tensor, a: Tensor) -> PyResult<[f64; 3]> {
    Ok(basis_of(sigma)?.components(&sym(a)).to_array())
}

/// The tensor of the components `c = [A_d, A_s, A_q]` on the frame of `sigma`.
#[pyfunction]
fn from_components(sigma: Tensor, c: [f64; 3]) -> PyResult<Tensor> {
    Ok(tensor(&basis_of(sigma)?.tensor(&comps(c))))
}

/// The split `a = a_p + a_q` into its coaxial (in-plane) and non-coaxial
/// (out-of-plane) parts with `sigma`.
#[pyfunction]
fn split(sigma: Tensor, a: Tensor) -> PyResult<(Tensor, Tensor)> {
    let (p, q) = basis_of(sigma)?.split(&sym(a));
    Ok((tensor(&p), tensor(&q)))
}

/// The rule as checked and normalised by `plasticity`.
#[pyfunction]
fn rule_new(rule: RuleTuple) -> PyResult<RuleTuple> {
    Ok(rule_tuple(&rule_of(rule)?))
}

/// The rule's plastic strain increment of `dsigma` at `sigma`.
#[pyfunction]
fn plastic_strain(rule: RuleTuple, sigma: Tensor, dsigma: Tensor) -> PyResult<Tensor> {
    let r = rule_of(rule)?;
    let b = basis_of(sigma)?;
    Ok(tensor(
        &r.plastic_strain_in(&b, &sym(dsigma)).map_err(value_error)?,
    ))
}

/// The elastic and plastic strain increments of `dsigma` at `sigma`.
#[pyfunction]
#[pyo3(signature = (rule, elastic, measured_at, sigma, dsigma))]
fn strain(
    rule: RuleTuple,
    elastic: Matrix,
    measured_at: Option<Tensor>,
    sigma: Tensor,
    dsigma: Tensor,
) -> PyResult<(Tensor, Tensor)> {
    let m = material_of(rule, elastic, measured_at)?;
    let d = m.strain(&sym(sigma), &sym(dsigma)).map_err(value_error)?;
    Ok((tensor(&d.elastic), tensor(&d.plastic)))
}

/// The strain-driven update: the stress increment of `deps` at `sigma`, its
/// zone, every zone it is consistent with, and the consistent tangent
/// (Mandel rows).
#[pyfunction]
#[pyo3(signature = (rule, elastic, measured_at, sigma, deps))]
fn stress_increment(
    rule: RuleTuple,
    elastic: Matrix,
    measured_at: Option<Tensor>,
    sigma: Tensor,
    deps: Tensor,
) -> PyResult<(Tensor, ZoneTuple, Vec<ZoneTuple>, Matrix)> {
    let m = material_of(rule, elastic, measured_at)?;
    let u = m
        .stress_increment(&sym(sigma), &sym(deps))
        .map_err(value_error)?;
    Ok((
        tensor(&u.dsigma),
        zone_tuple(u.zone),
        u.zones.into_iter().map(zone_tuple).collect(),
        u.tangent.rows(),
    ))
}

/// The accumulated elastic and plastic strains along the stresses `path`
/// (from zero at the first point), and the zone of each step (`None` at the
/// first point).
#[pyfunction]
#[pyo3(signature = (rule, elastic, measured_at, path))]
#[allow(clippy::type_complexity)]
fn integrate(
    rule: RuleTuple,
    elastic: Matrix,
    measured_at: Option<Tensor>,
    path: Vec<Tensor>,
) -> PyResult<(Vec<Tensor>, Vec<Tensor>, Vec<Option<ZoneTuple>>)> {
    let m = material_of(rule, elastic, measured_at)?;
    let path: Vec<Sym2> = path.into_iter().map(sym).collect();
    let points = integrate_path(&m, &path).map_err(value_error)?;
    Ok((
        points.iter().map(|p| tensor(&p.eps_elastic)).collect(),
        points.iter().map(|p| tensor(&p.eps_plastic)).collect(),
        points.iter().map(|p| p.zone.map(zone_tuple)).collect(),
    ))
}

/// `steps + 1` stresses at constant `p`, `q` whose principal axes turn
/// evenly from `theta0` to `theta1` (radians; `θ` as in
/// `Sym2::from_p_q_axis`: at `θ = 0`, y is the more compressed axis).
#[pyfunction]
fn rotation_path(p: f64, q: f64, theta0: f64, theta1: f64, steps: usize) -> Vec<Tensor> {
    rotation_stresses(p, q, theta0, theta1, steps)
        .iter()
        .map(tensor)
        .collect()
}

/// A probe set as the Python layer passes it: the state's name and stress,
/// then one row per probe of the achieved stress increment, the total and
/// the elastic strain increments, and convergence.
#[derive(FromPyObject)]
struct Probes(
    String,
    Tensor,
    Vec<Tensor>,
    Vec<Tensor>,
    Vec<Tensor>,
    Vec<bool>,
);

impl Probes {
    /// The calibration set; an error naming the column whose length is not
    /// that of `dsigma`.
    fn set(self) -> PyResult<ProbeSet> {
        let Probes(state, sigma, dsigma, deps, deps_e, converged) = self;
        let n = dsigma.len();
        for (name, len) in [
            ("deps", deps.len()),
            ("deps_e", deps_e.len()),
            ("converged", converged.len()),
        ] {
            if len != n {
                return Err(PyValueError::new_err(format!(
                    "{name} has {len} rows, dsigma has {n}: every column needs one row per probe"
                )));
            }
        }
        let samples = (0..n)
            .map(|i| ProbeSample::new(sym(dsigma[i]), sym(deps[i]), sym(deps_e[i]), converged[i]))
            .collect();
        Ok(ProbeSet::new(state, sym(sigma), samples))
    }
}

fn options(json: &str) -> PyResult<FitOptions> {
    serde_json::from_str(json).map_err(|e| value_error(format!("fit options: {e}")))
}

fn to_json(v: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(v).map_err(value_error)
}

/// The state fit (`N̂1`, `K1·M̂1`, `K2`, intervals, goodness of fit) as the
/// JSON of its row of `fits.json`, compliances times `kbar`.
#[pyfunction]
fn fit_state(probes: Probes, kbar: f64, options_json: &str) -> PyResult<String> {
    let set = probes.set()?;
    let fit = calib::fit_state(&set, &options(options_json)?).map_err(value_error)?;
    to_json(&FitRow::new(&fit, kbar).map_err(value_error)?)
}

/// The rule alone in one of its forms (`M̂1` free or in-plane, with or
/// without `K2`), as the tuple `(k1, k2, n1, m1)`.
#[pyfunction]
fn fit_rule(
    probes: Probes,
    m1_in_plane: bool,
    with_k2: bool,
    options_json: &str,
) -> PyResult<RuleTuple> {
    let set = probes.set()?;
    let form = RuleForm {
        m1_in_plane,
        with_k2,
    };
    let fit = calib::fit_rule(&set, form, &options(options_json)?).map_err(value_error)?;
    Ok(rule_tuple(&fit.rule))
}

/// Every model of the comparison (the double-mechanism rule, coaxial
/// plasticity, Tsutsumi–Hashiguchi, double shearing) on the same probes, as
/// the JSON of the rows of `baselines.json`.
#[pyfunction]
fn compare_models(probes: Probes, kbar: f64, options_json: &str) -> PyResult<String> {
    let set = probes.set()?;
    let rows = baselines::compare(&set, kbar, &options(options_json)?).map_err(value_error)?;
    to_json(&rows)
}

/// The default fit options, as JSON.
#[pyfunction]
fn default_fit_options() -> PyResult<String> {
    to_json(&FitOptions::default())
}

/// The plastic strain of the 3D rule (the JSON of `plasticity::SpaceRule`,
/// as the `rule` of a 3D run's `fits.json` row) for a stress increment, both
/// on the principal frame `(d, s, w, q23, q13, q12)`.
#[pyfunction]
fn space_plastic_strain(rule_json: &str, dsigma: [f64; 6]) -> PyResult<[f64; 6]> {
    let rule: plasticity::SpaceRule = serde_json::from_str(rule_json).map_err(value_error)?;
    Ok(rule.on_frame(&dsigma))
}

/// The strain-driven update of the 3D rule with the elastic compliance
/// `elastic` (rows, on the frame): `(dsigma, tangent rows, loading)`.
#[pyfunction]
fn space_stress_increment(
    rule_json: &str,
    elastic: [[f64; 6]; 6],
    deps: [f64; 6],
) -> PyResult<SpaceUpdateTuple> {
    let rule: plasticity::SpaceRule = serde_json::from_str(rule_json).map_err(value_error)?;
    let m = plasticity::SpaceMaterial { elastic, rule };
    let u = m.stress_increment(&deps).map_err(value_error)?;
    Ok((u.dsigma, u.tangent, u.loading))
}

/// The native module of the Python package `noncoax`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(stress_basis, m)?)?;
    m.add_function(wrap_pyfunction!(components, m)?)?;
    m.add_function(wrap_pyfunction!(from_components, m)?)?;
    m.add_function(wrap_pyfunction!(split, m)?)?;
    m.add_function(wrap_pyfunction!(rule_new, m)?)?;
    m.add_function(wrap_pyfunction!(plastic_strain, m)?)?;
    m.add_function(wrap_pyfunction!(material_check, m)?)?;
    m.add_function(wrap_pyfunction!(strain, m)?)?;
    m.add_function(wrap_pyfunction!(stress_increment, m)?)?;
    m.add_function(wrap_pyfunction!(integrate, m)?)?;
    m.add_function(wrap_pyfunction!(rotation_path, m)?)?;
    m.add_function(wrap_pyfunction!(fit_state, m)?)?;
    m.add_function(wrap_pyfunction!(fit_rule, m)?)?;
    m.add_function(wrap_pyfunction!(compare_models, m)?)?;
    m.add_function(wrap_pyfunction!(default_fit_options, m)?)?;
    m.add_function(wrap_pyfunction!(space_plastic_strain, m)?)?;
    m.add_function(wrap_pyfunction!(space_stress_increment, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
