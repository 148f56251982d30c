//! Each comparison model recovers its own generating model (its error is
//! nil on its own noise-free probes), scores worse than the right model on
//! another model's probes, and is scored by the same measure.

use baselines::{
    BaselineError, CoaxialRule, DoubleShearing, HashiguchiRule, IN_PLANE_TOLERANCE, Model,
    Predictor, RulePredictor, Score, compare, principal_sides, score,
};
use calib::synthetic::{SyntheticProbes, isotropic_compliance};
use calib::{FitError, FitOptions, ProbeSet};
use plasticity::{
    Components, FlowRule, Mechanism, MechanismKind, MultiMechanism, NonCoaxialRule, StressBasis,
    Sym2,
};

fn sigma() -> Sym2 {
    Sym2::new(-0.75, -1.25, 0.0).rotated(-0.3)
}

fn basis() -> StressBasis {
    StressBasis::of(&sigma()).unwrap()
}

fn generator() -> SyntheticProbes {
    SyntheticProbes::new(sigma(), isotropic_compliance(0.4, 1.1))
}

/// `c` scaled to unit norm, as the rules keep their directions.
fn unit(c: Components) -> Components {
    let n = c.norm();
    Components::new(c.d / n, c.s / n, c.q / n)
}

fn n1() -> Components {
    Components::new(0.35, 1.0, 0.0)
}

fn non_coaxial() -> NonCoaxialRule {
    NonCoaxialRule::new(2.5, 0.7, n1(), Components::new(-0.1, 0.9, 0.4)).unwrap()
}

fn hashiguchi() -> HashiguchiRule {
    HashiguchiRule::new(2.5, 0.7, n1(), Components::new(-0.1, 0.9, 0.0)).unwrap()
}

fn coaxial() -> CoaxialRule {
    CoaxialRule::new(2.5, n1(), Components::new(-0.1, 0.9, 0.0)).unwrap()
}

/// A rule obeying double shearing with `A = 0.35` whose mechanisms act in
/// both senses (no loading/unloading cone): no hinge rule can follow it.
fn double_shearing_data_rule() -> MultiMechanism {
    let b = basis();
    let t = |c: Components| b.tensor(&c);
    MultiMechanism::new(vec![
        Mechanism::new(
            1.5,
            t(n1()),
            t(Components::new(0.2, 1.0, 0.3)),
            MechanismKind::Linear,
        )
        .unwrap(),
        Mechanism::new(0.6, b.q.tensor(), b.q.tensor(), MechanismKind::Linear).unwrap(),
    ])
}

/// Two loading mechanisms with different in-plane flow directions: the
/// ratio of volumetric to deviatoric plastic strain varies from probe to
/// probe, so double shearing cannot hold.
fn two_mechanisms() -> MultiMechanism {
    let b = basis();
    let t = |c: Components| b.tensor(&c);
    MultiMechanism::new(vec![
        Mechanism::new(
            2.0,
            t(Components::new(0.6, 1.0, 0.0)),
            t(Components::new(0.0, 1.0, 0.2)),
            MechanismKind::Loading,
        )
        .unwrap(),
        Mechanism::new(
            2.0,
            t(Components::new(-0.6, 1.0, 0.0)),
            t(Components::new(1.0, 0.2, 0.0)),
            MechanismKind::Loading,
        )
        .unwrap(),
    ])
}

fn set_of<R: FlowRule>(rule: &R) -> ProbeSet {
    generator().generate("s", rule).unwrap()
}

fn tiny(score: &Score) -> bool {
    [score.rms_all, score.rms_in_plane, score.rms_out_of_plane]
        .iter()
        .all(|v| v.unwrap() < 1e-8)
}

#[test]
fn coaxial_rule_recovers_its_generating_model() {
    let set = set_of(&coaxial());
    let cal = CoaxialRule::calibrate(&set).unwrap();
    let got = cal.model;
    // Against the generating numbers, not the generator's accessors.
    assert!((got.k1() - 2.5).abs() < 1e-8 * 2.5);
    assert!((got.n1() - unit(n1())).norm() < 1e-8);
    assert!((got.m1() - unit(Components::new(-0.1, 0.9, 0.0))).norm() < 1e-8);
    assert_eq!(got.m1().q, 0.0);
    assert!(tiny(&score(&got, &set).unwrap()));
}

