//! The published values of the source study, kept as data in
//! `data/reference/pouragha2021.toml` (embedded in the binary), and their
//! comparison with a run: `RUN/comparison.json` and the report's section
//! "Against the source".
//!
//! The published values are only ever read and set beside ours; nothing
//! in the workspace is fitted or tuned to them.

use anyhow::{Result, anyhow, bail};
use serde::{Deserialize, Serialize};

use crate::data::{RunData, StateData};
use calib::Parameter;

/// Where the published values live in the repository.
pub const PUBLISHED_FILE: &str = "data/reference/pouragha2021.toml";

/// The published values as embedded at build time.
const PUBLISHED_TOML: &str = include_str!("../../../data/reference/pouragha2021.toml");

/// A state of a run and a published state are the same state when their
/// stress ratios differ by at most this much. Stored states sit at their
/// target ratio to the stress tolerance (`η` to about 1e-4), so a run
/// made for the published ratios matches them, and one made for other
/// ratios matches none of them rather than a neighbour.
pub const ETA_TOLERANCE: f64 = 0.01;

/// The source of the published values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    /// The citation as the report prints it.
    pub citation: String,
    /// Its authors.
    pub authors: Vec<String>,
    /// Year of publication.
    pub year: u32,
    /// Number of discs of its assembly.
    pub discs: u64,
    /// Porosity after isotropic compaction.
    pub porosity_after_compaction: f64,
}

/// One published state: its stress ratio, the fitted rule and the fabric
/// anisotropy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PublishedState {
    /// `η = q/p`.
    pub eta: f64,
    /// `M̂1` as `[d, s, q]`.
    pub m1: [f64; 3],
    /// `N̂1` as `[d, s]`.
    pub n1: [f64; 2],
    /// `K1·k̄`.
    pub k1_kbar: f64,
    /// `K2·k̄`.
    pub k2_kbar: f64,
    /// Fabric anisotropy `a = 2(Φ1 − Φ2)`.
    pub anisotropy: f64,
}

/// The published values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Published {
    /// The source.
    pub source: Source,
    /// Its states, in increasing `η`.
    pub state: Vec<PublishedState>,
}

impl Published {
    /// The values embedded from [`PUBLISHED_FILE`].
    pub fn embedded() -> Result<Published> {
        Published::parse(PUBLISHED_TOML, PUBLISHED_FILE)
    }

    /// Parses and checks a file of published values; errors name `origin`
    /// and the field.
    pub fn parse(text: &str, origin: &str) -> Result<Published> {
        let p: Published = toml::from_str(text).map_err(|e| anyhow!("{origin}: {e}"))?;
        p.check().map_err(|e| anyhow!("{origin}: {e}"))?;
        Ok(p)
    }

    /// The checks a table of published values must pass: directions are
    /// unit vectors to the rounding of four printed digits, moduli and
    /// measures are in their ranges, states are in increasing `η`.
    fn check(&self) -> Result<()> {
        let p = self.source.porosity_after_compaction;
        if !(p > 0.0 && p < 1.0) {
            bail!("source.porosity_after_compaction = {p} is not in (0, 1)");
        }
        if self.state.is_empty() {
            bail!("no [[state]]");
        }
        let mut last = 0.0;
        for (i, s) in self.state.iter().enumerate() {
            let at = |field: &str| format!("state {} (η = {}): {field}", i + 1, s.eta);
            if !(s.eta > last && s.eta < 1.0) {
                bail!("{}: η must increase and lie in (0, 1)", at("eta"));
            }
            last = s.eta;
            // Four printed digits leave each component within 5e-5, so
            // the norm within about 1e-4 of 1.
            let m = s.m1.iter().map(|v| v * v).sum::<f64>().sqrt();
            let n = s.n1.iter().map(|v| v * v).sum::<f64>().sqrt();
            for (field, norm) in [("m1", m), ("n1", n)] {
                if (norm - 1.0).abs() > 2e-4 {
                    bail!("{}: norm {norm} is not 1", at(field));
                }
            }
            for (field, v) in [
                ("k1_kbar", s.k1_kbar),
                ("k2_kbar", s.k2_kbar),
                ("anisotropy", s.anisotropy),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    bail!("{}: {v} must be finite and ≥ 0", at(field));
                }
            }
        }
        Ok(())
    }
}

/// One parameter of one state: ours, with our interval, beside the
/// published value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The parameter: `k1_kbar`, `k2_kbar`, `k2_over_k1`, `m1_d`, `m1_s`,
    /// `m1_q`, `n1_d`, `n1_s`, `anisotropy`, `porosity`.
    pub parameter: String,
    /// Our value.
    pub ours: f64,
    /// Our bootstrap interval (`None` for state measures and without a
    /// bootstrap).
    pub ours_ci: Option<[f64; 2]>,
    /// The published value (`k2_over_k1` from the published `K1`, `K2`).
    pub published: f64,
    /// `ours/published` (`None` where the published value is 0).
    pub ratio: Option<f64>,
    /// Whether the published value lies in our interval (`None` without
    /// one).
    pub published_in_interval: Option<bool>,
}

