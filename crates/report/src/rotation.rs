//! The report's section on the rotation of the principal stress axes: the
//! DEM path of each rotated state (`RUN/rotation/<state>.csv`) against what
//! each model predicts for the same stress path.
//!
//! Every model is the state's elastic compliance (the constant compliance
//! fitted to its elastic twins, stated in the frame of its stress so that
//! it turns with the stress) plus a flow rule in the frame of the current
//! stress, integrated with [`plasticity::path::integrate`] along the
//! *measured* stresses of the rows:
//!
//! - the calibrated rule with the parameters of the state;
//! - the calibrated rule with parameters interpolated in η between the
//!   calibrated states ([`plasticity::path::EtaTable`]; on this path η is
//!   held, so it differs from the first only by the servo's η error and the
//!   chords' midpoints);
//! - coaxial plasticity and Tsutsumi–Hashiguchi with their parameters of
//!   `baselines.json`.
//!
//! The error of a model at an angle is `|ε_model − ε_DEM|/|ε_DEM|` (tensor
//! norms) of the accumulated strain from the stored state. The
//! non-coaxiality angle of a row is the counter-clockwise angle from the
//! principal axes of the stress (at the middle of the row's step) to those
//! of the row's strain increment.

use super::plot::{Figure, GREY, INK, Item, Legend, Panel, palette};
use super::tables::{Pair, Table, full, num};
use anyhow::Result;
use plasticity::{Components, Sym2};
use results::data::RunData;
use results::rotation::*;
use std::fmt::Write as _;

/// The tables of the section: the errors in accumulated strain at each of
/// [`TABLE_ANGLES`] (`–` where the path does not reach it) with how far
/// each model holds, and the errors of the plastic part alone with those in
/// the angle of the plastic strain rate.
pub struct ErrorTables {
    /// Total strain: Markdown and the CSV of both tables.
    pub total: Pair,
    /// Plastic strain and the angle of its rate, Markdown.
    pub plastic: Table,
}

/// The [`ErrorTables`] of the rotated states (`metrics` in the same order):
/// a row per state and model.
pub fn errors(states: &[RotatedState], metrics: &[StateMetrics]) -> ErrorTables {
    let mut headers = vec!["state", "η", "model"];
    let labels: Vec<String> = TABLE_ANGLES
        .iter()
        .map(|a| format!("error at {a}°"))
        .collect();
    headers.extend(labels.iter().map(String::as_str));
    let mut plastic_headers = headers.clone();
    let psi_labels: Vec<String> = TABLE_ANGLES
        .iter()
        .map(|a| format!("Δψ(dε_p) at {a}°"))
        .collect();
    plastic_headers.extend(psi_labels.iter().map(String::as_str));
    let mut plastic = Table::new(&plastic_headers);
    headers.push("holds (≤ 20 %) up to");
    let mut md = Table::new(&headers);
    let mut csv_headers = vec!["state", "eta", "model"];
    let cols = |prefix: &str| -> Vec<String> {
        TABLE_ANGLES
            .iter()
            .map(|a| format!("{prefix}_{a}deg"))
            .collect()
    };
    let (total_cols, plastic_cols, psi_cols) = (
        cols("error"),
        cols("plastic_error"),
        cols("psi_plastic_error"),
    );
    for c in [&total_cols, &plastic_cols, &psi_cols] {
        csv_headers.extend(c.iter().map(String::as_str));
    }
    csv_headers.extend(["holds_up_to_deg", "holds_whole_path"]);
    let mut csv = Table::new(&csv_headers);
    let pct = |e: &Option<f64>| e.map_or("–".into(), |e| format!("{:.1} %", 100.0 * e));
    let deg = |e: &Option<f64>| e.map_or("–".into(), |e| format!("{e:+.1}°"));
    let full = |e: &Option<f64>| full(*e);
    for (s, m) in states.iter().zip(metrics) {
        for (p, mm) in s.predictions.iter().zip(&m.models) {
            let (up_to, whole) = holds_up_to(s, p);
            let head = vec![s.name.clone(), num(s.eta), p.model.name().to_owned()];
            let mut row = head.clone();
            row.extend(mm.total.iter().map(pct));
            row.push(if whole {
                format!("{up_to:.0}° (whole path)")
            } else {
                format!("{up_to:.0}°")
            });
            md.push(row);
            let mut row = head;
            row.extend(mm.plastic.iter().map(pct));
            row.extend(mm.psi_error_deg.iter().map(deg));
            plastic.push(row);
            let mut c = vec![
                s.name.clone(),
                format!("{}", s.eta),
                p.model.name().to_owned(),
            ];
            c.extend(mm.total.iter().map(full));
            c.extend(mm.plastic.iter().map(full));
            c.extend(mm.psi_error_deg.iter().map(full));
            c.extend([format!("{up_to}"), format!("{whole}")]);
            csv.push(c);
        }
    }
    ErrorTables {
        total: Pair {
            name: "rotation",
            md,
            csv,
        },
        plastic,
    }
}

