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
use crate::plot::{Figure, Item, Legend, Marker, Panel, palette};
use anyhow::{Context, Result, bail};
use nalgebra::{Matrix3, Vector3};
use plasticity::Components;
use run_folder::RunDir;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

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
    /// `(d̂, ŝ, q̂)`, least squares over its probes.
    pub compliance_a: [[f64; 3]; 3],
    /// The same of B.
    pub compliance_b: [[f64; 3]; 3],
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

fn rule(s: &StateData) -> Rule {
    Rule {
        k1_kbar: s.fit.k1_kbar,
        k2_kbar: s.fit.k2_kbar,
        m1: s.fit.m1,
        n1: s.fit.n1,
    }
}

/// `k̄·C` fitted to `dε_e = C·dσ_e` over the probes, on `(d̂, ŝ, q̂)`; the
/// probes' strains are already `dε·k̄/Δσ` and stresses `dσ/Δσ`.
fn compliance(probes: &[&Probe]) -> [[f64; 3]; 3] {
    let v = |c: &Components| Vector3::new(c.d, c.s, c.q);
    let mut ss = Matrix3::zeros();
    let mut es = Matrix3::zeros();
    for p in probes {
        let (s, e) = (v(&p.dsigma), v(&p.deps_e));
        ss += s * s.transpose();
        es += e * s.transpose();
    }
    let c = ss
        .try_inverse()
        .map(|inv| es * inv)
        .unwrap_or_else(|| Matrix3::from_element(f64::NAN));
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = c[(i, j)];
        }
    }
    out
}

fn max_diff(a: &[f64; 3], b: &[f64; 3]) -> f64 {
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

fn table(c: &Comparison) -> String {
    let (la, lb) = (&c.label_a, &c.label_b);
    let mut o = String::new();
    let _ = writeln!(o, "# {lb} against {la} on the same states\n");
    let _ = writeln!(
        o,
        "Strains normalised by Δσ/k̄ on the frame (d̂, ŝ, q̂); a probe is paired when its direction converged in both runs. \
         `rms` is ‖{lb} − {la}‖/‖{la}‖ over the paired probes, `median` and `max` the probes' own, `slope` that of {lb} on {la}.\n"
    );
    o.push_str("## The fitted rule\n\n");
    let _ = writeln!(
        o,
        "| state | η | K1·k̄ {la} | K1·k̄ {lb} | ratio | K2·k̄ {la} | K2·k̄ {lb} | ratio | M̂1 {la} | M̂1 {lb} | max Δ | N̂1·d̂ {la} | N̂1·d̂ {lb} |"
    );
    o.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let v = |m: &[f64; 3]| format!("[{:.3}, {:.3}, {:.3}]", m[0], m[1], m[2]);
    for s in &c.states {
        let _ = writeln!(
            o,
            "| {} | {:.2} | {:.4} | {:.4} | {:.3} | {:.4} | {:.4} | {:.3} | {} | {} | {:.3} | {:.3} | {:.3} |",
            s.state,
            s.eta,
            s.rule_a.k1_kbar,
            s.rule_b.k1_kbar,
            s.k1_ratio,
            s.rule_a.k2_kbar,
            s.rule_b.k2_kbar,
            s.k2_ratio,
            v(&s.rule_a.m1),
            v(&s.rule_b.m1),
            s.m1_difference,
            s.rule_a.n1[0],
            s.rule_b.n1[0],
        );
    }
    o.push_str("\n## Probe by probe\n\n");
    o.push_str("| state | paired | total rms | median | max | slope | elastic rms | median | max | slope | plastic rms | median | max | slope |\n");
    o.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let g = |a: &Agreement| {
        format!(
            "{:.4} | {:.4} | {:.4} | {:.4}",
            a.relative_rms, a.median, a.max, a.slope
        )
    };
    for s in &c.states {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} |",
            s.state,
            s.paired,
            g(&s.total),
            g(&s.elastic),
            g(&s.plastic)
        );
    }
    o.push_str("\n## Elastic compliance k̄·C on (d̂, ŝ, q̂)\n\n");
    let _ = writeln!(
        o,
        "| state | C_dd {la} | C_dd {lb} | C_ss {la} | C_ss {lb} | C_qq {la} | C_qq {lb} | C_ds {la} | C_ds {lb} |"
    );
    o.push_str("|---|---|---|---|---|---|---|---|---|\n");
    for s in &c.states {
        let (a, b) = (&s.compliance_a, &s.compliance_b);
        let _ = writeln!(
            o,
            "| {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} |",
            s.state, a[0][0], b[0][0], a[1][1], b[1][1], a[2][2], b[2][2], a[0][1], b[0][1]
        );
    }
    o
}

