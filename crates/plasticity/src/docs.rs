//! # Modelling choices
//!
//! This module holds no code: it records the choices this crate makes where
//! the study's definitions (noncoax `docs/conventions.md`) and the source
//! paper leave a detail open, and why.
//!
//! ## Forms of a tensor
//!
//! A [`Sym2`](crate::Sym2) stores *tensor* components `xx, yy, xy` (shear not
//! scaled). A [`Mandel`](crate::Mandel) vector is `[A11, A22, √2·A12]`, in
//! which norms and dot products are the tensor norm and the double
//! contraction. [`Components`](crate::Components) are the coordinates
//! `(A_d, A_s, A_q)` in the orthonormal frame `(d̂, ŝ, q̂)` of a stress, and a
//! [`Compliance`](crate::Compliance) is a 3×3 matrix on Mandel vectors
//! ([`Compliance::in_frame`](crate::Compliance::in_frame) for its frame
//! entries). Every accessor says which form it speaks.
//!
//! ## Isotropic and near-isotropic stresses
//!
//! At an isotropic stress the deviatoric direction `ŝ` (hence `q̂`) does not
//! exist. [`StressBasis::of`](crate::StressBasis::of) refuses a stress whose
//! ratio `|s|/|σ|` (≈ `q/p` in compression) is at or below
//! [`ISOTROPY_THRESHOLD`](crate::ISOTROPY_THRESHOLD) `= 1e-9` with
//! [`BasisError::Isotropic`](crate::BasisError::Isotropic); above it the
//! deviator, computed from differences of components, fixes `ŝ` to about
//! `ε_mach/(q/p)` rad, and the frame is orthonormal to rounding whatever the
//! ratio. Nothing returns NaN for an isotropic stress. A caller who knows
//! which deviatoric direction it means (the previous loading, the fabric)
//! builds the frame with
//! [`StressBasis::with_reference`](crate::StressBasis::with_reference) or
//! [`StressBasis::of_or_reference`](crate::StressBasis::of_or_reference) and
//! evaluates a rule in it with
//! [`NonCoaxialRule::plastic_strain_in`](crate::NonCoaxialRule::plastic_strain_in).
//!
//! Directions are scale-invariant: a stress multiplied by any positive
//! factor (tested from `1e-12` to `1e12`) has the same frame, and the rules
//! are positively homogeneous of degree one in the stress increment.
//!
//! ## The compliance of a piecewise-linear rule
//!
//! A rule with Macaulay brackets is linear inside each cone of
//! stress-increment space where the set of active mechanisms (those with
//! `M̂_i:dσ > 0`) is fixed. [`FlowRule::compliance`](crate::FlowRule::compliance)
//! for a loading direction `û` is the constant `C` of the cone containing
//! `û`: `C = Σ_active K_i·N̂_i⊗M̂_i`, so that `dε_p = C:dσ` for every
//! `dσ = λ·û`, `λ > 0`, and `C` is the derivative of `dε_p` with respect to
//! `dσ` wherever `û` is not on a cone boundary. On a boundary
//! (`M̂_i:û = 0`) the mechanism is counted inactive; either choice gives the
//! same `dε_p` along `û`. A zero direction has no cone and is an error.
//!
//! ## Increments with `dσ_q < 0` (mirror symmetry)
//!
//! Probes cover only `dσ_q ≥ 0`, and the rule's parameters are fitted there.
//! A coaxial state (`σxy = 0`) is symmetric under the reflection `x → −x`,
//! which keeps `d̂` and `ŝ` and flips `q̂`: a reflected increment has
//! components `(dσ_d, dσ_s, −dσ_q)` and must produce the reflected strain
//! `(dε_d, dε_s, −dε_q)`. So the in-plane plastic strain is even in `dσ_q`
//! and the out-of-plane strain is odd. [`NonCoaxialRule`](crate::NonCoaxialRule)
//! evaluates
//!
//! `dε_p = K1·N̂1·<m1_d·dσ_d + m1_s·dσ_s + m1_q·|dσ_q|> + K2·dσ_q·q̂`,
//!
//! the fitted rule on `dσ_q ≥ 0` and its mirror image on `dσ_q < 0`
//! (equivalently: `M̂1` of the branch [`QBranch::Negative`](crate::QBranch)
//! has its `q̂` component negated, see
//! [`NonCoaxialRule::m1_on`](crate::NonCoaxialRule::m1_on)).
//!
//! The same choice follows at *every* state, not only coaxial ones, from
//! objectivity under reflections. `q̂ = ŝ × d̂` is built with a cross product,
//! so it is a pseudo-direction: for a reflection `R`,
//! `q̂(RσRᵀ) = −R·q̂(σ)·Rᵀ`. The rule, with parameters stated in the frame of
//! the stress, gives `dε_p(RσRᵀ, R·dσ·Rᵀ) = R·dε_p(σ, dσ)·Rᵀ` exactly when the
//! in-plane part is even and the out-of-plane part odd in `dσ_q`. Reading the
//! fitted `m1_q·dσ_q` on both halves instead would describe a chiral
//! material, one that tells clockwise from counter-clockwise rotation of the
//! principal axes, which a cohesionless assembly of discs loaded
//! symmetrically has no means to do. Both properties are tested
//! (`tests/flow_rule.rs`: the frame-level mirror and the physical
//! reflection).
//!
//! The rule stays continuous across `dσ_q = 0`. When `m1_q ≠ 0` and
//! mechanism 1 is active, `|dσ_q|` puts a kink there: the compliance jumps,
//! and an increment with `dσ_q = 0` (or `−0`) takes the compliance of the
//! probed half [`QBranch::NonNegative`](crate::QBranch).
//!
//! ## Parameters
//!
//! Moduli `K` must be finite and `≥ 0` (a negative `K` would make the
//! mechanism produce energy); direction parameters must be finite and
//! non-zero and are normalised. `N̂1` must be in-plane: a non-zero `q̂`
//! component is refused rather than silently dropped, since it means the
//! parameters came from somewhere other than the in-plane fit of the calibration. With
//! the `serde` feature the rules are stored as their parameters and
//! validated again on loading, so a file cannot hold an invalid rule (unknown
//! keys are refused too). A saved rule loads bit for bit when the format's
//! parser rounds floats correctly (serde_json: its `float_roundtrip`
//! feature); otherwise a value may come back one ulp away, still valid.
//!
//! ## Driving the rule by strain
//!
//! A finite-element or material-point code prescribes strain increments.
//! [`ElastoPlastic`](crate::ElastoPlastic) adds an elastic compliance to the
//! rule and inverts the sum zone by zone
//! ([`ElastoPlastic::stress_increment`](crate::ElastoPlastic::stress_increment)):
//! the four zones are mechanism 1 loading or not on either half `dσ_q ≥ 0`,
//! `dσ_q < 0`, each with a constant compliance. The inversion is refused,
//! never guessed, where no zone or several distinct zones are consistent; a
//! solution on a boundary between zones is attributed as the rule attributes
//! a stress increment there (mechanism inactive on its plane, `dσ_q = 0` on
//! the probed half), and its tangent is that zone's.
//!
//! The elastic compliance is either fixed in `x, y` components or stated in
//! the frame of the stress and turned with it
//! ([`ElasticCompliance`](crate::ElasticCompliance)). The study's
//! comparisons along a rotation of the principal axes use the second: along
//! that path the contact network turns behind the stress, and with it the
//! elastic anisotropy; the rotation tables record the fabric's axis, so the
//! lag can be read against this choice.
