//! Which fitting procedure ties `M̂1_q` to `K2/K1`? In the source's
//! published table `M̂1_q` equals `K2/K1` to three digits at all three
//! states (`docs/physics.md`, "The out-of-plane part of M̂1"). This study
//! fits the probes of a run folder by several candidate procedures and
//! prints, per state, what each gives:
//!
//! - `independent`: the fit of `noncoax fit` (the default): `K1·M̂1` by the
//!   hinge regression of `N̂1:dε_p` (its exhaustive search; beside it the
//!   descent from its starts alone, which the bootstrap uses), `K2` by the
//!   slope of `dε_p,q` on `dσ_q`, separately;
//! - `tied`: one least squares over the whole plastic strain (its part
//!   along `N̂1` and its out-of-plane part) with `K2 = K1·M̂1_q` imposed;
//! - `magnitude`: the hinge regression of the magnitude `|dε_p|` of the
//!   whole plastic strain instead of its part along `N̂1`;
//! - `threshold f`: the loading zone chosen as the probes whose `N̂1:dε_p`
//!   exceeds `f` times the largest, then a linear least squares over it;
//! - `in-plane + pole`: `M̂1_d`, `M̂1_s` and `K1` from the in-plane ring
//!   alone, `M̂1_q` from the pole probe's in-plane plastic strain;
//! - and how well the data determine `M̂1_q`: the range of `M̂1_q` over
//!   which the hinge objective, minimised over the other components, rises
//!   by less than `3.84·S/(n − 3)` (a 95 % profile interval for Gaussian
//!   residuals), beside the bootstrap interval of `fits.json`.
//!
//! ```sh
//! cargo run --release --example m1q_procedures -- RUN
//! ```

use anyhow::{Context, Result, bail};
use calib::{FitRow, fit_flow_direction, fit_hinge_exhaustive, fit_slope};
use plasticity::Components;
use probe::probes::ProbeRow;
use run_folder::RunDir;
use run_folder::{read_csv, read_json};

/// What a procedure gives: `K1·M̂1` and `K2`.
struct Fit {
    g: Components,
    k2: f64,
}

impl Fit {
    fn line(&self, name: &str, kbar: f64) -> String {
        let k1 = self.g.norm();
        let m1 = self.g * (1.0 / k1);
        format!(
            "| {name} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.3} |",
            k1 * kbar,
            m1.d,
            m1.s,
            m1.q,
            self.k2 * kbar,
            self.k2 / k1,
            m1.q,
            m1.q / (self.k2 / k1)
        )
    }
}

/// The linear least squares `y ≈ g·x` over the pairs, by the normal
/// equations (Cramer's rule); `None` where they are singular.
fn least_squares(pairs: impl Iterator<Item = (Components, f64)>) -> Option<Components> {
    let mut h = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for (x, y) in pairs {
        let a = x.to_array();
        for j in 0..3 {
            b[j] += a[j] * y;
            for k in 0..3 {
                h[j][k] += a[j] * a[k];
            }
        }
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&h);
    if d == 0.0 {
        return None;
    }
    let solve = |col: usize| {
        let mut m = h;
        for (row, bj) in m.iter_mut().zip(&b) {
            row[col] = *bj;
        }
        det(&m) / d
    };
    Some(Components::new(solve(0), solve(1), solve(2)))
}