impl Row {
    fn new(parameter: &str, ours: f64, ours_ci: Option<[f64; 2]>, published: f64) -> Row {
        Row {
            parameter: parameter.to_owned(),
            ours,
            ours_ci,
            published,
            ratio: (published != 0.0).then(|| ours / published),
            published_in_interval: ours_ci.map(|[lo, hi]| lo <= published && published <= hi),
        }
    }
}

/// A state of the run matched with a published state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateComparison {
    /// Our state's name.
    pub state: String,
    /// Its `η`.
    pub eta: f64,
    /// The published state's `η`.
    pub eta_published: f64,
    /// The parameters, in the order of [`PARAMETERS`].
    pub rows: Vec<Row>,
    /// `K1` and `M̂1` fitted to the in-plane ring of probes alone (and
    /// `M̂1_q` to the pole), as the source's Fig. 6 reads them
    /// ([`calib::fit_in_plane_ring`]): rows `k1_kbar`, `m1_d`, `m1_s`,
    /// `m1_q`; empty where the run has no in-plane ring to fit.
    #[serde(default)]
    pub in_plane_ring: Vec<Row>,
}

/// A quantity of a state set beside its published value: a fitted
/// parameter, or the fabric anisotropy (a state measure).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compared {
    /// A fitted parameter.
    Fit(Parameter),
    /// The fabric anisotropy `a`.
    Anisotropy,
}

impl Compared {
    /// Its key in `comparison.json` and the tables.
    pub const fn key(self) -> &'static str {
        match self {
            Compared::Fit(p) => p.key(),
            Compared::Anisotropy => "anisotropy",
        }
    }

    /// Its label in the report.
    pub const fn label(self) -> &'static str {
        match self {
            Compared::Fit(p) => p.label(),
            Compared::Anisotropy => "anisotropy a",
        }
    }
}

/// The quantities compared per state, in the order of the tables: every
/// fitted parameter, then the anisotropy.
pub const PARAMETERS: [Compared; 9] = {
    let mut out = [Compared::Anisotropy; 9];
    let mut k = 0;
    while k < Parameter::ALL.len() {
        out[k] = Compared::Fit(Parameter::ALL[k]);
        k += 1;
    }
    out
};

/// `RUN/comparison.json`: the run against the published values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// The source's citation.
    pub source: String,
    /// Its number of discs.
    pub published_discs: u64,
    /// Ours.
    pub discs: usize,
    /// The tolerance on `η` by which states are matched.
    pub eta_tolerance: f64,
    /// Confidence level of our intervals (bootstrap over the probes of the
    /// run's one packing), `None` without a bootstrap.
    pub confidence: Option<f64>,
    /// Porosity after compaction (our `iso` state), `None` where the run
    /// has no such state.
    pub compaction: Option<Row>,
    /// The matched states, in the order of the published ones.
    pub states: Vec<StateComparison>,
    /// `η` of the published states that no fitted state of the run matches.
    pub unmatched_published: Vec<f64>,
    /// Our fitted states that match no published state.
    pub unmatched_ours: Vec<String>,
}

/// Our value of a quantity at a state, with its bootstrap interval (none
/// for the anisotropy, a state measure).
pub fn ours(s: &StateData, quantity: Compared) -> (f64, Option<[f64; 2]>) {
    match quantity {
        Compared::Fit(p) => (p.value(&s.fit), p.interval(&s.fit)),
        Compared::Anisotropy => (s.record.anisotropy, None),
    }
}

/// The published value of a quantity (`K2/K1` from the published moduli).
pub fn published_value(p: &PublishedState, quantity: Compared) -> f64 {
    match quantity {
        Compared::Fit(Parameter::K1) => p.k1_kbar,
        Compared::Fit(Parameter::K2) => p.k2_kbar,
        Compared::Fit(Parameter::K2OverK1) => p.k2_kbar / p.k1_kbar,
        Compared::Fit(Parameter::M1D) => p.m1[0],
        Compared::Fit(Parameter::M1S) => p.m1[1],
        Compared::Fit(Parameter::M1Q) => p.m1[2],
        Compared::Fit(Parameter::N1D) => p.n1[0],
        Compared::Fit(Parameter::N1S) => p.n1[1],
        Compared::Anisotropy => p.anisotropy,
    }
}

