//! Two run folders probed on the same stored states, side by side
//! (`noncoax compare A B --out DIR`): probe by probe (the same direction
//! index of the same state), the total, elastic and plastic strain
//! increments of both, and state by state the fitted rule of both and the
//! elastic compliance each run's elastic responses imply.
//!
//! The runs may come from two engines (a run folder whose probe results
//! were made by YADE from `noncoax export --format yade`), from two
//! settings of this one, or from the static solve against dynamic twins:
//! anything with the same states and direction set.
//!
//! Written into `DIR`: `comparison.json` (every figure below),
//! `comparison.md` (its tables), `probes-<state>.csv` (one row per paired
//! probe, normalised as the report normalises: strains by `Δσ/k̄`,
//! components on the state's frame `(d̂, ŝ, q̂)`), and
//! `figures/strains-<state>.{png,svg}` (B against A for each strain, with
//! the 1:1 line).
use crate::data::{Probe, RunData, StateData};
use anyhow::{Result, bail};
use plasticity::{Components, Mandel, Sym2};
use serde::{Deserialize, Serialize};

/// One strain of a probe in both runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Agreement {
    /// `‖B − A‖/‖A‖` summed over the paired probes: `sqrt(Σ|B−A|²/Σ|A|²)`.
    pub relative_rms: f64,
    /// The median of the probes' own `|B − A|/|A|`.
    pub median: f64,
    /// Their largest.
    pub max: f64,
    /// Slope of B on A through the origin, all components together.
    pub slope: f64,
}
impl Agreement {
    fn of(pairs: &[(Components, Components)]) -> Agreement {
        let (mut num, mut den, mut ab) = (0.0, 0.0, 0.0);
        let mut rel: Vec<f64> = Vec::with_capacity(pairs.len());
        for (a, b) in pairs {
            let (a, b) = (a.to_array(), b.to_array());
            let d2: f64 = a.iter().zip(&b).map(|(x, y)| (y - x) * (y - x)).sum();
            let a2: f64 = a.iter().map(|x| x * x).sum();
            num += d2;
            den += a2;
            ab += a.iter().zip(&b).map(|(x, y)| x * y).sum::<f64>();
            rel.push((d2 / a2).sqrt());
        }
        rel.sort_by(f64::total_cmp);
        let median = match rel.len() {
            0 => f64::NAN,
            n if n % 2 == 1 => rel[n / 2],
            n => 0.5 * (rel[n / 2 - 1] + rel[n / 2]),
        };
        Agreement {
            relative_rms: (num / den).sqrt(),
            median,
            max: rel.last().copied().unwrap_or(f64::NAN),
            slope: ab / den,
        }
    }
}
/// The fitted rule of one run at one state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rule {
    /// `K1·k̄`.
    pub k1_kbar: f64,
    /// `K2·k̄`.
    pub k2_kbar: f64,
    /// `M̂1` on `(d̂, ŝ, q̂)`.
    pub m1: [f64; 3],
    /// `N̂1` on `(d̂, ŝ, q̂)`.
    pub n1: [f64; 3],
}
/// One state in both runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateComparison {
    /// Its name.
    pub state: String,
    /// Its stress ratio.
    pub eta: f64,
    /// Probes paired (the same direction in both, converged in both).
    pub paired: usize,
    /// Total strain increments.
    pub total: Agreement,
    /// Elastic strain increments.
    pub elastic: Agreement,
    /// Plastic strain increments.
    pub plastic: Agreement,
    /// The fit of A.
    pub rule_a: Rule,
    /// The fit of B.
    pub rule_b: Rule,
    /// `K1_B/K1_A`.
    pub k1_ratio: f64,
    /// `K2_B/K2_A`.
    pub k2_ratio: f64,
    /// Largest component of `|M̂1_B − M̂1_A|`.
    pub m1_difference: f64,
    /// Largest component of `|N̂1_B − N̂1_A|`.
    pub n1_difference: f64,
    /// The elastic compliance of A's elastic responses, `k̄·C` on
    /// `(d̂, ŝ, q̂)`, least squares over its probes (none where they do not determine it).
    pub compliance_a: Option<[[f64; 3]; 3]>,
    /// The same of B.
    pub compliance_b: Option<[[f64; 3]; 3]>,
}
/// The whole comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// Name of run A.
    pub label_a: String,
    /// Name of run B.
    pub label_b: String,
    /// Per state.
    pub states: Vec<StateComparison>,
}
/// The fitted rule of a state, as compared.
pub fn rule(s: &StateData) -> Rule {
    Rule {
        k1_kbar: s.fit.k1_kbar,
        k2_kbar: s.fit.k2_kbar,
        m1: s.fit.m1,
        n1: s.fit.n1,
    }
}
/// `k̄·C` fitted to `dε_e = C·dσ_e` over the probes, on `(d̂, ŝ, q̂)`; the
/// probes' strains are already `dε·k̄/Δσ` and stresses `dσ/Δσ`. None when
/// the probes do not determine it (fewer than three independent stresses,
/// or a value that is not finite).
pub fn compliance(probes: &[&Probe]) -> Option<[[f64; 3]; 3]> {
    // The frame's components taken as Mandel components: `fit_linear`'s
    // compliance is then the one on (d̂, ŝ, q̂).
    let sym = |c: &Components| Sym2::from_mandel(Mandel([c.d, c.s, c.q]));
    let ds: Vec<Sym2> = probes.iter().map(|p| sym(&p.dsigma)).collect();
    let de: Vec<Sym2> = probes.iter().map(|p| sym(&p.deps_e)).collect();
    let c = calib::fit_linear(&ds, &de).ok()?.compliance.to_matrix();
    Some(std::array::from_fn(|i| std::array::from_fn(|j| c[(i, j)])))
}
/// The largest difference between two directions' components.
pub fn max_diff(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
/// Compare the probed states the two runs share.
pub fn compare(
    a: &RunData,
    b: &RunData,
    labels: (&str, &str),
) -> Result<(Comparison, Vec<Paired>)> {
    let mut states = Vec::new();
    let mut paired_all = Vec::new();
    for sa in &a.probed {
        let Some(sb) = b.probed.iter().find(|s| s.name() == sa.name()) else {
            continue;
        };
        let pa = sa.probes();
        let pb = sb.probes();
        let mut pairs = Vec::new();
        for (ra, qa) in sa.rows.iter().zip(&pa) {
            let Some(k) = sb.rows.iter().position(|r| r.index == ra.index) else {
                continue;
            };
            let qb = &pb[k];
            if qa.converged && qb.converged {
                pairs.push((ra.index, ra.elevation_deg, ra.azimuth_deg, *qa, *qb));
            }
        }
        if pairs.is_empty() {
            bail!(
                "state {} has no probe direction converged in both runs",
                sa.name()
            );
        }
        let take = |f: fn(&Probe) -> Components| -> Vec<(Components, Components)> {
            pairs.iter().map(|(_, _, _, x, y)| (f(x), f(y))).collect()
        };
        let (ra, rb) = (rule(sa), rule(sb));
        let qa: Vec<&Probe> = pairs.iter().map(|p| &p.3).collect();
        let qb: Vec<&Probe> = pairs.iter().map(|p| &p.4).collect();
        states.push(StateComparison {
            state: sa.name().to_owned(),
            eta: sa.record.eta,
            paired: pairs.len(),
            total: Agreement::of(&take(|p| p.deps)),
            elastic: Agreement::of(&take(|p| p.deps_e)),
            plastic: Agreement::of(&take(|p| p.deps_p)),
            k1_ratio: rb.k1_kbar / ra.k1_kbar,
            k2_ratio: rb.k2_kbar / ra.k2_kbar,
            m1_difference: max_diff(&ra.m1, &rb.m1),
            n1_difference: max_diff(&ra.n1, &rb.n1),
            rule_a: ra,
            rule_b: rb,
            compliance_a: compliance(&qa),
            compliance_b: compliance(&qb),
        });
        paired_all.push(Paired {
            state: sa.name().to_owned(),
            probes: pairs,
        });
    }
    if states.is_empty() {
        bail!("the two runs share no fitted state");
    }
    Ok((
        Comparison {
            label_a: labels.0.to_owned(),
            label_b: labels.1.to_owned(),
            states,
        },
        paired_all,
    ))
}
/// The paired probes of one state: direction index, elevation, azimuth,
/// and the probe in A and in B.
#[derive(Debug, Clone)]
pub struct Paired {
    /// The state.
    pub state: String,
    /// Its probes.
    pub probes: Vec<(usize, f64, f64, Probe, Probe)>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agreement_of_a_scaled_copy() {
        let a = [
            Components::new(1.0, 0.0, 0.0),
            Components::new(0.0, 2.0, 0.0),
            Components::new(0.0, 0.0, -1.0),
        ];
        let pairs: Vec<_> = a.iter().map(|&x| (x, x * 1.1)).collect();
        let g = Agreement::of(&pairs);
        assert!((g.relative_rms - 0.1).abs() < 1e-12);
        assert!((g.median - 0.1).abs() < 1e-12);
        assert!((g.max - 0.1).abs() < 1e-12);
        assert!((g.slope - 1.1).abs() < 1e-12);
        // One probe off by its own size: the median does not see it, the
        // largest does.
        let mut pairs: Vec<_> = a.iter().map(|&x| (x, x)).collect();
        pairs[1].1 = Components::new(0.0, 4.0, 0.0);
        let g = Agreement::of(&pairs);
        assert_eq!(g.median, 0.0);
        assert!((g.max - 1.0).abs() < 1e-12);
        assert!((g.relative_rms - (4.0f64 / 6.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn compliance_recovers_a_linear_response() {
        use nalgebra::{Matrix3, Vector3};
        let c = Matrix3::new(1.0, -0.3, 0.05, -0.3, 0.8, 0.0, 0.05, 0.0, 2.0);
        let dirs = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.6, 0.8, 0.0],
            [0.0, -0.6, 0.8],
        ];
        let probes: Vec<Probe> = dirs
            .iter()
            .map(|d| {
                let s = Vector3::new(d[0], d[1], d[2]);
                let e = c * s;
                let z = Components::new(0.0, 0.0, 0.0);
                Probe {
                    ring: 0,
                    elevation: 0.0,
                    dsigma: Components::new(s[0], s[1], s[2]),
                    deps: z,
                    deps_e: Components::new(e[0], e[1], e[2]),
                    deps_p: z,
                    converged: true,
                    used: true,
                    tensors: (plasticity::Sym2::ZERO, plasticity::Sym2::ZERO),
                    pole: false,
                }
            })
            .collect();
        let refs: Vec<&Probe> = probes.iter().collect();
        let got = compliance(&refs).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                assert!((got[i][j] - c[(i, j)]).abs() < 1e-12, "{i}{j}");
            }
        }
    }

    #[test]
    fn probes_along_one_plane_determine_no_compliance() {
        let probe = |d: f64, s: f64| Probe {
            ring: 0,
            elevation: 0.0,
            dsigma: Components::new(d, s, 0.0),
            deps: Components::new(0.0, 0.0, 0.0),
            deps_e: Components::new(d, s, 0.0),
            deps_p: Components::new(0.0, 0.0, 0.0),
            converged: true,
            used: true,
            tensors: (plasticity::Sym2::ZERO, plasticity::Sym2::ZERO),
            pole: false,
        };
        let probes = [probe(1.0, 0.0), probe(0.0, 1.0), probe(0.6, 0.8)];
        let refs: Vec<&Probe> = probes.iter().collect();
        assert_eq!(compliance(&refs), None);
    }
}
