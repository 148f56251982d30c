//! # plasticity-c
//!
//! One job: the material model of `plasticity` (an elastic compliance and
//! the calibrated rule `dε_p = K1·N̂1·<M̂1:dσ> + K2·dσ_q`) behind a C ABI,
//! for finite-element and material-point codes in C, C++ or Fortran. A
//! code creates a model once ([`ncx_model_new`]), then at each integration
//! point and iteration asks for the stress increment of a strain increment
//! and the consistent tangent ([`ncx_stress_increment`]), or the strain of
//! a stress increment ([`ncx_strain`]). The rule of a 3D state is
//! [`NcxSpaceRule`], evaluated by [`ncx_space_plastic_strain`] and driven
//! by strain by [`ncx_space_stress_increment`]. The header,
//! `include/noncoax_plasticity.h`, is generated from this file by cbindgen.
//!
//! Conventions (those of the workspace): tension and extension positive;
//! tensors as their components `xx, yy, xy` (shear not doubled: an
//! engineering shear strain `γ` is `2·xy`); 3×3 matrices row-major in Mandel
//! components `[A11, A22, √2·A12]`, so `dσ = D·dε` holds for Mandel
//! vectors; the rule's directions `N̂1`, `M̂1` as `[d, s, q]` components on
//! the frame `(d̂, ŝ, q̂)` of the current stress.
//!
//! Every function returns an [`NcxStatus`]; on failure the outputs are left
//! as they were and [`ncx_last_error`] gives the message of the failure on
//! the calling thread. Nothing panics across the boundary.

// The C boundary is raw pointers by nature; every dereference is checked
// for null first, and `unsafe` stays in this file.
#![allow(unsafe_code)]

use std::cell::RefCell;
use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

use plasticity::{
    Compliance, Components, ElasticCompliance, ElastoPlastic, FlowError, MaterialError,
    NonCoaxialRule, QBranch, Sym2,
};

/// The outcome of a call.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NcxStatus {
    /// Success: the outputs are written.
    NcxOk = 0,
    /// A required pointer was null.
    NcxNullPointer = 1,
    /// The rule or the elastic compliance was refused (a negative or
    /// non-finite modulus, a zero or out-of-plane `N̂1`, a compliance that is
    /// not positive definite).
    NcxInvalidModel = 2,
    /// The stress has no frame (isotropic), or an argument is not finite.
    NcxNoFrame = 3,
    /// No stress increment gives the strain increment (a rule too strongly
    /// non-associated to be driven by strain).
    NcxNoSolution = 4,
    /// Several stress increments give it.
    NcxSeveralSolutions = 5,
    /// A zone's compliance is singular.
    NcxSingular = 6,
    /// An internal error (a bug): the message says what.
    NcxInternal = 7,
}

/// A symmetric 2×2 tensor by its components (shear not doubled).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NcxTensor {
    /// `A11`.
    pub xx: f64,
    /// `A22`.
    pub yy: f64,
    /// `A12 = A21`.
    pub xy: f64,
}

/// The calibrated rule: moduli (strain per unit stress, `≥ 0`) and
/// directions as `[d, s, q]` (normalised on creation; `n1[2]` must be 0).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NcxRule {
    /// `K1`, the modulus of the in-plane loading mechanism.
    pub k1: f64,
    /// `K2`, the modulus of the non-coaxial mechanism.
    pub k2: f64,
    /// `N̂1`, the flow direction of mechanism 1.
    pub n1: [f64; 3],
    /// `M̂1`, its loading direction.
    pub m1: [f64; 3],
}

/// The result of a strain-driven update.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NcxUpdate {
    /// The stress increment.
    pub dsigma: NcxTensor,
    /// The consistent tangent `D` of its zone, row-major, Mandel:
    /// `dσ = D·dε` for every strain increment whose answer lies in that zone.
    pub tangent: [f64; 9],
    /// 1 where mechanism 1 is loading in that zone.
    pub loading: i32,
    /// 1 where `dσ_q ≥ 0` in that zone.
    pub dsigma_q_nonnegative: i32,
    /// 1 where the answer lies on a boundary between zones (the tangent is
    /// then that of the first zone: unloading before loading, `dσ_q ≥ 0`
    /// before `dσ_q < 0`).
    pub on_boundary: i32,
}