/// The figure of one rotated state: strain paths, volumetric strain and the
/// non-coaxiality angles of the total and plastic strain increments
/// against θ, DEM and every model.
pub fn figure(s: &RotatedState) -> Figure {
    let k = 1e3;
    let dem_colour = INK;
    let dev = |e: Sym2| (k * 0.5 * (e.xx - e.yy), k * e.xy);
    let mut paths = Panel::new(
        "deviatoric strain path",
        "(ε_xx − ε_yy)/2 × 10³",
        "ε_xy × 10³",
    )
    .with(Item::line(s.rows.iter().map(|r| dev(r.eps())).collect(), dem_colour, 3).labelled("DEM"));
    let mut vol = Panel::new(
        "volumetric strain",
        "θ (°)",
        "ε_v = ε_xx + ε_yy × 10³ (dilation > 0)",
    )
    .with(
        Item::line(
            s.rows
                .iter()
                .map(|r| (r.theta_deg, k * r.eps().trace()))
                .collect(),
            dem_colour,
            3,
        )
        .labelled("DEM"),
    );
    let row_theta = |i: usize| s.rows[i].theta_deg;
    let mut psi = Panel::new(
        "non-coaxiality of dε",
        "θ (°)",
        "ψ(dε) (°, strain ahead of stress > 0)",
    )
    .with(Item::line(angles(s, |i| dem_increment(s, i)), dem_colour, 3).labelled("DEM"));
    let mut psi_p = Panel::new(
        "non-coaxiality of dε_p",
        "θ (°)",
        "ψ(dε_p) (°, strain ahead of stress > 0)",
    )
    .with(
        Item::line(angles(s, |i| dem_plastic_increment(s, i)), dem_colour, 3)
            .labelled("DEM (dε − C_e·dσ)"),
    );
    for (j, p) in s.predictions.iter().enumerate() {
        let c = palette(j);
        // The interpolated rule lies on the state's, and double shearing's
        // deviatoric part is the DEM's: dashed, so that what they cover shows.
        let dashed = |item: Item| {
            if matches!(p.model, PathModel::Interpolated | PathModel::DoubleShearing) {
                item.dashed()
            } else {
                item
            }
        };
        paths = paths.with(dashed(
            Item::line(p.points.iter().map(|q| dev(q.eps())).collect(), c, 2)
                .labelled(p.model.name()),
        ));
        vol = vol.with(dashed(Item::line(
            p.points
                .iter()
                .enumerate()
                .map(|(i, q)| (row_theta(i), k * q.eps().trace()))
                .collect(),
            c,
            2,
        )));
        psi = psi.with(dashed(Item::line(
            angles(s, |i| p.points[i].deps.total()),
            c,
            2,
        )));
        psi_p = psi_p.with(dashed(Item::line(
            angles(s, |i| p.points[i].deps.plastic),
            c,
            2,
        )));
    }
    let zero = |p: Panel| {
        let p = p.fit_ranges(true);
        let x = p.x;
        p.with(Item::line(vec![(x.0, 0.0), (x.1, 0.0)], GREY, 1))
    };
    Figure::grid(
        format!("rotation-{}", s.name),
        format!(
            "Rotation of the principal stress axes at constant p and q — state {} (η = {})",
            s.name,
            num(s.eta)
        ),
        (2, 2),
        (700, 560),
        vec![
            paths.fit_ranges(true).legend_at(Legend::UpperLeft),
            zero(vol),
            zero(psi),
            zero(psi_p),
        ],
    )
    .with_note(
        "Models integrated along the measured DEM stresses, each with the state's elastic compliance turning with the stress; ψ counter-clockwise from the stress axes.",
    )
}

/// The tables of the section.
pub struct Sections<'a> {
    /// The models' errors.
    pub errors: &'a ErrorTables,
    /// The DEM along the path.
    pub dem: &'a Pair,
    /// DEM against the rule's two mechanisms.
    pub mechanisms: &'a Pair,
    /// The re-probed states, where the run has them.
    pub reprobe: Option<&'a Pair>,
}