#[test]
fn hashiguchi_rule_recovers_its_generating_model() {
    let set = set_of(&hashiguchi());
    let cal = HashiguchiRule::calibrate(&set).unwrap();
    let got = cal.model;
    assert!((got.k1() - 2.5).abs() < 1e-8 * 2.5);
    assert!((got.k2() - 0.7).abs() < 1e-8 * 0.7);
    assert!((got.n1() - unit(n1())).norm() < 1e-8);
    assert!((got.m1() - unit(Components::new(-0.1, 0.9, 0.0))).norm() < 1e-8);
    assert!(tiny(&score(&got, &set).unwrap()));
}

#[test]
fn double_shearing_recovers_its_constant() {
    let set = set_of(&double_shearing_data_rule());
    let cal = DoubleShearing::calibrate(&set).unwrap();
    assert!(
        (cal.model.a() - 0.35).abs() < 1e-10,
        "A = {}",
        cal.model.a()
    );
    assert!(cal.fit.r2.unwrap() > 1.0 - 1e-12);
    assert!(tiny(&score(&cal.model, &set).unwrap()));
    // On probes of two mechanisms with different flow directions the
    // relation fails.
    let set = set_of(&two_mechanisms());
    let cal = DoubleShearing::calibrate(&set).unwrap();
    assert!(score(&cal.model, &set).unwrap().rms_all.unwrap() > 0.05);
}

#[test]
fn the_non_coaxial_rule_implies_double_shearing() {
    // N̂1 fixes dε_d/dε_s = n1_d/n1_s for every probe: A is that ratio, and
    // the relation holds exactly on the main model's probes.
    let set = set_of(&non_coaxial());
    let cal = DoubleShearing::calibrate(&set).unwrap();
    let n = non_coaxial().n1();
    assert!((cal.model.a() - n.d / n.s).abs() < 1e-10);
    assert!(tiny(&score(&cal.model, &set).unwrap()));
}

/// The rows of `compare` by model.
fn table(set: &ProbeSet) -> Vec<baselines::BaselineRow> {
    let rows = compare(set, 100.0, &FitOptions::default()).unwrap();
    let models: Vec<Model> = rows.iter().map(|r| r.model).collect();
    assert_eq!(models, Model::ALL);
    rows
}

#[test]
fn on_non_coaxial_probes_the_non_coaxial_rule_wins() {
    let rows = table(&set_of(&non_coaxial()));
    let (nc, coax, hash) = (&rows[0], &rows[1], &rows[2]);
    let out = |r: &baselines::BaselineRow| r.score.rms_out_of_plane.unwrap();
    let all = |r: &baselines::BaselineRow| r.score.rms_all.unwrap();
    assert!(all(nc) < 1e-8 && out(nc) < 1e-8 && nc.score.rms_in_plane.unwrap() < 1e-8);
    // Hashiguchi misses the coupling m1_q, the coaxial rule also K2.
    assert!(out(hash) > 0.05, "{}", out(hash));
    assert!(out(coax) > out(hash), "{} vs {}", out(coax), out(hash));
    assert!(all(coax) > all(hash) && all(hash) > 100.0 * all(nc));
    // The rows' parameters: compliances times k̄ = 100, unit directions as
    // [d, s, q]; the coaxial rule has K2 = 0 and double shearing none.
    let close =
        |got: Option<f64>, want: f64| (got.unwrap() - want).abs() < 1e-6 * want.abs().max(1.0);
    assert!(
        close(nc.k1_kbar, 250.0) && close(nc.k2_kbar, 70.0),
        "{nc:?}"
    );
    assert_eq!(coax.k2_kbar, Some(0.0));
    let near = |got: [f64; 3], want: Components| {
        let want = want.to_array();
        (0..3).all(|k| (got[k] - want[k]).abs() < 1e-8)
    };
    for r in [nc, hash] {
        assert!(near(r.n1.unwrap(), unit(n1())), "{r:?}");
    }
    let m = unit(Components::new(-0.1, 0.9, 0.4));
    assert!(near(nc.m1.unwrap(), m), "{nc:?}");
    let ds = &rows[3];
    assert_eq!(
        (ds.k1_kbar, ds.k2_kbar, ds.m1, ds.n1),
        (None, None, None, None)
    );
    assert!(nc.a.is_none() && ds.a.is_some());
}

