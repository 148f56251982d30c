//! A finite-element or material-point code's view: drive the calibrated
//! rule with strain increments and read back the stress increment, the zone
//! of the rule it lies in and the consistent tangent.
//!
//! Run with `cargo run -p plasticity --example strain_driven`.
//!
//! Stresses are in units of the stiffness scale `k̄` (σ/k̄), compliances as
//! `C·k̄` and `K·k̄`, as in the study. The values are illustrative, close to
//! what `noncoax study --scene quick` fits at its state η = 0.30 (its elastic
//! twins give the elastic compliance, its probes the rule).
//!
//! 1. A stress increment → its strain increment → back to the stress
//!    increment, with the zone and the tangent.
//! 2. A material point driven through 40 increments of simple shear
//!    `dε_xy` at fixed `ε_xx, ε_yy`, each update made in the frame of the
//!    current stress. The parameters stay those of one state (the rule is
//!    incremental and has no evolution law): read the path as what the rule
//!    says near that state, not as a model of large shear.
//! 3. A rule whose flow direction opposes its loading direction, with a
//!    large `K1`: strain-driven, it has no answer for some increments and
//!    two for others, and says so.

use plasticity::{
    Compliance, Components, ElasticCompliance, ElastoPlastic, MaterialError, NonCoaxialRule,
    StressBasis, Sym2,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // C_e·k̄ in Mandel components at the state (y the more compressed axis).
    let elastic = Compliance::new([
        [1.34, -0.24, 0.04],
        [-0.24, 1.12, -0.06],
        [0.04, -0.06, 1.32],
    ]);
    let sigma0 = Sym2::from_p_q_axis(5e-3, 0.3 * 5e-3, 0.0);
    // K1·k̄, K2·k̄, N̂1 and M̂1 in the (d̂, ŝ, q̂) frame of the current stress.
    let rule = NonCoaxialRule::new(
        1.19,
        0.148,
        Components::new(0.073, 0.997, 0.0),
        Components::new(0.361, 0.930, 0.069),
    )?;
    // The elastic compliance turns with the stress, like the rule.
    let model = ElastoPlastic::new(
        ElasticCompliance::in_stress_frame_of(&elastic, &sigma0)?,
        rule,
    )?;
    let basis = StressBasis::of(&sigma0)?;
    let [f_up, f_down] = model.loading_factors(&basis);
    println!(
        "loading factors 1 + K1·M̂1:D·N̂1: {f_up:.4} (dσ_q ≥ 0), {f_down:.4} (dσ_q < 0): {}",
        if f_up > 0.0 && f_down > 0.0 {
            "every strain increment has exactly one stress increment"
        } else {
            "some strain increments have none or several"
        }
    );

    println!(
        "\n1. round trip at σ/k̄ = ({:.4e}, {:.4e}, {:.4e})",
        sigma0.xx, sigma0.yy, sigma0.xy
    );
    let dsigma = Sym2::new(2e-5, -4e-5, 1.5e-5);
    let deps = model.strain(&sigma0, &dsigma)?;
    let update = model.stress_increment(&sigma0, &deps.total())?;
    println!(
        "   dσ/k̄       = ({:.6e}, {:.6e}, {:.6e})",
        dsigma.xx, dsigma.yy, dsigma.xy
    );
    println!(
        "   dε_e, dε_p = ({:.4e}, {:.4e}, {:.4e}), ({:.4e}, {:.4e}, {:.4e})",
        deps.elastic.xx,
        deps.elastic.yy,
        deps.elastic.xy,
        deps.plastic.xx,
        deps.plastic.yy,
        deps.plastic.xy
    );
    println!(
        "   back: dσ/k̄ = ({:.6e}, {:.6e}, {:.6e}) in zone ({}), error {:.1e}",
        update.dsigma.xx,
        update.dsigma.yy,
        update.dsigma.xy,
        update.zone,
        (update.dsigma - dsigma).norm() / dsigma.norm()
    );
    println!("   consistent tangent D/k̄ (Mandel components):");
    for row in update.tangent.rows() {
        println!("     [{:>9.4} {:>9.4} {:>9.4}]", row[0], row[1], row[2]);
    }

    println!("\n2. simple shear, 40 increments dε_xy = 2e-5");
    println!(
        "{:>4} {:>11} {:>11} {:>11} {:>7} {:>8}  zone",
        "step", "σxx/k̄", "σyy/k̄", "σxy/k̄", "η", "axis°"
    );
    let mut sigma = sigma0;
    let step = Sym2::new(0.0, 0.0, 2e-5);
    for i in 1..=40 {
        let u = model.stress_increment(&sigma, &step)?;
        sigma += u.dsigma;
        if i % 5 == 0 {
            println!(
                "{:>4} {:>11.4e} {:>11.4e} {:>11.4e} {:>7.4} {:>8.2}  {}",
                i,
                sigma.xx,
                sigma.yy,
                sigma.xy,
                sigma.eta().unwrap_or(f64::NAN),
                sigma.principal_angle().to_degrees(),
                u.zone
            );
        }
    }

    println!("\n3. a rule flowing against its loading direction, K1·k̄ = 20");
    let opposed = NonCoaxialRule::new(
        20.0,
        0.148,
        Components::new(0.0, -1.0, 0.0),
        Components::new(0.0, 1.0, 0.0),
    )?;
    let bad = ElastoPlastic::new(*model.elastic(), opposed)?;
    for (label, deps) in [
        ("dε along +ŝ", basis.s.tensor() * 1e-5),
        ("dε along −ŝ", basis.s.tensor() * -1e-5),
    ] {
        match bad.stress_increment(&sigma0, &deps) {
            Ok(u) => println!("   {label}: dσ in zone ({})", u.zone),
            Err(
                e @ (MaterialError::NoConsistentZone { .. }
                | MaterialError::SeveralConsistentZones { .. }),
            ) => {
                println!("   {label}: {e}")
            }
            Err(e) => return Err(e.into()),
        }
    }
    Ok(())
}