/// The Markdown of the section: what was run, the tables, the plain reading
/// of how far the rule holds, and the figures.
pub fn markdown(d: &RunData, states: &[RotatedState], t: &Sections<'_>, figures: bool) -> String {
    let tables = t.errors;
    let table = &tables.total;
    let mut o = String::new();
    let r = &d.scene.rotation;
    if states.is_empty() {
        if r.enabled {
            let _ = writeln!(
                o,
                "## Rotation of the principal stress axes\n\nThe scene asks for the rotation (`rotation.enabled = true`) but the run holds no rotation table of a fitted state: run `noncoax rotate {}`.\n",
                d.run.root().display()
            );
        }
        return o;
    }
    o.push_str("## Rotation of the principal stress axes\n\n");
    let _ = writeln!(
        o,
        "From each stored state, full stress control along `σ(θ) = −p·δ + q·(cos 2θ, −cos 2θ, sin 2θ)` at the state's p and q: the principal axes turn counter-clockwise{} in ramps of at most {}° at `|dσ/dt| = k̄·ε̇(I)`, I = {} (`RUN/rotation/<state>.csv`). A coaxial theory predicts no plastic strain for this path. Each model is the state's elastic compliance ({}, turning with the stress) plus its flow rule in the frame of the current stress, integrated along the measured stresses; the error is `|ε_model − ε_DEM|/|ε_DEM|` of the strain accumulated from the stored state. Double shearing is no flow rule: along the path it takes the deviatoric part of each step's DEM plastic strain as given and predicts only the volumetric part from its relation, so its angle error is zero by construction and its plastic error is that of the relation alone.\n",
        if r.back { ", and back to 0°" } else { "" },
        super::input(r.step_deg),
        super::input(r.inertial_number),
        elastic_source(d)
    );
    o.push_str("**Error in the accumulated strain**\n\n");
    o.push_str(&table.md.markdown());
    o.push('\n');
    let _ = writeln!(
        o,
        "**Error in the accumulated plastic strain, and in the angle of the plastic strain rate** (DEM: `Σ(dε − C_e·dσ)` with the state's elastic compliance; a coaxial rule predicts almost none, an error near 100 %. `Δψ = ψ_model − ψ_DEM` of the plastic strain increment summed over the last {}° before the angle, against the stress in the middle of that span; `–` where the model predicts no plastic strain)\n",
        super::input(RATE_WINDOW_DEG)
    );
    o.push_str(&tables.plastic.markdown());
    o.push('\n');
    let path = format!("tables/{}.csv", table.name);
    let _ = writeln!(o, "CSV: [{path}]({path})\n");
    o.push_str("**The DEM along the path**: the accumulated strain and its plastic part, and the non-coaxiality angles `ψ` of the strain rate and of the plastic strain rate (over the same spans; 45° is a rate purely along `q̂`)\n\n");
    o.push_str(&t.dem.md.markdown());
    let path = format!("tables/{}.csv", t.dem.name);
    let _ = writeln!(o, "\nCSV: [{path}]({path})\n");
    o.push_str("**Where the plastic strain goes: the DEM against the rule's two mechanisms.** The plastic strain of each span per unit of stress path (`Σ dε_p` in the frame `(d̂, ŝ, q̂)` of each step's stress over `Σ‖dσ‖`, times k̄). On this path `dσ` lies along `q̂`, so the calibrated rule's in-plane part (`d̂`, `ŝ`) is its mechanism 1, loaded by `M̂1·q̂·|dσ_q|` along `N̂1`, and its `q̂` part is mechanism 2, `K2·dσ_q`.\n\n");
    o.push_str(&t.mechanisms.md.markdown());
    let path = format!("tables/{}.csv", t.mechanisms.name);
    let _ = writeln!(o, "\nCSV: [{path}]({path})\n");
    if let Some(rp) = t.reprobe {
        let _ = writeln!(
            o,
            "**The state along the rotation, probed again.** At {} a copy of the rotating packing was relaxed at its stress (as a stored state is) and probed in {}×{} directions{}, beside the stored state itself at 0° in the same directions (`RUN/rotation/at<angle>/`, each an ordinary run folder). Each is fitted in the frame of its own stress, so an unchanged material gives ratios of 1 and angles of 0.\n",
            r.reprobe_deg
                .iter()
                .map(|a| format!("{}°", super::input(*a)))
                .collect::<Vec<_>>()
                .join(" and "),
            r.reprobe_rings,
            r.reprobe_per_ring,
            if d.scene.probes.pole {
                " and the pole"
            } else {
                ""
            }
        );
        o.push_str(&rp.md.markdown());
        let path = format!("tables/{}.csv", rp.name);
        let _ = writeln!(o, "\nCSV: [{path}]({path})\n");
    }
    o.push_str("On this path η is held, so the η-interpolated parameters are those of the state up to the servo's error in η: the two rows differ only there.\n\n");
    for s in states {
        let Some(state) = s.predictions.iter().find(|p| p.model == PathModel::State) else {
            continue;
        };
        let (up_to, whole) = holds_up_to(s, state);
        let end = s.rows.iter().map(|r| r.theta_deg).fold(0.0, f64::max);
        let verdict = if whole {
            format!(
                "the rule calibrated at this state keeps the accumulated strain within {:.0} % of DEM over the whole outward path (to {end:.0}°)",
                100.0 * HOLDS_WITHIN
            )
        } else if up_to == 0.0 {
            format!(
                "the rule calibrated at this state is off by more than {:.0} % from the first step",
                100.0 * HOLDS_WITHIN
            )
        } else {
            format!(
                "the rule calibrated at this state holds within {:.0} % up to θ = {up_to:.0}° and not beyond",
                100.0 * HOLDS_WITHIN
            )
        };
        let coax = s
            .predictions
            .iter()
            .find(|p| p.model == PathModel::Coaxial)
            .map(|p| holds_up_to(s, p));
        let compare = coax
            .map(|(c, w)| {
                let how = if w {
                    "over the whole path".to_owned()
                } else if c == 0.0 {
                    "not even over the first step".to_owned()
                } else {
                    format!("up to {c:.0}°")
                };
                format!("; coaxial plasticity holds {how}")
            })
            .unwrap_or_default();
        // The plastic part at the farthest angle of the table reached.
        let dem_p = dem_plastic(s);
        let far = TABLE_ANGLES
            .iter()
            .rev()
            .find_map(|&a| row_at(&s.rows, a).map(|i| (a, i)));
        let plastic = far
            .map(|(a, i)| {
                let of = |m: PathModel| {
                    s.predictions
                        .iter()
                        .find(|p| p.model == m)
                        .and_then(|p| plastic_error(&dem_p, p, i))
                        .map_or("–".to_owned(), |e| format!("{:.0} %", 100.0 * e))
                };
                let dem = s.rows[i].eps().norm();
                let elastic = if dem > 0.0 {
                    format!(
                        "; the elastic strain, the same in every model, is {:.0} % of the DEM strain there",
                        100.0 * state.points[i].eps_elastic.norm() / dem
                    )
                } else {
                    String::new()
                };
                format!(
                    " Its plastic part alone is off by {} at {a:.0}° (Tsutsumi–Hashiguchi {}, coaxial {}){elastic}.",
                    of(PathModel::State),
                    of(PathModel::Hashiguchi),
                    of(PathModel::Coaxial)
                )
            })
            .unwrap_or_default();
        let lag = s
            .rows
            .iter()
            .map(|r| r.theta_deg - r.fabric_axis_deg)
            .fold(0.0_f64, |m, v| if v.abs() > m.abs() { v } else { m });
        let a0 = s.rows[0].anisotropy;
        let a_end = s.rows.last().map_or(a0, |r| r.anisotropy);
        let (a_min, a_max) = s.rows.iter().fold((a0, a0), |(lo, hi), r| {
            (lo.min(r.anisotropy), hi.max(r.anisotropy))
        });
        let _ = writeln!(
            o,
            "- State {} (η = {}): {verdict}{compare}.{plastic} Along the path the fabric's axis lags the stress's by up to {:.1}° (negative: ahead) and its anisotropy goes from {} to {} (between {} and {} on the way).",
            s.name,
            num(s.eta),
            lag,
            num(a0),
            num(a_end),
            num(a_min),
            num(a_max)
        );
    }
    o.push_str("\nAn incremental rule calibrated at one state describes increments from that state. As the axes turn, the fabric turns behind them and changes, so the assembly leaves the state that was probed: where the rule stops holding measures how far one state's probes reach along this path.\n\n");
    for s in states {
        super::figure(
            &mut o,
            figures,
            &format!("rotation-{}", s.name),
            &format!(
                "State {}: strain paths, volumetric strain and non-coaxiality against θ, DEM and the models",
                s.name
            ),
        );
    }
    o
}