/// The rows of [`StateComparison::in_plane_ring`] (empty where the ring
/// cannot be fitted).
fn ring_rows(s: &StateData, p: &PublishedState, use_unconverged: bool) -> Vec<Row> {
    let in_ring: Vec<bool> = s.rows.iter().map(|r| r.elevation_deg == 0.0).collect();
    let pole = s
        .rows
        .iter()
        .position(|r| (r.elevation_deg - 90.0).abs() < 1e-9);
    let Ok(g) = calib::fit_in_plane_ring(&s.set, &in_ring, pole, use_unconverged) else {
        return Vec::new();
    };
    let k1 = g.norm();
    let m1 = g * (1.0 / k1);
    [
        (Parameter::K1, k1 * s.record.kbar),
        (Parameter::M1D, m1.d),
        (Parameter::M1S, m1.s),
        (Parameter::M1Q, m1.q),
    ]
    .into_iter()
    .map(|(q, v)| Row::new(q.key(), v, None, published_value(p, Compared::Fit(q))))
    .collect()
}

fn state_rows(s: &StateData, p: &PublishedState) -> Vec<Row> {
    PARAMETERS
        .into_iter()
        .map(|q| {
            let (v, ci) = ours(s, q);
            Row::new(q.key(), v, ci, published_value(p, q))
        })
        .collect()
}

/// The comparison of the fitted states of `d` with `published`: each
/// published state with the fitted state whose `η` is within
/// [`ETA_TOLERANCE`] (the nearest, where several are), the rest listed as
/// unmatched on either side.
pub fn compare(d: &RunData, published: &Published) -> Comparison {
    let mut used = vec![false; d.probed.len()];
    let mut states = Vec::new();
    let mut unmatched_published = Vec::new();
    for p in &published.state {
        let nearest = d
            .probed
            .iter()
            .enumerate()
            .filter(|(i, s)| !used[*i] && (s.record.eta - p.eta).abs() <= ETA_TOLERANCE)
            .min_by(|a, b| {
                (a.1.record.eta - p.eta)
                    .abs()
                    .total_cmp(&(b.1.record.eta - p.eta).abs())
            });
        match nearest {
            Some((i, s)) => {
                used[i] = true;
                states.push(StateComparison {
                    state: s.name().to_owned(),
                    eta: s.record.eta,
                    eta_published: p.eta,
                    rows: state_rows(s, p),
                    in_plane_ring: ring_rows(s, p, d.fit_options.use_unconverged),
                });
            }
            None => unmatched_published.push(p.eta),
        }
    }
    let compaction = d.states.iter().find(|s| s.name == "iso").map(|s| {
        Row::new(
            "porosity",
            s.porosity,
            None,
            published.source.porosity_after_compaction,
        )
    });
    Comparison {
        source: published.source.citation.clone(),
        published_discs: published.source.discs,
        discs: d.scene.packing.n,
        eta_tolerance: ETA_TOLERANCE,
        confidence: (d.fit_options.bootstrap > 0).then_some(d.fit_options.confidence),
        compaction,
        states,
        unmatched_published,
        unmatched_ours: d
            .probed
            .iter()
            .zip(&used)
            .filter(|(_, u)| !**u)
            .map(|(s, _)| s.name().to_owned())
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_values_are_the_published_table() {
        let p = Published::embedded().unwrap();
        assert_eq!(p.source.discs, 50_000);
        assert_eq!(p.source.year, 2021);
        let etas: Vec<f64> = p.state.iter().map(|s| s.eta).collect();
        assert_eq!(etas, [0.15, 0.30, 0.40]);
        // Directions are unit to the rounding of their digits.
        for s in &p.state {
            let m: f64 = s.m1.iter().map(|v| v * v).sum();
            assert!((m.sqrt() - 1.0).abs() < 2e-4, "{m}");
        }
    }

    #[test]
    fn a_bad_table_is_refused_with_the_field() {
        let good = PUBLISHED_TOML;
        let bad = good.replace(
            "m1 = [0.3462, 0.9178, 0.1946]",
            "m1 = [0.3462, 0.8178, 0.1946]",
        );
        let err = Published::parse(&bad, "x.toml").unwrap_err().to_string();
        assert!(
            err.contains("x.toml") && err.contains("m1") && err.contains("η = 0.15"),
            "{err}"
        );
        let bad = good.replace("eta = 0.30", "eta = 0.10");
        let err = Published::parse(&bad, "x.toml").unwrap_err().to_string();
        assert!(err.contains("eta"), "{err}");
        let bad = good.replace("k2_kbar = 0.1957", "k2_kbar = 0.1957\nk3 = 1");
        let err = Published::parse(&bad, "x.toml").unwrap_err().to_string();
        assert!(err.contains("k3"), "{err}");
    }

    #[test]
    fn rows_say_whether_the_published_value_is_in_our_interval() {
        let r = Row::new("k1_kbar", 1.2, Some([1.0, 1.5]), 1.6);
        assert_eq!(r.published_in_interval, Some(false));
        assert!((r.ratio.unwrap() - 0.75).abs() < 1e-15);
        let r = Row::new("m1_q", 0.1, Some([0.05, 0.2]), 0.11);
        assert_eq!(r.published_in_interval, Some(true));
        assert_eq!(Row::new("x", 1.0, None, 0.0).ratio, None);
    }
}
