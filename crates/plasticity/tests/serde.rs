//! Fitted parameters saved and loaded through serde (run with
//! `--features serde` or `--all-features`).
#![cfg(feature = "serde")]

use plasticity::{
    Compliance, Components, FlowError, Mechanism, MechanismKind, MultiMechanism, NonCoaxialRule,
    StressBasis, Sym2,
};

fn calibrated() -> NonCoaxialRule {
    NonCoaxialRule::new(
        12.5,
        3.25,
        Components::new(0.31, 0.95, 0.0),
        Components::new(-0.12, 0.83, 0.54),
    )
    .unwrap()
}

#[test]
fn noncoaxial_rule_round_trips_bit_for_bit() {
    let rule = calibrated();
    let json = serde_json::to_string_pretty(&rule).unwrap();
    let back: NonCoaxialRule = serde_json::from_str(&json).unwrap();
    assert_eq!(back, rule);
    // Twice: normalisation on loading leaves stored unit vectors as they are.
    let again: NonCoaxialRule =
        serde_json::from_str(&serde_json::to_string(&back).unwrap()).unwrap();
    assert_eq!(again, rule);
    for key in ["\"k1\"", "\"k2\"", "\"n1\"", "\"m1\""] {
        assert!(json.contains(key), "{key} missing from {json}");
    }
}

#[test]
fn invalid_or_misspelt_parameters_are_refused_on_loading() {
    let bad = r#"{"k1": -1.0, "k2": 0.5, "n1": {"d": 0, "s": 1, "q": 0}, "m1": {"d": 0, "s": 1, "q": 0}}"#;
    let err = serde_json::from_str::<NonCoaxialRule>(bad).unwrap_err();
    assert!(err.to_string().contains("k1"), "{err}");
    let out_of_plane = r#"{"k1": 1.0, "k2": 0.5, "n1": {"d": 0, "s": 1, "q": 0.1}, "m1": {"d": 0, "s": 1, "q": 0}}"#;
    assert!(serde_json::from_str::<NonCoaxialRule>(out_of_plane).is_err());
    let typo =
        r#"{"k1": 1.0, "K2": 0.5, "n1": {"d": 0, "s": 1, "q": 0}, "m1": {"d": 0, "s": 1, "q": 0}}"#;
    let err = serde_json::from_str::<NonCoaxialRule>(typo).unwrap_err();
    assert!(err.to_string().contains("K2"), "{err}");
    // The error type itself is what the constructor reports.
    assert_eq!(
        NonCoaxialRule::new(
            -1.0,
            0.5,
            Components::new(0.0, 1.0, 0.0),
            Components::new(0.0, 1.0, 0.0)
        ),
        Err(FlowError::NegativeModulus {
            name: "k1",
            value: -1.0
        })
    );
}

#[test]
fn multi_mechanism_and_tensors_round_trip() {
    let basis = StressBasis::of(&Sym2::new(-0.7, -1.3, 0.2)).unwrap();
    let multi = calibrated()
        .multi_mechanism(&basis, plasticity::QBranch::Negative)
        .unwrap();
    let back: MultiMechanism =
        serde_json::from_str(&serde_json::to_string(&multi).unwrap()).unwrap();
    assert_eq!(back, multi);

    let m = Mechanism::new(
        2.0,
        Sym2::new(1.0, -1.0, 0.0),
        Sym2::new(0.0, 0.0, 1.0),
        MechanismKind::Linear,
    )
    .unwrap();
    let back: Mechanism = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
    assert_eq!(back, m);
    let zero_n = r#"{"k": 1.0, "n": {"xx": 0, "yy": 0, "xy": 0}, "m": {"xx": 1, "yy": 0, "xy": 0}, "kind": "Loading"}"#;
    assert!(serde_json::from_str::<Mechanism>(zero_n).is_err());

    let c = Compliance::new([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.5]]);
    let back: Compliance = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(back, c);
    let back: StressBasis = serde_json::from_str(&serde_json::to_string(&basis).unwrap()).unwrap();
    assert_eq!(back, basis);
}