/// The DEM along the path at the angles of the table (`tables/rotation-dem.csv`).
pub fn dem_table(metrics: &[StateMetrics]) -> Pair {
    let mut md = Table::new(&[
        "state",
        "η",
        "θ",
        "|ε| × 10³",
        "|ε_p| × 10³",
        "|ε_p|/|ε|",
        "ψ(dε)",
        "ψ(dε_p)",
    ]);
    let mut csv = Table::new(&[
        "state",
        "eta",
        "theta_deg",
        "eps_xx",
        "eps_yy",
        "eps_xy",
        "eps_p_xx",
        "eps_p_yy",
        "eps_p_xy",
        "psi_deg",
        "psi_plastic_deg",
    ]);
    let deg = |x: Option<f64>| x.map_or("–".into(), |v| format!("{v:.1}°"));
    for m in metrics {
        for d in m.dem.iter().flatten() {
            let n = d.eps.norm();
            md.push(vec![
                m.name.clone(),
                num(m.eta),
                format!("{:.0}°", d.theta),
                format!("{:.3}", 1e3 * n),
                format!("{:.3}", 1e3 * d.eps_plastic.norm()),
                if n > 0.0 {
                    format!("{:.2}", d.eps_plastic.norm() / n)
                } else {
                    "–".into()
                },
                deg(d.psi_deg),
                deg(d.psi_plastic_deg),
            ]);
            csv.push(vec![
                m.name.clone(),
                format!("{}", m.eta),
                format!("{}", d.theta),
                format!("{}", d.eps.xx),
                format!("{}", d.eps.yy),
                format!("{}", d.eps.xy),
                format!("{}", d.eps_plastic.xx),
                format!("{}", d.eps_plastic.yy),
                format!("{}", d.eps_plastic.xy),
                full(d.psi_deg),
                full(d.psi_plastic_deg),
            ]);
        }
    }
    Pair {
        name: "rotation-dem",
        md,
        csv,
    }
}