/// A material model: created by [`ncx_model_new`], freed by
/// [`ncx_model_free`]. Immutable once made, so one model may be used from
/// many threads at once.
pub struct NcxModel {
    model: ElastoPlastic,
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn fail(status: NcxStatus, message: impl std::fmt::Display) -> NcxStatus {
    let text = message.to_string().replace('\0', " ");
    LAST_ERROR.with(|e| *e.borrow_mut() = CString::new(text).unwrap_or_default());
    status
}

fn status_of(e: &MaterialError) -> NcxStatus {
    match e {
        MaterialError::Flow(FlowError::Basis(_))
        | MaterialError::Flow(FlowError::NonFiniteArgument { .. }) => NcxStatus::NcxNoFrame,
        MaterialError::Flow(_)
        | MaterialError::NonFiniteElastic
        | MaterialError::ElasticNotPositive { .. } => NcxStatus::NcxInvalidModel,
        MaterialError::NoConsistentZone { .. } => NcxStatus::NcxNoSolution,
        MaterialError::SeveralConsistentZones { .. } => NcxStatus::NcxSeveralSolutions,
        MaterialError::SingularZone { .. } => NcxStatus::NcxSingular,
        _ => NcxStatus::NcxInternal,
    }
}

/// Runs `f`, turning a panic into [`NcxStatus::NcxInternal`].
fn guarded(f: impl FnOnce() -> NcxStatus) -> NcxStatus {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|_| {
        fail(
            NcxStatus::NcxInternal,
            "internal error: a panic was caught at the C boundary",
        )
    })
}

fn sym(t: &NcxTensor) -> Sym2 {
    Sym2::new(t.xx, t.yy, t.xy)
}

fn tensor(s: &Sym2) -> NcxTensor {
    NcxTensor {
        xx: s.xx,
        yy: s.yy,
        xy: s.xy,
    }
}

fn rows(m: &[f64]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[3 * i + j]))
}

fn flat(m: [[f64; 3]; 3]) -> [f64; 9] {
    std::array::from_fn(|k| m[k / 3][k % 3])
}

fn null(name: &str) -> NcxStatus {
    fail(
        NcxStatus::NcxNullPointer,
        format!("{name} is a null pointer"),
    )
}

/// Creates a material model from the rule `rule` and the elastic compliance
/// `compliance` (9 entries, row-major, Mandel). With `measured_at` not null,
/// the compliance is taken as measured at that stress and turns with the
/// stress, like the rule's directions; with it null, it is fixed in `x, y`.
/// On success `*out` holds the model, to be freed with [`ncx_model_free`].
///
/// # Safety
///
/// Each pointer must be null or valid: `compliance` for 9 doubles, `out`
/// for writing a pointer. `rule`, `compliance` and `out` are required,
/// `measured_at` optional.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ncx_model_new(
    rule: *const NcxRule,
    compliance: *const f64,
    measured_at: *const NcxTensor,
    out: *mut *mut NcxModel,
) -> NcxStatus {
    guarded(|| {
        // SAFETY: each pointer is valid or null (the caller's contract),
        // and null is checked before use.
        let Some(r) = (unsafe { rule.as_ref() }) else {
            return null("rule");
        };
        if compliance.is_null() || out.is_null() {
            return null(if compliance.is_null() {
                "compliance"
            } else {
                "out"
            });
        }
        // SAFETY: not null, and 9 doubles (the caller's contract).
        let entries: &[f64] = unsafe { std::slice::from_raw_parts(compliance, 9) };
        let c = Compliance::new(rows(entries));
        let made = NonCoaxialRule::new(
            r.k1,
            r.k2,
            Components::new(r.n1[0], r.n1[1], r.n1[2]),
            Components::new(r.m1[0], r.m1[1], r.m1[2]),
        )
        .map_err(MaterialError::from)
        .and_then(|rule| {
            // SAFETY: as above.
            let elastic = match unsafe { measured_at.as_ref() } {
                Some(at) => ElasticCompliance::in_stress_frame_of(&c, &sym(at))?,
                None => ElasticCompliance::Fixed(c),
            };
            ElastoPlastic::new(elastic, rule)
        });
        match made {
            Ok(model) => {
                // SAFETY: `out` is not null and valid (the caller's contract).
                unsafe { *out = Box::into_raw(Box::new(NcxModel { model })) };
                NcxStatus::NcxOk
            }
            // A refused rule or compliance; a `measured_at` without a frame.
            Err(e) => fail(status_of(&e), e),
        }
    })
}