fn main() -> Result<()> {
    let root = std::env::args()
        .nth(1)
        .context("usage: m1q_procedures RUN (a run folder with probe tables)")?;
    let run = RunDir::new(&root);
    let fits: Vec<FitRow> = read_json(&run.root().join("fits.json"))
        .with_context(|| format!("{root}/fits.json: run `noncoax fit {root}` first"))?;
    let states = loading::stored_states(&run)?;
    for row in &fits {
        let Some(rec) = states.iter().find(|s| s.name == row.state) else {
            bail!(
                "fits.json has state {} that states.json does not",
                row.state
            );
        };
        let rows: Vec<ProbeRow> = read_csv(&run.probe_csv(&rec.name))?;
        let set = results::probe_set(rec, &rows)?;
        let sel = set.selection(false)?;
        let kbar = rec.kbar;
        let n1 = fit_flow_direction(&sel.deps_p)?.n1;
        let x: Vec<Components> = sel
            .dsigma
            .iter()
            .map(|s| Components::new(s.d, s.s, s.q.abs()))
            .collect();
        let y: Vec<f64> = sel.deps_p.iter().map(|e| n1.dot(e)).collect();
        // The out-of-plane part, read as the rule reads it (odd in dσ_q).
        let xq: Vec<f64> = sel.dsigma.iter().map(|s| s.q.abs()).collect();
        let zq: Vec<f64> = sel
            .dsigma
            .iter()
            .zip(&sel.deps_p)
            .map(|(s, e)| if s.q < 0.0 { -e.q } else { e.q })
            .collect();
        let k2 = fit_slope("k2", &xq, &zq)?.slope;
        let hinge_s = |g: &Components| -> f64 {
            x.iter()
                .zip(&y)
                .map(|(xi, yi)| (yi - g.dot(xi).max(0.0)).powi(2))
                .sum()
        };
        let out_s = |k: f64| -> f64 { xq.iter().zip(&zq).map(|(a, b)| (b - k * a).powi(2)).sum() };

        // Independent.
        let ind = fit_hinge_exhaustive(&x, &y, false)?;
        let independent = Fit { g: ind.g, k2 };
        // The same by the descent from its starts alone (the bootstrap's
        // fit), which can end at a local minimum.
        let descent = calib::fit_hinge(&x, &y, false, 100, None)?;
        let s_ind = hinge_s(&ind.g) + out_s(k2);

        // Tied: the out-of-plane strains as probes of the hinge along q̂,
        // which load it wherever g_q > 0, so that g_q is K2 as well.
        let mut xt = x.clone();
        let mut yt = y.clone();
        for (a, b) in xq.iter().zip(&zq) {
            xt.push(Components::new(0.0, 0.0, *a));
            yt.push(*b);
        }
        let tied_fit = fit_hinge_exhaustive(&xt, &yt, false)?;
        let tied = Fit {
            g: tied_fit.g,
            k2: tied_fit.g.q,
        };
        let s_tied = hinge_s(&tied.g) + out_s(tied.k2);

        // Magnitude of the whole plastic strain.
        let ym: Vec<f64> = sel.deps_p.iter().map(Components::norm).collect();
        let magnitude = Fit {
            g: fit_hinge_exhaustive(&x, &ym, false)?.g,
            k2,
        };

        // Zones by a threshold on the plastic strain.
        let ymax = y.iter().copied().fold(0.0_f64, f64::max);
        let mut thresholds = Vec::new();
        for f in [0.02, 0.05, 0.1, 0.2] {
            let idx: Vec<usize> = (0..y.len()).filter(|&i| y[i] > f * ymax).collect();
            if let Some(g) = least_squares(idx.iter().map(|&i| (x[i], y[i]))) {
                thresholds.push((f, idx.len(), Fit { g, k2 }));
            }
        }

        // In-plane ring and the pole.
        let in_ring: Vec<bool> = rows.iter().map(|r| r.elevation_deg == 0.0).collect();
        let pole = rows.iter().position(|r| r.elevation_deg == 90.0);
        let in_plane_pole = pole
            .and_then(|p| calib::fit_in_plane_ring(&set, &in_ring, Some(p), false).ok())
            .map(|g| Fit { g, k2 });

        // The profile of the hinge objective in g_q: g_q held at c by a
        // probe along q̂ weighted far above the others.
        let n = x.len() as f64;
        let sigma2 = ind.objective / (n - 3.0);
        let weight =
            1e4 * (y.iter().map(|v| v * v).sum::<f64>() / ind.g.q.abs().max(1e-300).powi(2)).sqrt();
        let profile = |c: f64| -> Option<(f64, f64)> {
            let mut xp = x.clone();
            let mut yp = y.clone();
            xp.push(Components::new(0.0, 0.0, weight));
            yp.push(weight * c);
            let h = fit_hinge_exhaustive(&xp, &yp, false).ok()?;
            Some((hinge_s(&h.g), h.m1.q))
        };
        let gq = ind.g.q;
        let mut inside = Vec::new();
        for k in 0..=40 {
            let c = gq * (k as f64) / 10.0;
            if let Some((s, mq)) = profile(c)
                && s - ind.objective <= 3.84 * sigma2
            {
                inside.push(mq);
            }
        }
        let (lo, hi) = inside
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &m| {
                (a.min(m), b.max(m))
            });

        println!(
            "\n### {} (η = {:.3}), {} probes\n",
            rec.name,
            rec.eta,
            sel.len()
        );
        println!("| procedure | K1·k̄ | M̂1 d̂ | M̂1 ŝ | M̂1 q̂ | K2·k̄ | K2/K1 | M̂1_q | M̂1_q/(K2/K1) |");
        println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
        println!("{}", independent.line("independent", kbar));
        println!(
            "{}",
            Fit { g: descent.g, k2 }.line("independent, descent from its starts only", kbar)
        );
        println!("{}", tied.line("tied K2 = K1·M̂1_q", kbar));
        println!("{}", magnitude.line("magnitude |dε_p|", kbar));
        for (f, count, fit) in &thresholds {
            println!(
                "{}",
                fit.line(&format!("threshold {f} ({count} probes)"), kbar)
            );
        }
        if let Some(f) = &in_plane_pole {
            println!("{}", f.line("in-plane ring + pole", kbar));
        }
        println!(
            "\nHinge objective: exhaustive search {:.6e} ({:?}), descent {:.6e} ({:?}).",
            ind.objective, ind.status, descent.objective, descent.status
        );
        println!(
            "Whole-plastic-strain least squares: independent {:.4e}, tied {:.4e} (+{:.2} % ; the out-of-plane part alone {:.4e}).",
            s_ind,
            s_tied,
            100.0 * (s_tied / s_ind - 1.0),
            out_s(k2)
        );
        let bootstrap = match row.m1_ci.map(|c| c[2]) {
            Some([a, b]) => format!("[{a:.4}, {b:.4}]"),
            None => "none".to_string(),
        };
        println!(
            "M̂1_q: bootstrap interval {bootstrap} (fits.json), profile interval [{lo:.4}, {hi:.4}] (hinge objective within 3.84·S/(n − 3) of its minimum, g_q on a grid of 0.1·g_q)."
        );
    }
    Ok(())
}