#[test]
fn on_hashiguchi_probes_the_coaxial_rule_misses_k2() {
    let rows = table(&set_of(&hashiguchi()));
    let (nc, coax, hash) = (&rows[0], &rows[1], &rows[2]);
    assert!(hash.score.rms_all.unwrap() < 1e-8);
    assert!(coax.score.rms_out_of_plane.unwrap() > 0.1);
    // The main model contains Hashiguchi's: it finds m1_q = 0.
    assert!(nc.score.rms_all.unwrap() < 1e-8);
    assert!(nc.m1.unwrap()[2].abs() < 1e-8);
}

#[test]
fn on_double_shearing_probes_the_rules_fail() {
    let rows = table(&set_of(&double_shearing_data_rule()));
    let ds = &rows[3];
    assert!(ds.score.rms_all.unwrap() < 1e-8);
    assert!((ds.a.unwrap() - 0.35).abs() < 1e-10);
    for r in &rows[..3] {
        assert!(
            r.score.rms_all.unwrap() > 0.1,
            "{:?}: {}",
            r.model,
            r.score.rms_all.unwrap()
        );
    }
}

#[test]
fn with_noise_the_ranking_holds() {
    let mut g = generator();
    g.noise = 0.05;
    g.seed = 2;
    let rows = table(&g.generate("s", &non_coaxial()).unwrap());
    let out: Vec<f64> = rows[..3]
        .iter()
        .map(|r| r.score.rms_out_of_plane.unwrap())
        .collect();
    assert!(out[0] < out[2] && out[2] < out[1], "{out:?}");
    // The noise floor: the right model's error is the noise level.
    assert!(rows[0].score.rms_all.unwrap() < 0.1);
}

#[test]
fn principal_form_of_double_shearing_is_the_frame_form() {
    // dε1 + dε2 = √2·dε_d and (dε1 − dε2)·cos 2δ = √2·dε_s at any state.
    for (k, sig) in [
        Sym2::new(-0.8, -1.2, 0.0),
        Sym2::new(-1.2, -0.8, 0.0),
        Sym2::new(-0.7, -1.3, 0.25),
        Sym2::new(-1.0, -1.0, -0.3),
    ]
    .iter()
    .enumerate()
    {
        let b = StressBasis::of(sig).unwrap();
        for j in 0..12 {
            let t = f64::from(j) + 0.1 * k as f64;
            let de = Sym2::new(t.sin(), (1.7 * t).cos(), 0.6 * (0.9 * t).sin()) * 1e-3;
            let c = b.components(&de);
            let (sum, diff) = principal_sides(sig, &de).unwrap();
            assert!((sum - 2f64.sqrt() * c.d).abs() < 1e-15, "{sig:?} {de:?}");
            assert!((diff - 2f64.sqrt() * c.s).abs() < 1e-15, "{sig:?} {de:?}");
        }
    }
    assert_eq!(principal_sides(&Sym2::isotropic(-1.0), &Sym2::ZERO), None);
    // A stress or a strain that is not finite has no sides, either alone.
    let (sig, de) = (Sym2::new(-1.2, -0.8, 0.1), Sym2::new(1e-3, -2e-3, 0.0));
    assert!(principal_sides(&sig, &de).is_some());
    assert_eq!(principal_sides(&Sym2::new(f64::NAN, -0.8, 0.1), &de), None);
    assert_eq!(
        principal_sides(&sig, &Sym2::new(1e-3, f64::INFINITY, 0.0)),
        None
    );
}