/// Frees a model made by [`ncx_model_new`] (null: nothing).
///
/// # Safety
///
/// `model` must be null or a pointer from [`ncx_model_new`] not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ncx_model_free(model: *mut NcxModel) {
    if !model.is_null() {
        // SAFETY: a pointer from `Box::into_raw`, freed once (the caller's
        // contract).
        drop(unsafe { Box::from_raw(model) });
    }
}

/// The strain-driven update at the stress `sigma`: the stress increment
/// that gives the strain increment `deps`, its zone and the consistent
/// tangent, into `*out`.
///
/// # Safety
///
/// Each pointer must be null or valid; all are required.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ncx_stress_increment(
    model: *const NcxModel,
    sigma: *const NcxTensor,
    deps: *const NcxTensor,
    out: *mut NcxUpdate,
) -> NcxStatus {
    guarded(|| {
        // SAFETY: valid or null, null checked.
        let (Some(m), Some(s), Some(d)) =
            (unsafe { (model.as_ref(), sigma.as_ref(), deps.as_ref()) })
        else {
            return null(first_null(&[
                ("model", model.is_null()),
                ("sigma", sigma.is_null()),
                ("deps", deps.is_null()),
            ]));
        };
        if out.is_null() {
            return null("out");
        }
        match m.model.stress_increment(&sym(s), &sym(d)) {
            Ok(u) => {
                let update = NcxUpdate {
                    dsigma: tensor(&u.dsigma),
                    tangent: flat(u.tangent.rows()),
                    loading: i32::from(u.zone.loading),
                    dsigma_q_nonnegative: i32::from(u.zone.branch == QBranch::NonNegative),
                    on_boundary: i32::from(u.on_boundary()),
                };
                // SAFETY: not null, valid.
                unsafe { *out = update };
                NcxStatus::NcxOk
            }
            Err(e) => fail(status_of(&e), e),
        }
    })
}

/// The stress-driven response at the stress `sigma`: the elastic and the
/// plastic strain increments of the stress increment `dsigma`.
///
/// # Safety
///
/// Each pointer must be null or valid; all are required.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ncx_strain(
    model: *const NcxModel,
    sigma: *const NcxTensor,
    dsigma: *const NcxTensor,
    elastic: *mut NcxTensor,
    plastic: *mut NcxTensor,
) -> NcxStatus {
    guarded(|| {
        // SAFETY: valid or null, null checked.
        let (Some(m), Some(s), Some(d)) =
            (unsafe { (model.as_ref(), sigma.as_ref(), dsigma.as_ref()) })
        else {
            return null(first_null(&[
                ("model", model.is_null()),
                ("sigma", sigma.is_null()),
                ("dsigma", dsigma.is_null()),
            ]));
        };
        if elastic.is_null() || plastic.is_null() {
            return null(if elastic.is_null() {
                "elastic"
            } else {
                "plastic"
            });
        }
        match m.model.strain(&sym(s), &sym(d)) {
            Ok(e) => {
                // SAFETY: not null, valid.
                unsafe {
                    *elastic = tensor(&e.elastic);
                    *plastic = tensor(&e.plastic);
                }
                NcxStatus::NcxOk
            }
            Err(e) => {
                let e = MaterialError::from(e);
                fail(status_of(&e), e)
            }
        }
    })
}