/// The plastic strain per unit of stress path of each span, DEM against
/// the calibrated rule's two mechanisms (`tables/rotation-mechanisms.csv`).
pub fn mechanisms_table(metrics: &[StateMetrics]) -> Pair {
    let mut md = Table::new(&[
        "state",
        "η",
        "span",
        "DEM d̂",
        "DEM ŝ",
        "DEM q̂",
        "rule d̂ (mech. 1)",
        "rule ŝ (mech. 1)",
        "rule q̂ (mech. 2)",
        "double shearing d̂ (A·DEM ŝ)",
    ]);
    let mut csv = Table::new(&[
        "state",
        "eta",
        "from_deg",
        "to_deg",
        "dem_d",
        "dem_s",
        "dem_q",
        "rule_d",
        "rule_s",
        "rule_q",
        "double_shearing_d",
    ]);
    let f = |x: f64| format!("{x:.3}");
    for m in metrics {
        for sp in &m.spans {
            let r = sp.rule;
            let rc = |g: fn(&Components) -> f64| r.map_or("–".into(), |c| f(g(&c)));
            let rf = |g: fn(&Components) -> f64| r.map_or(String::new(), |c| format!("{}", g(&c)));
            md.push(vec![
                m.name.clone(),
                num(m.eta),
                format!("{:.0}–{:.0}°", sp.from, sp.to),
                f(sp.dem.d),
                f(sp.dem.s),
                f(sp.dem.q),
                rc(|c| c.d),
                rc(|c| c.s),
                rc(|c| c.q),
                sp.double_shearing.map_or("–".into(), |c| f(c.d)),
            ]);
            csv.push(vec![
                m.name.clone(),
                format!("{}", m.eta),
                format!("{}", sp.from),
                format!("{}", sp.to),
                format!("{}", sp.dem.d),
                format!("{}", sp.dem.s),
                format!("{}", sp.dem.q),
                rf(|c| c.d),
                rf(|c| c.s),
                rf(|c| c.q),
                sp.double_shearing
                    .map_or(String::new(), |c| format!("{}", c.d)),
            ]);
        }
    }
    Pair {
        name: "rotation-mechanisms",
        md,
        csv,
    }
}

/// The table of the re-probed states (`tables/rotation-reprobe.csv`).
pub fn reprobe_table(rows: &[Reprobed]) -> Pair {
    let mut md = Table::new(&[
        "state",
        "θ",
        "η",
        "z (w/o rattlers)",
        "a",
        "K1·k̄",
        "K2·k̄",
        "M̂1 (d, s, q)",
        "N̂1 (d, s)",
        "K1/K1(0°)",
        "K2/K2(0°)",
        "∠M̂1, M̂1(0°)",
        "∠N̂1, N̂1(0°)",
    ]);
    let mut csv = Table::new(&[
        "state",
        "theta_deg",
        "eta",
        "coordination_no_rattlers",
        "anisotropy",
        "k1_kbar",
        "k2_kbar",
        "m1_d",
        "m1_s",
        "m1_q",
        "n1_d",
        "n1_s",
        "k1_ratio",
        "k2_ratio",
        "m1_angle_deg",
        "n1_angle_deg",
        "fit_error",
    ]);
    for r in rows {
        let zero = rows
            .iter()
            .find(|z| z.angle == 0.0 && z.record.name == r.record.name);
        let dr = zero.and_then(|z| drift(r, z));
        let head = vec![
            r.record.name.clone(),
            format!("{}°", super::input(r.angle)),
            num(r.record.eta),
            format!("{:.3}", r.record.coordination_no_rattlers),
            format!("{:.3}", r.record.anisotropy),
        ];
        let mut m = head;
        let mut c = vec![
            r.record.name.clone(),
            format!("{}", r.angle),
            format!("{}", r.record.eta),
            format!("{}", r.record.coordination_no_rattlers),
            format!("{}", r.record.anisotropy),
        ];
        match &r.fit {
            Ok(f) => {
                m.extend([
                    num(f.k1_kbar),
                    num(f.k2_kbar),
                    format!("({:.3}, {:.3}, {:.3})", f.m1[0], f.m1[1], f.m1[2]),
                    format!("({:.3}, {:.3})", f.n1[0], f.n1[1]),
                ]);
                c.extend(
                    [
                        f.k1_kbar, f.k2_kbar, f.m1[0], f.m1[1], f.m1[2], f.n1[0], f.n1[1],
                    ]
                    .map(|v| format!("{v}")),
                );
            }
            Err(_) => {
                m.extend(["–".into(), "–".into(), "–".into(), "–".into()]);
                c.extend(std::iter::repeat_n(String::new(), 7));
            }
        }
        match dr {
            Some([k1, k2, am, an]) => {
                m.extend([
                    format!("{k1:.3}"),
                    format!("{k2:.3}"),
                    format!("{am:.1}°"),
                    format!("{an:.1}°"),
                ]);
                c.extend([k1, k2, am, an].map(|v| format!("{v}")));
            }
            None => {
                m.extend(std::iter::repeat_n("–".to_owned(), 4));
                c.extend(std::iter::repeat_n(String::new(), 4));
            }
        }
        c.push(r.fit.as_ref().err().cloned().unwrap_or_default());
        md.push(m);
        csv.push(c);
    }
    Pair {
        name: "rotation-reprobe",
        md,
        csv,
    }
}

/// `mean ± std` of `v` with its count, `–` where it is empty; `scale` and
/// `unit` shape each number.
fn mean_std(v: &[f64], scale: f64, digits: usize, unit: &str) -> String {
    show_mean_std(
        results::stats::mean(v),
        results::stats::std(v),
        scale,
        digits,
        unit,
    )
}