#[test]
fn score_splits_probes_by_their_out_of_plane_part() {
    let set = set_of(&non_coaxial());
    let s = score(&non_coaxial(), &set).unwrap();
    // The ring φ = 0 is in-plane; the rings from 15° and the pole are not.
    assert_eq!((s.n_all, s.n_in, s.n_out), (151, 25, 126));
    assert!(15f64.to_radians().sin() > IN_PLANE_TOLERANCE);
    // A predictor that is off by a factor: the relative error is that factor.
    let half = RulePredictor(MultiMechanism::new(
        non_coaxial()
            .multi_mechanism(&basis(), plasticity::QBranch::NonNegative)
            .unwrap()
            .mechanisms
            .iter()
            .map(|m| Mechanism::new(m.k() * 0.5, m.n(), m.m(), m.kind()).unwrap())
            .collect(),
    ));
    let s = score(&half, &set).unwrap();
    for v in [s.rms_all, s.rms_in_plane, s.rms_out_of_plane] {
        assert!((v.unwrap() - 0.5).abs() < 1e-12);
    }
    // In-plane probes only: the out-of-plane group is empty, its error None.
    let dirs: Vec<Sym2> = generator().directions().unwrap()[..25].to_vec();
    let ring = generator()
        .generate_along("s", &non_coaxial(), &dirs)
        .unwrap();
    let s = score(&non_coaxial(), &ring).unwrap();
    assert_eq!((s.n_in, s.n_out, s.rms_out_of_plane), (25, 0, None));
    // No plastic strain measured at all: no relative error either.
    let zero = generator().generate("s", &coaxial_zero()).unwrap();
    let s = score(&coaxial(), &zero).unwrap();
    assert_eq!(
        (s.rms_all, s.rms_in_plane, s.rms_out_of_plane),
        (None, None, None)
    );
}

/// A rule that never produces plastic strain.
fn coaxial_zero() -> MultiMechanism {
    MultiMechanism::new(Vec::new())
}

#[test]
fn baseline_rows_serialise_as_the_table() {
    let rows = table(&set_of(&non_coaxial()));
    let v = serde_json::to_value(&rows).unwrap();
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["model"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["non-coaxial", "coaxial", "hashiguchi", "double-shearing"]
    );
    for (r, m) in v.as_array().unwrap().iter().zip(Model::ALL) {
        assert_eq!(r["model"], m.name());
        for key in [
            "state",
            "eta",
            "rms_all",
            "rms_in_plane",
            "rms_out_of_plane",
        ] {
            assert!(r.get(key).is_some(), "{key}");
        }
        assert_eq!(r["state"], "s");
    }
    let ds = &v[3];
    assert!(ds["k1_kbar"].is_null() && ds["a"].is_number());
    let coax = &v[1];
    assert_eq!(coax["k2_kbar"], 0.0);
    assert!(coax["a"].is_null() && coax["r2_out_of_plane"].is_null());
    assert!((v[0]["k1_kbar"].as_f64().unwrap() - 250.0).abs() < 1e-6);
    let back: Vec<baselines::BaselineRow> = serde_json::from_value(v).unwrap();
    assert_eq!(back, rows);
}

#[test]
fn rules_implement_the_flow_rule_trait() {
    let s = sigma();
    let b = basis();
    for dir in generator().directions().unwrap() {
        let ds = dir * 1e-2;
        for rule in [&coaxial() as &dyn FlowRule, &hashiguchi()] {
            let de = rule.plastic_strain(&s, &ds).unwrap();
            let c = rule.compliance(&s, &ds).unwrap();
            assert!((c.apply(&ds) - de).norm() < 1e-15);
        }
    }
    // A pure rotation of the principal axes: no plastic strain at all for
    // the coaxial rule, only out-of-plane strain for Hashiguchi's.
    let q = b.q.tensor() * 1e-2;
    assert!(coaxial().plastic_strain(&s, &q).unwrap().norm() < 1e-17);
    let h = b.components(&hashiguchi().plastic_strain(&s, &q).unwrap());
    assert!(h.d.abs() < 1e-17 && h.s.abs() < 1e-17 && (h.q - 0.7e-2).abs() < 1e-15);
    // The main model couples: in-plane strain from a pure rotation.
    let nc = b.components(&non_coaxial().plastic_strain(&s, &q).unwrap());
    assert!(nc.s > 1e-3);
}