/// The rule of a 3D state on its principal frame `(d, s, w, q23, q13,
/// q12)` (Mandel components on the frame's unit tensors):
/// `dε_p = Σᵢ kᵢ·(nᵢ + tᵢ)·<mᵢ:dσ̃> + kq·dσ_q`, `dσ̃` the increment with
/// its shears by magnitude; the `rule` of a row of a 3D run's `fits.json`,
/// moduli in the units the caller's stresses are in.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NcxSpaceRule {
    /// Coaxial mechanisms, 0 to 2 (the entries past it are ignored).
    pub mechanisms: u32,
    /// Each mechanism's modulus `k ≥ 0`.
    pub k: [f64; 2],
    /// Each mechanism's flow direction `n` on `(d, s, w)`.
    pub n: [[f64; 3]; 2],
    /// Each mechanism's loading direction `m` on `(d, s, w, |q23|, |q13|,
    /// |q12|)`.
    pub m: [[f64; 6]; 2],
    /// The shears `t` that come with each mechanism's flow.
    pub t: [[f64; 3]; 2],
    /// The non-coaxial moduli, row `j` the plastic shear of plane `j`.
    pub kq: [[f64; 3]; 3],
}

fn space_rule(r: &NcxSpaceRule) -> Result<plasticity::SpaceRule, String> {
    if r.mechanisms > 2 {
        return Err(format!(
            "a 3D rule has 0 to 2 mechanisms, got {}",
            r.mechanisms
        ));
    }
    let all =
        r.k.iter()
            .chain(r.n.iter().flatten())
            .chain(r.m.iter().flatten());
    if !all
        .chain(r.t.iter().flatten())
        .chain(r.kq.iter().flatten())
        .all(|v| v.is_finite())
    {
        return Err("a 3D rule with a non-finite entry".to_owned());
    }
    Ok(plasticity::SpaceRule {
        mechanisms: (0..r.mechanisms as usize)
            .map(|i| plasticity::SpaceMechanism {
                k: r.k[i],
                n: r.n[i],
                m: r.m[i],
                t: r.t[i],
            })
            .collect(),
        kq: r.kq,
    })
}

/// The plastic strain increment `plastic` of the 3D rule for the frame
/// stress increment `dsigma` (six numbers each).
///
/// # Safety
///
/// Each pointer must be null or valid; all are required.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ncx_space_plastic_strain(
    rule: *const NcxSpaceRule,
    dsigma: *const [f64; 6],
    plastic: *mut [f64; 6],
) -> NcxStatus {
    guarded(|| {
        // SAFETY: valid or null, null checked.
        let (Some(r), Some(d)) = (unsafe { (rule.as_ref(), dsigma.as_ref()) }) else {
            return null(first_null(&[
                ("rule", rule.is_null()),
                ("dsigma", dsigma.is_null()),
            ]));
        };
        if plastic.is_null() {
            return null("plastic");
        }
        if !d.iter().all(|v| v.is_finite()) {
            return fail(NcxStatus::NcxNoFrame, "dsigma has a non-finite entry");
        }
        match space_rule(r) {
            Ok(rule) => {
                // SAFETY: not null, valid.
                unsafe { *plastic = rule.on_frame(d) };
                NcxStatus::NcxOk
            }
            Err(e) => fail(NcxStatus::NcxInvalidModel, e),
        }
    })
}

/// The strain-driven update of the 3D rule with the elastic compliance
/// `elastic` (6×6, row-major, on the frame): the stress increment `dsigma`
/// of the frame strain increment `deps` and its zone's consistent tangent
/// `tangent` (6×6, row-major).
///
/// # Safety
///
/// Each pointer must be null or valid; all are required.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ncx_space_stress_increment(
    rule: *const NcxSpaceRule,
    elastic: *const [[f64; 6]; 6],
    deps: *const [f64; 6],
    dsigma: *mut [f64; 6],
    tangent: *mut [[f64; 6]; 6],
) -> NcxStatus {
    guarded(|| {
        // SAFETY: valid or null, null checked.
        let (Some(r), Some(c), Some(e)) =
            (unsafe { (rule.as_ref(), elastic.as_ref(), deps.as_ref()) })
        else {
            return null(first_null(&[
                ("rule", rule.is_null()),
                ("elastic", elastic.is_null()),
                ("deps", deps.is_null()),
            ]));
        };
        if dsigma.is_null() || tangent.is_null() {
            return null(if dsigma.is_null() {
                "dsigma"
            } else {
                "tangent"
            });
        }
        let rule = match space_rule(r) {
            Ok(rule) => rule,
            Err(e) => return fail(NcxStatus::NcxInvalidModel, e),
        };
        let m = plasticity::SpaceMaterial { elastic: *c, rule };
        match m.stress_increment(e) {
            Ok(u) => {
                // SAFETY: not null, valid.
                unsafe {
                    *dsigma = u.dsigma;
                    *tangent = u.tangent;
                }
                NcxStatus::NcxOk
            }
            Err(err) => {
                let status = match err {
                    plasticity::SpaceMaterialError::NonFinite(_) => NcxStatus::NcxNoFrame,
                    plasticity::SpaceMaterialError::NoConsistentZone { .. } => {
                        NcxStatus::NcxNoSolution
                    }
                    plasticity::SpaceMaterialError::Ambiguous { .. } => {
                        NcxStatus::NcxSeveralSolutions
                    }
                };
                fail(status, err)
            }
        }
    })
}