/// [`mean_std`] of angles of axes ([`axial_mean_std`]), in degrees.
fn axial_text(v: &[f64]) -> String {
    let (m, s) = axial_mean_std(v);
    show_mean_std(m, s, 1.0, 1, "°")
}

fn show_mean_std(
    mean: Option<f64>,
    std: Option<f64>,
    scale: f64,
    digits: usize,
    unit: &str,
) -> String {
    match (mean, std) {
        (Some(m), Some(s)) => format!(
            "{:.*}{unit} ± {:.*}{unit}",
            digits,
            scale * m,
            digits,
            scale * s
        ),
        (Some(m), None) => format!("{:.*}{unit}", digits, scale * m),
        _ => "–".into(),
    }
}

/// The rotation over the members of an ensemble: the per-seed quantities of
/// [`metrics`] and [`reprobed`], as mean ± standard deviation over the
/// seeds that have them (the scatter between packings).
pub struct EnsembleRotation {
    /// Errors of each model: plastic strain and the angle of its rate.
    pub errors: Pair,
    /// The DEM along the path.
    pub dem: Pair,
    /// DEM against the rule's two mechanisms.
    pub mechanisms: Pair,
    /// The drift of the re-probed parameters, where the members have them.
    pub reprobe: Option<Pair>,
    /// Seeds with a rotation.
    pub seeds: Vec<u64>,
    /// The strain paths of every seed, DEM against the calibrated rule.
    pub figure: Figure,
}

/// The strain paths of every seed's rotated states: per state, the
/// deviatoric part of the accumulated strain (top) and of its plastic part
/// (bottom), DEM against the rule calibrated at the state.
fn ensemble_figure(per_seed: &[Vec<RotatedState>]) -> Figure {
    let k = 1e3;
    let dev = |e: Sym2| (k * 0.5 * (e.xx - e.yy), k * e.xy);
    let names: Vec<(String, f64)> = per_seed[0]
        .iter()
        .map(|s| (s.name.clone(), s.eta))
        .collect();
    let mut total = Vec::new();
    let mut plastic = Vec::new();
    for (name, eta) in &names {
        let title = |what: &str| format!("{what}, {name} (η = {})", num(*eta));
        let mut t = Panel::new(title("strain"), "(ε_xx − ε_yy)/2 × 10³", "ε_xy × 10³");
        let mut p = Panel::new(
            title("plastic strain"),
            "(ε_p,xx − ε_p,yy)/2 × 10³",
            "ε_p,xy × 10³",
        );
        for (j, seed) in per_seed.iter().enumerate() {
            let Some(s) = seed.iter().find(|s| &s.name == name) else {
                continue;
            };
            let first = j == 0;
            let label = |item: Item, text: &str| if first { item.labelled(text) } else { item };
            t = t.with(label(
                Item::line(s.rows.iter().map(|r| dev(r.eps())).collect(), INK, 2),
                "DEM",
            ));
            p = p.with(label(
                Item::line(dem_plastic(s).into_iter().map(dev).collect(), INK, 2),
                "DEM (ε − Σ C_e·dσ)",
            ));
            for (c, model) in [(0, PathModel::State), (3, PathModel::Hashiguchi)] {
                if let Some(pr) = s.predictions.iter().find(|x| x.model == model) {
                    let colour = palette(c);
                    t = t.with(label(
                        Item::line(pr.points.iter().map(|q| dev(q.eps())).collect(), colour, 1)
                            .dashed(),
                        model.name(),
                    ));
                    p = p.with(label(
                        Item::line(
                            pr.points.iter().map(|q| dev(q.eps_plastic)).collect(),
                            colour,
                            1,
                        )
                        .dashed(),
                        model.name(),
                    ));
                }
            }
        }
        total.push(t.fit_ranges(true).legend_at(Legend::UpperLeft));
        plastic.push(p.fit_ranges(true).legend_at(Legend::UpperLeft));
    }
    let cols = total.len();
    total.extend(plastic);
    Figure::grid(
        "ensemble-rotation".to_owned(),
        format!(
            "Rotation of the stress axes at constant p and q: {} seeds, DEM and models",
            per_seed.len()
        ),
        (2, cols),
        (560, 480),
        total,
    )
    .with_note("Dashed: the models integrated along each seed's measured stresses, with its state's elastic compliance turning with the stress.")
}

