//! A downstream user's view: evaluate a calibrated non-coaxial rule along a
//! stress path whose principal axes rotate at constant `p` and `q`.
//!
//! Run with `cargo run -p plasticity --example rotating_axes`.
//!
//! Stresses are in units of the stiffness scale `k̄` (σ/k̄) and compliances
//! as `K·k̄`, as in the study (noncoax `docs/conventions.md`). The parameters are illustrative
//! values of the size the calibration produces, not fitted ones; load
//! fitted ones with serde (feature `serde`) instead.
//!
//! A rotation of the principal axes at constant `p, q` is a purely
//! out-of-plane stress increment (`dσ ∥ q̂`). A coaxial theory predicts no
//! plastic strain for it; this rule predicts `K2·dσ_q` out of plane plus,
//! through the coupling `m1_q`, in-plane strain `K1·N̂1·m1_q·|dσ_q|`. The
//! principal axes of `dε_p` then lag or lead those of `σ` by the
//! non-coaxiality angle printed below, and reversing the rotation mirrors
//! the response (the rule for `dσ_q < 0`).
//!
//! Angles: `α = ½·atan2(2A_xy, A_yy − A_xx)` is measured clockwise, and
//! `ψ = α_dεp − α_σ` (modulo 180°). In a counter-clockwise rotation `ψ < 0`:
//! the axes of `dε_p` lie between those of `σ` and of `dσ`, ahead of the
//! stress axes.

use plasticity::{
    Components, FlowError, FlowRule, NonCoaxialRule, StressBasis, Sym2, axis_angle_between,
};

fn main() -> Result<(), FlowError> {
    // K1·k̄, K2·k̄; N̂1 (dilatant shearing), M̂1 with a q̂ component (coupling),
    // all in the (d̂, ŝ, q̂) frame of the current stress.
    let rule = NonCoaxialRule::new(
        10.0,
        2.0,
        Components::new(0.30, 0.95, 0.0),
        Components::new(-0.20, 0.85, 0.49),
    )?;
    println!(
        "rule: K1 = {:.3}, K2 = {:.3}, N1 = ({:.3}, {:.3}, {:.3}), M1 = ({:.3}, {:.3}, {:.3})",
        rule.k1(),
        rule.k2(),
        rule.n1().d,
        rule.n1().s,
        rule.n1().q,
        rule.m1().d,
        rule.m1().s,
        rule.m1().q
    );

    let p = 5e-3; // p/k̄
    let q = 0.3 * p; // η = 0.3
    let steps = 18;
    let dtheta = 90f64.to_radians() / steps as f64;

    for (label, sense) in [
        ("counter-clockwise rotation (dσ_q > 0)", 1.0),
        ("clockwise rotation (dσ_q < 0)", -1.0),
    ] {
        println!(
            "\n{label}, p = {p:e}, q = {q:e}, Δθ = {:.1}°",
            dtheta.to_degrees()
        );
        println!(
            "{:>6} {:>11} {:>11} {:>11} | {:>11} {:>11} {:>11} | {:>7} {:>7} {:>7} {:>7}",
            "θ°",
            "dσ_d",
            "dσ_s",
            "dσ_q",
            "dεp_d",
            "dεp_s",
            "dεp_q",
            "α_σ°",
            "α_dσ°",
            "α_dεp°",
            "ψ°"
        );
        let mut total = Sym2::ZERO;
        for i in 0..steps {
            let theta = sense * i as f64 * dtheta + 0.0;
            let sigma = Sym2::from_p_q_axis(p, q, theta);
            let dsigma = Sym2::from_p_q_axis(p, q, theta + sense * dtheta) - sigma;
            let de = rule.plastic_strain(&sigma, &dsigma)?;
            // The compliance of the loading direction reproduces the increment.
            let c = rule.compliance(&sigma, &dsigma)?;
            debug_assert!((c.apply(&dsigma) - de).norm() <= 1e-12 * de.norm().max(1e-300));
            total += de;

            let basis = StressBasis::of(&sigma)?;
            let (ds, e) = (basis.components(&dsigma), basis.components(&de));
            // ψ: the angle from the principal axes of σ to those of dε_p.
            let psi = axis_angle_between(&de, &sigma).map_or(f64::NAN, f64::to_degrees);
            println!(
                "{:>6.1} {:>11.3e} {:>11.3e} {:>11.3e} | {:>11.3e} {:>11.3e} {:>11.3e} | {:>7.2} {:>7.2} {:>7.2} {:>7.2}",
                theta.to_degrees(),
                ds.d,
                ds.s,
                ds.q,
                e.d,
                e.s,
                e.q,
                sigma.alpha().to_degrees(),
                dsigma.alpha().to_degrees(),
                de.alpha().to_degrees(),
                psi
            );
        }
        println!(
            "accumulated plastic strain over 90°: εxx = {:.4e}, εyy = {:.4e}, εxy = {:.4e}, volumetric = {:.4e}",
            total.xx,
            total.yy,
            total.xy,
            total.trace()
        );
    }
    Ok(())
}