fn csv(p: &Paired) -> String {
    let mut o = String::from("index,elevation_deg,azimuth_deg");
    for run in ["a", "b"] {
        for q in ["dsig", "deps", "deps_e", "deps_p"] {
            for c in ["d", "s", "q"] {
                let _ = write!(o, ",{q}_{c}_{run}");
            }
        }
    }
    o.push('\n');
    for (i, el, az, a, b) in &p.probes {
        let _ = write!(o, "{i},{el},{az}");
        for x in [a, b] {
            for c in [x.dsigma, x.deps, x.deps_e, x.deps_p] {
                let _ = write!(o, ",{},{},{}", c.d, c.s, c.q);
            }
        }
        o.push('\n');
    }
    o
}

fn figure(p: &Paired, labels: (&str, &str)) -> Figure {
    let panel = |title: &str, f: fn(&Probe) -> Components| {
        let mut panel = Panel::new(
            title,
            format!("{} (dε·k̄/Δσ)", labels.0),
            format!("{} (dε·k̄/Δσ)", labels.1),
        )
        .legend_at(Legend::UpperLeft);
        let markers = [Marker::Dot, Marker::Ring, Marker::Triangle];
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for (k, (name, pick)) in [
            ("d̂", (|c: &Components| c.d) as fn(&Components) -> f64),
            ("ŝ", |c: &Components| c.s),
            ("q̂", |c: &Components| c.q),
        ]
        .into_iter()
        .enumerate()
        {
            let pts: Vec<(f64, f64)> = p
                .probes
                .iter()
                .map(|(_, _, _, a, b)| (pick(&f(a)), pick(&f(b))))
                .collect();
            for &(x, y) in &pts {
                lo = lo.min(x).min(y);
                hi = hi.max(x).max(y);
            }
            panel = panel.with(Item::points(pts, palette(k), markers[k]).labelled(name));
        }
        let pad = 0.06 * (hi - lo).max(1e-30);
        let (lo, hi) = (lo - pad, hi + pad);
        panel
            .with(Item::line(vec![(lo, lo), (hi, hi)], palette(3), 1).labelled("1:1"))
            .ranges((lo, hi), (lo, hi))
    };
    Figure::grid(
        format!("strains-{}", p.state),
        format!(
            "{}: {} against {}, probe by probe",
            p.state, labels.1, labels.0
        ),
        (1, 3),
        (460, 440),
        vec![
            panel("total dε", |p| p.deps),
            panel("elastic dε_e", |p| p.deps_e),
            panel("plastic dε_p", |p| p.deps_p),
        ],
    )
}

/// Compare run `a` with run `b` and write the files into `out`.
pub fn write(a: &RunDir, b: &RunDir, labels: (&str, &str), out: &Path) -> Result<Comparison> {
    let da = RunData::load(a).with_context(|| format!("reading run {}", a.root().display()))?;
    let db = RunData::load(b).with_context(|| format!("reading run {}", b.root().display()))?;
    let (c, paired) = compare(&da, &db, labels)?;
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures).with_context(|| format!("creating {}", figures.display()))?;
    run_folder::write_atomic(
        &out.join("comparison.json"),
        serde_json::to_string_pretty(&c)?.as_bytes(),
    )?;
    run_folder::write_atomic(&out.join("comparison.md"), table(&c).as_bytes())?;
    for p in &paired {
        run_folder::write_atomic(
            &out.join(format!("probes-{}.csv", p.state)),
            csv(p).as_bytes(),
        )?;
        figure(p, labels).write(&figures)?;
    }
    Ok(c)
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
        let got = compliance(&refs);
        for i in 0..3 {
            for j in 0..3 {
                assert!((got[i][j] - c[(i, j)]).abs() < 1e-12, "{i}{j}");
            }
        }
    }
}