#[test]
fn constructors_keep_the_loading_direction_in_plane() {
    let m = Components::new(0.0, 0.9, 0.1);
    assert_eq!(
        CoaxialRule::new(1.0, n1(), m),
        Err(BaselineError::OutOfPlaneLoadingDirection { q: 0.1 })
    );
    assert_eq!(
        HashiguchiRule::new(1.0, 0.5, n1(), m),
        Err(BaselineError::OutOfPlaneLoadingDirection { q: 0.1 })
    );
    assert!(HashiguchiRule::try_from(non_coaxial()).is_err());
    assert_eq!(
        CoaxialRule::try_from(hashiguchi().as_non_coaxial()),
        Err(BaselineError::NonZeroK2 { k2: 0.7 })
    );
    assert_eq!(
        DoubleShearing::new(f64::NAN),
        Err(BaselineError::NonFiniteParameter { name: "a" })
    );
    // Stored as their parameters, validated on loading.
    let text = serde_json::to_string(&coaxial()).unwrap();
    let back: CoaxialRule = serde_json::from_str(&text).unwrap();
    assert!((back.m1() - coaxial().m1()).norm() < 1e-15 && back.k1() == coaxial().k1());
    let nc = serde_json::to_string(&non_coaxial()).unwrap();
    assert!(serde_json::from_str::<HashiguchiRule>(&nc).is_err());
    let ds: DoubleShearing = serde_json::from_str(r#"{"a": 0.25}"#).unwrap();
    assert_eq!(ds.a(), 0.25);
}

#[test]
fn degenerate_probes_are_errors() {
    let mut set = set_of(&non_coaxial());
    set.samples[9].deps_e.xy = f64::NAN;
    let nan = BaselineError::Fit(FitError::NonFinite {
        index: 9,
        field: "deps_e",
    });
    assert_eq!(CoaxialRule::calibrate(&set).unwrap_err(), nan);
    assert_eq!(DoubleShearing::calibrate(&set).unwrap_err(), nan);
    assert_eq!(score(&coaxial(), &set).unwrap_err(), nan);
    assert_eq!(compare(&set, 1.0, &FitOptions::default()).unwrap_err(), nan);
    // No plastic strain at all: no loading probes for any model.
    let zero = generator().generate("s", &coaxial_zero()).unwrap();
    for e in [
        CoaxialRule::calibrate(&zero).unwrap_err(),
        HashiguchiRule::calibrate(&zero).unwrap_err(),
        DoubleShearing::calibrate(&zero).unwrap_err(),
    ] {
        assert!(
            matches!(e, BaselineError::Fit(FitError::NoLoadingProbes { .. })),
            "{e}"
        );
    }
    // Collinear stress increments.
    let u = basis().tensor(&Components::new(0.1, 1.0, 0.3));
    let dirs: Vec<Sym2> = (1..20).map(|i| u * f64::from(i)).collect();
    let line = generator()
        .generate_along("s", &non_coaxial(), &dirs)
        .unwrap();
    assert_eq!(
        CoaxialRule::calibrate(&line).unwrap_err(),
        BaselineError::Fit(FitError::RankDeficient {
            fit: "hinge",
            rank: 1,
            needed: 2
        })
    );
    assert!(matches!(
        compare(&set_of(&non_coaxial()), 0.0, &FitOptions::default()),
        Err(BaselineError::Fit(FitError::InvalidOption {
            name: "kbar",
            ..
        }))
    ));
    // A predictor failing on a state: the error passes through.
    let mut iso = set_of(&non_coaxial());
    iso.sigma = Sym2::isotropic(-1.0);
    assert!(matches!(
        RulePredictor(non_coaxial()).predict(&iso.sigma, &basis(), &iso.samples[0]),
        Err(BaselineError::Flow(_))
    ));
    assert!(matches!(
        score(&coaxial(), &iso),
        Err(BaselineError::Fit(FitError::Basis(_)))
    ));
}

#[test]
fn a_set_without_out_of_plane_probes_is_scored_on_its_in_plane_ones() {
    // The coaxial rule's in-plane probes alone, scored by the same rule
    // with K1 doubled: the overall score is the in-plane one, and there is
    // no out-of-plane score.
    let full = set_of(&coaxial());
    let b = basis();
    let in_plane: Vec<_> = full
        .samples
        .iter()
        .filter(|s| b.components(&s.dsigma).q.abs() <= IN_PLANE_TOLERANCE * s.dsigma.norm())
        .copied()
        .collect();
    assert!(in_plane.len() > 10 && in_plane.len() < full.samples.len());
    let set = ProbeSet::new("s", full.sigma, in_plane.clone());
    let doubled = CoaxialRule::new(5.0, n1(), Components::new(-0.1, 0.9, 0.0)).unwrap();
    let sc = score(&doubled, &set).unwrap();
    assert_eq!((sc.n_in, sc.n_out), (in_plane.len(), 0));
    assert_eq!(sc.rms_out_of_plane, None);
    let rms = sc.rms_in_plane.unwrap();
    assert!(rms > 0.1, "{rms}");
    assert_eq!(sc.rms_all, Some(rms));
}