fn first_null(ptrs: &[(&'static str, bool)]) -> &'static str {
    ptrs.iter().find(|p| p.1).map_or("an argument", |p| p.0)
}

/// The message of the last failed call on this thread (empty if none
/// failed), valid until the next call on this thread.
#[unsafe(no_mangle)]
pub extern "C" fn ncx_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

#[cfg(test)]
mod space_tests {
    //! The 3D rule through the C boundary: the plastic strain of a stress
    //! increment, and that stress increment driven back by its total
    //! strain.
    use super::*;

    fn rule() -> NcxSpaceRule {
        NcxSpaceRule {
            mechanisms: 1,
            k: [2.0, 0.0],
            n: [[0.0, 1.0, 0.0], [0.0; 3]],
            m: [[0.0, 0.6, 0.0, 0.8, 0.0, 0.0], [0.0; 6]],
            t: [[0.0; 3]; 2],
            kq: [[0.5, 0.0, 0.0], [0.0, 0.4, 0.0], [0.0, 0.0, 0.3]],
        }
    }

    #[test]
    fn the_3d_rule_by_hand_and_driven_back_by_strain() {
        let r = rule();
        let mut out = [0.0; 6];
        let ds = [0.0, 0.0, 0.0, -0.01, 0.0, 0.0];
        // SAFETY: valid pointers.
        let st = unsafe { ncx_space_plastic_strain(&r, &ds, &mut out) };
        assert_eq!(st, NcxStatus::NcxOk);
        let want = [0.0, 0.016, 0.0, -0.005, 0.0, 0.0];
        for k in 0..6 {
            assert!((out[k] - want[k]).abs() < 1e-15, "{out:?}");
        }
        let mut elastic = [[0.0; 6]; 6];
        for (k, row) in elastic.iter_mut().enumerate() {
            row[k] = if k == 0 { 1.0 } else { 2.0 };
        }
        let ds = [0.001, 0.01, -0.002, 0.003, -0.001, 0.002];
        // SAFETY: valid pointers.
        unsafe { ncx_space_plastic_strain(&r, &ds, &mut out) };
        let de: [f64; 6] = std::array::from_fn(|k| elastic[k][k] * ds[k] + out[k]);
        let (mut back, mut tangent) = ([0.0; 6], [[0.0; 6]; 6]);
        // SAFETY: valid pointers.
        let st = unsafe { ncx_space_stress_increment(&r, &elastic, &de, &mut back, &mut tangent) };
        assert_eq!(st, NcxStatus::NcxOk);
        for k in 0..6 {
            assert!((back[k] - ds[k]).abs() < 1e-14, "{back:?}");
        }
        // A null pointer and a bad rule are refused by name.
        // SAFETY: null is allowed.
        let st = unsafe { ncx_space_plastic_strain(&r, std::ptr::null(), &mut out) };
        assert_eq!(st, NcxStatus::NcxNullPointer);
        // SAFETY: the message is a valid C string.
        let msg = unsafe { std::ffi::CStr::from_ptr(ncx_last_error()) };
        assert!(msg.to_str().unwrap().contains("dsigma"));
        let bad = NcxSpaceRule {
            mechanisms: 3,
            ..rule()
        };
        // SAFETY: valid pointers.
        let st = unsafe { ncx_space_plastic_strain(&bad, &ds, &mut out) };
        assert_eq!(st, NcxStatus::NcxInvalidModel);
    }
}
