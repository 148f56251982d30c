//! How many directions the fit of a 3D state needs: the rule with one
//! coaxial mechanism fitted to random subsets of a dense probe set, against
//! the fit of the whole set.
//!
//! ```text
//! cargo run --release --example space_subsampling -- RUN STATE [DRAWS]
//! ```
//!
//! For each subset size it draws `DRAWS` (default 100) subsets without
//! replacement (ChaCha8, seed 1), fits each and prints, as JSON, the share
//! of draws whose `K1` and three non-coaxial moduli `K_q,kk` are all within
//! 5 % of the whole set's and whose `M̂1` is within 0.02 of it (Euclidean
//! distance of the unit vectors), with the 90th percentiles of those
//! errors (and those of `K1` and of the `K_q,kk` apart).

use anyhow::{Context, Result, bail};
use calib::space::{SpaceForm, SpaceSample, fit_space_rule};
use rand::SeedableRng;
use rand::seq::index::sample;
use rand_chacha::ChaCha8Rng;
use run_folder::RunDir;

/// The largest relative error of the moduli (K1 and the three K_q,kk),
/// the distance of M̂1, and the relative errors of K1 and of the K_q,kk
/// alone.
fn errors(fit: &plasticity::SpaceRule, full: &plasticity::SpaceRule) -> (f64, f64, f64, f64) {
    let (m, f) = (&fit.mechanisms[0], &full.mechanisms[0]);
    let k1 = (m.k / f.k - 1.0).abs();
    let mut kq = 0.0_f64;
    for j in 0..3 {
        kq = kq.max((fit.kq[j][j] / full.kq[j][j] - 1.0).abs());
    }
    let k = k1.max(kq);
    let dm = (0..6)
        .map(|c| (m.m[c] - f.m[c]).powi(2))
        .sum::<f64>()
        .sqrt();
    (k, dm, k1, kq)
}

fn percentile(mut v: Vec<f64>, p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((p * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)]
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        bail!("usage: space_subsampling RUN STATE [DRAWS]");
    }
    let run = RunDir::new(&args[0]);
    let draws: usize = args
        .get(2)
        .map_or(Ok(100), |d| d.parse())
        .context("DRAWS")?;
    let samples = results::space_samples(&run, &args[1], false)?;
    let full = fit_space_rule(&samples, SpaceForm::RULE, 100, None)?;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut rows = Vec::new();
    for size in [20, 30, 45, 60, 75, 100, 150, 200, 300, 400] {
        if size >= samples.len() {
            break;
        }
        let (mut ke, mut me, mut within, mut failed) = (Vec::new(), Vec::new(), 0, 0);
        let (mut k1e, mut kqe) = (Vec::new(), Vec::new());
        for _ in 0..draws {
            let pick: Vec<SpaceSample> = sample(&mut rng, samples.len(), size)
                .into_iter()
                .map(|i| samples[i])
                .collect();
            match fit_space_rule(&pick, SpaceForm::RULE, 100, None) {
                Ok(f) => {
                    let (k, m, k1, kq) = errors(&f.rule, &full.rule);
                    within += usize::from(k <= 0.05 && m <= 0.02);
                    ke.push(k);
                    me.push(m);
                    k1e.push(k1);
                    kqe.push(kq);
                }
                Err(_) => failed += 1,
            }
        }
        let fitted = ke.len().max(1);
        rows.push(serde_json::json!({
            "directions": size,
            "draws": draws,
            "failed": failed,
            "within": within as f64 / draws as f64,
            "k_error_p90": if ke.is_empty() { None } else { Some(percentile(ke.clone(), 0.9)) },
            "m_error_p90": if me.is_empty() { None } else { Some(percentile(me.clone(), 0.9)) },
            "k1_error_p90": if k1e.is_empty() { None } else { Some(percentile(k1e.clone(), 0.9)) },
            "kq_error_p90": if kqe.is_empty() { None } else { Some(percentile(kqe.clone(), 0.9)) },
            "fitted": fitted,
        }));
    }
    let m = &full.rule.mechanisms[0];
    let out = serde_json::json!({
        "what": "the 3D rule with one coaxial mechanism fitted to random subsets of a dense probe set: the share of draws with K1 and the three K_q,kk within 5 % of the whole set's fit and M̂1 within 0.02 of it, and the 90th percentiles of those errors",
        "command": format!("cargo run --release --example space_subsampling -- {} {} {draws}", args[0], args[1]),
        "state": args[1],
        "probes": samples.len(),
        "whole_set": {"k1": m.k, "m1": m.m, "kq_diagonal": [full.rule.kq[0][0], full.rule.kq[1][1], full.rule.kq[2][2]]},
        "subsets": rows,
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