/// [`EnsembleRotation`] of the members `(seed, run data)`; `None` where no
/// member has a rotation.
pub fn ensemble(members: &[(u64, RunData)]) -> Result<Option<EnsembleRotation>> {
    let mut per: Vec<(u64, Vec<StateMetrics>, Vec<Reprobed>)> = Vec::new();
    let mut rotated = Vec::new();
    for (seed, d) in members {
        let states = load(d)?;
        if states.is_empty() {
            continue;
        }
        per.push((*seed, states.iter().map(metrics).collect(), reprobed(d)?));
        rotated.push(states);
    }
    if per.is_empty() {
        return Ok(None);
    }
    let figure = ensemble_figure(&rotated);
    let names: Vec<(String, f64)> = per[0].1.iter().map(|m| (m.name.clone(), m.eta)).collect();
    let of = |name: &str| -> Vec<&StateMetrics> {
        per.iter()
            .filter_map(|(_, ms, _)| ms.iter().find(|m| m.name == name))
            .collect()
    };
    let values = |v: Vec<Option<f64>>| -> Vec<f64> { v.into_iter().flatten().collect() };
    let cols = |prefix: &str| -> Vec<String> {
        TABLE_ANGLES
            .iter()
            .map(|a| format!("{prefix} at {a}°"))
            .collect()
    };
    let (pe, pa) = (cols("error"), cols("Δψ(dε_p)"));
    let mut h = vec!["state", "model", "seeds"];
    h.extend(pe.iter().map(String::as_str));
    h.extend(pa.iter().map(String::as_str));
    let mut md = Table::new(&h);
    let mut ch = vec![
        "state".to_owned(),
        "eta".into(),
        "model".into(),
        "seeds".into(),
    ];
    for what in ["plastic_error", "psi_plastic_error", "error"] {
        for a in TABLE_ANGLES {
            ch.push(format!("{what}_{a}deg_mean"));
            ch.push(format!("{what}_{a}deg_std"));
        }
    }
    let mut csv = Table::new(&ch.iter().map(String::as_str).collect::<Vec<_>>());
    let full = |v: &[f64]| -> [String; 2] {
        [full(results::stats::mean(v)), full(results::stats::std(v))]
    };
    for (name, eta) in &names {
        let ms = of(name);
        for model in PathModel::ALL {
            let mm: Vec<&ModelMetrics> = ms
                .iter()
                .filter_map(|m| m.models.iter().find(|x| x.model == model))
                .collect();
            if mm.is_empty() {
                continue;
            }
            let at = |k: usize, f: fn(&ModelMetrics) -> &Vec<Option<f64>>| {
                values(mm.iter().map(|m| f(m)[k]).collect())
            };
            let mut row = vec![name.clone(), model.name().into(), mm.len().to_string()];
            for k in 0..TABLE_ANGLES.len() {
                row.push(mean_std(&at(k, |m| &m.plastic), 100.0, 0, " %"));
            }
            for k in 0..TABLE_ANGLES.len() {
                row.push(axial_text(&at(k, |m| &m.psi_error_deg)));
            }
            md.push(row);
            let mut c = vec![
                name.clone(),
                format!("{eta}"),
                model.name().into(),
                mm.len().to_string(),
            ];
            for f in [
                (|m: &ModelMetrics| &m.plastic) as fn(&ModelMetrics) -> &Vec<Option<f64>>,
                |m| &m.psi_error_deg,
                |m| &m.total,
            ] {
                for k in 0..TABLE_ANGLES.len() {
                    c.extend(full(&at(k, f)));
                }
            }
            csv.push(c);
        }
    }
    let errors = Pair {
        name: "ensemble-rotation",
        md,
        csv,
    };

    let mut md = Table::new(&["state", "θ", "|ε_p|/|ε|", "|ε_p| × 10³", "ψ(dε)", "ψ(dε_p)"]);
    let mut csv = Table::new(&[
        "state",
        "theta_deg",
        "plastic_fraction_mean",
        "plastic_fraction_std",
        "eps_p_norm_mean",
        "eps_p_norm_std",
        "psi_mean_deg",
        "psi_std_deg",
        "psi_plastic_mean_deg",
        "psi_plastic_std_deg",
    ]);
    for (name, _) in &names {
        let ms = of(name);
        for (k, a) in TABLE_ANGLES.iter().enumerate() {
            let ds: Vec<&DemAt> = ms.iter().filter_map(|m| m.dem[k].as_ref()).collect();
            if ds.is_empty() {
                continue;
            }
            let frac: Vec<f64> = ds
                .iter()
                .filter(|d| d.eps.norm() > 0.0)
                .map(|d| d.eps_plastic.norm() / d.eps.norm())
                .collect();
            let np: Vec<f64> = ds.iter().map(|d| d.eps_plastic.norm()).collect();
            let psi = values(ds.iter().map(|d| d.psi_deg).collect());
            let psi_p = values(ds.iter().map(|d| d.psi_plastic_deg).collect());
            md.push(vec![
                name.clone(),
                format!("{a}°"),
                mean_std(&frac, 1.0, 2, ""),
                mean_std(&np, 1e3, 3, ""),
                axial_text(&psi),
                axial_text(&psi_p),
            ]);
            let mut c = vec![name.clone(), format!("{a}")];
            for v in [&frac, &np] {
                c.extend(full(v));
            }
            for v in [&psi, &psi_p] {
                let (m, s) = axial_mean_std(v);
                c.extend([m, s].map(super::tables::full));
            }
            csv.push(c);
        }
    }
    let dem = Pair {
        name: "ensemble-rotation-dem",
        md,
        csv,
    };

    let mut md = Table::new(&[
        "state",
        "span",
        "DEM ŝ",
        "rule ŝ (mech. 1)",
        "DEM q̂",
        "rule q̂ (mech. 2)",
        "DEM q̂ / rule q̂",
        "DEM d̂",
        "double shearing d̂",
    ]);
    let mut csv = Table::new(&[
        "state",
        "from_deg",
        "to_deg",
        "dem_s_mean",
        "dem_s_std",
        "rule_s_mean",
        "rule_s_std",
        "dem_q_mean",
        "dem_q_std",
        "rule_q_mean",
        "rule_q_std",
        "q_ratio_mean",
        "q_ratio_std",
        "dem_d_mean",
        "dem_d_std",
        "double_shearing_d_mean",
        "double_shearing_d_std",
    ]);
    for (name, _) in &names {
        let ms = of(name);
        for k in 0..ms[0].spans.len() {
            let sp: Vec<&Span> = ms.iter().filter_map(|m| m.spans.get(k)).collect();
            let pick = |f: fn(&Components) -> f64, rule: bool| -> Vec<f64> {
                sp.iter()
                    .filter_map(|s| {
                        if rule {
                            s.rule.map(|c| f(&c))
                        } else {
                            Some(f(&s.dem))
                        }
                    })
                    .collect()
            };
            let ratio: Vec<f64> = sp
                .iter()
                .filter_map(|s| s.rule.filter(|r| r.q != 0.0).map(|r| s.dem.q / r.q))
                .collect();
            let (ds, rs, dq, rq) = (
                pick(|c| c.s, false),
                pick(|c| c.s, true),
                pick(|c| c.q, false),
                pick(|c| c.q, true),
            );
            let dd = pick(|c| c.d, false);
            let shd: Vec<f64> = sp
                .iter()
                .filter_map(|s| s.double_shearing.map(|c| c.d))
                .collect();
            md.push(vec![
                name.clone(),
                format!("{:.0}–{:.0}°", sp[0].from, sp[0].to),
                mean_std(&ds, 1.0, 3, ""),
                mean_std(&rs, 1.0, 3, ""),
                mean_std(&dq, 1.0, 3, ""),
                mean_std(&rq, 1.0, 3, ""),
                mean_std(&ratio, 1.0, 2, ""),
                mean_std(&dd, 1.0, 3, ""),
                mean_std(&shd, 1.0, 3, ""),
            ]);
            let mut c = vec![
                name.clone(),
                format!("{}", sp[0].from),
                format!("{}", sp[0].to),
            ];
            for v in [&ds, &rs, &dq, &rq, &ratio, &dd, &shd] {
                c.extend(full(v));
            }
            csv.push(c);
        }
    }
    let mechanisms = Pair {
        name: "ensemble-rotation-mechanisms",
        md,
        csv,
    };

    let with_reprobe: Vec<&Vec<Reprobed>> = per
        .iter()
        .map(|(_, _, r)| r)
        .filter(|r| !r.is_empty())
        .collect();
    let reprobe = (!with_reprobe.is_empty()).then(|| {
        let mut md = Table::new(&[
            "state",
            "θ",
            "seeds",
            "a",
            "K1/K1(0°)",
            "K2/K2(0°)",
            "∠M̂1, M̂1(0°)",
            "∠N̂1, N̂1(0°)",
        ]);
        let mut csv = Table::new(&[
            "state",
            "theta_deg",
            "seeds",
            "anisotropy_mean",
            "anisotropy_std",
            "k1_ratio_mean",
            "k1_ratio_std",
            "k2_ratio_mean",
            "k2_ratio_std",
            "m1_angle_mean_deg",
            "m1_angle_std_deg",
            "n1_angle_mean_deg",
            "n1_angle_std_deg",
        ]);
        let mut keys: Vec<(String, f64)> = Vec::new();
        for r in with_reprobe[0] {
            keys.push((r.record.name.clone(), r.angle));
        }
        for (name, angle) in keys {
            let mut drifts = Vec::new();
            let mut aniso = Vec::new();
            for rows in &with_reprobe {
                let find = |a: f64| rows.iter().find(|r| r.record.name == name && r.angle == a);
                if let (Some(at), Some(zero)) = (find(angle), find(0.0)) {
                    aniso.push(at.record.anisotropy);
                    if let Some(dr) = drift(at, zero) {
                        drifts.push(dr);
                    }
                }
            }
            let col = |k: usize| -> Vec<f64> { drifts.iter().map(|d| d[k]).collect() };
            md.push(vec![
                name.clone(),
                format!("{}°", super::input(angle)),
                drifts.len().to_string(),
                mean_std(&aniso, 1.0, 3, ""),
                mean_std(&col(0), 1.0, 3, ""),
                mean_std(&col(1), 1.0, 3, ""),
                mean_std(&col(2), 1.0, 1, "°"),
                mean_std(&col(3), 1.0, 1, "°"),
            ]);
            let mut c = vec![name.clone(), format!("{angle}"), drifts.len().to_string()];
            c.extend(full(&aniso));
            for k in 0..4 {
                c.extend(full(&col(k)));
            }
            csv.push(c);
        }
        Pair {
            name: "ensemble-rotation-reprobe",
            md,
            csv,
        }
    });
    Ok(Some(EnsembleRotation {
        errors,
        dem,
        mechanisms,
        reprobe,
        seeds: per.iter().map(|(s, _, _)| *s).collect(),
        figure,
    }))
}
