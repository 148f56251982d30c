//! The report's figures, built as [`Figure`] descriptions from the run
//! folder's data. The pole probe (pure `dσ_q`) is marked ▲ wherever it
//! appears.
//!
//! Normalisations (written on every axis): stress increments by the nominal
//! probe size `Δσ = size·p` of the state, strain increments by `Δσ/k̄`
//! (`dε·k̄/Δσ`, so that a slope reads directly as a compliance times `k̄`),
//! components in the `(d̂, ŝ, q̂)` frame of the state's stress.

use super::plot::{
    ColourBar, ColourMap, Figure, GREY, INK, Item, Legend, Marker, Panel, padded, palette,
};
use super::tables::num;
use baselines::Model;
use plasticity::{Components, axis_angle_between};
use results::data::{Probe, RunData, StateData};
use results::reference;

/// Colour of ring `r`.
fn ring_colour(r: usize) -> super::plot::Colour {
    palette(r)
}

/// Legend text of a ring.
fn ring_label(elevation: f64) -> String {
    format!("φ = {elevation:.0}°")
}

/// The rings of the probes: `(ring, elevation, indices)` in table order.
fn rings(probes: &[Probe]) -> Vec<(usize, f64, Vec<usize>)> {
    let mut out: Vec<(usize, f64, Vec<usize>)> = Vec::new();
    for (i, p) in probes.iter().enumerate() {
        match out.iter_mut().find(|r| r.0 == p.ring) {
            Some(r) => r.2.push(i),
            None => out.push((p.ring, p.elevation, vec![i])),
        }
    }
    out.sort_by_key(|r| r.0);
    out
}

fn comp(c: &Components, k: usize) -> f64 {
    c.to_array()[k]
}

const AXES: [&str; 3] = ["d", "s", "q"];
const HATS: [&str; 3] = ["d̂", "ŝ", "q̂"];

/// An interval as text, `[lo, hi]`, or nothing.
fn ci_text(ci: Option<[f64; 2]>) -> String {
    ci.map_or(String::new(), |c| {
        format!(" [{}, {}]", num(c[0]), num(c[1]))
    })
}

/// The marker of the pole probe (pure `dσ_q`), drawn over the others in
/// every figure where it appears: its in-plane plastic strain is the
/// evidence that `M̂1` has an out-of-plane part.
fn pole_mark(pts: Vec<(f64, f64)>, labelled: bool) -> Option<Item> {
    if pts.is_empty() {
        return None;
    }
    let item = Item::points(pts, INK, Marker::Triangle).sized(7);
    Some(if labelled {
        item.labelled("pole probe (pure dσ_q)")
    } else {
        item
    })
}

/// `panel` with the pole probes' points `at(p)` marked.
fn with_pole(
    panel: Panel,
    probes: &[Probe],
    labelled: bool,
    at: impl Fn(&Probe) -> (f64, f64),
) -> Panel {
    let pts: Vec<(f64, f64)> = probes.iter().filter(|p| p.pole && p.used).map(at).collect();
    match pole_mark(pts, labelled) {
        Some(item) => panel.with(item),
        None => panel,
    }
}

/// A colour map over the values `v` (a unit range where they do not vary).
fn map_over(v: impl Iterator<Item = f64>) -> ColourMap {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return ColourMap { lo: 0.0, hi: 1.0 };
    }
    ColourMap {
        lo,
        hi: if hi > lo { hi } else { lo + 1.0 },
    }
}

/// The loading measure `M̂1:dσ/Δσ` of a probe as the rule reads it (with
/// `|dσ_q|`), for the `M̂1` of a fit row.
fn loading_measure(m1: &[f64; 3], p: &Probe) -> f64 {
    m1[0] * p.dsigma.d + m1[1] * p.dsigma.s + m1[2] * p.dsigma.q.abs()
}

/// Figure 1: η and volumetric strain against axial strain, stored states
/// marked.
pub fn loading(d: &RunData) -> Figure {
    let rows = &d.loading;
    // The rows after the last stored state are the faster continuation of
    // the curve (`loading.continue_to_strain`), drawn apart.
    let split = rows
        .iter()
        .rposition(|r| !r.stored.is_empty())
        .map_or(rows.len(), |i| i + 1);
    let l = &d.scene.loading;
    let continued = l.continue_to_strain > 0.0 && split < rows.len() && !l.curve_only;
    let split = if continued { split } else { rows.len() };
    let part = |rows: &[loading::LoadingRow], f: &dyn Fn(&loading::LoadingRow) -> f64| {
        rows.iter()
            .map(|r| (100.0 * r.axial_strain, f(r)))
            .collect::<Vec<_>>()
    };
    let curve = |f: &dyn Fn(&loading::LoadingRow) -> f64| part(&rows[..split], f);
    // Joined at the last stored state.
    let after = |f: &dyn Fn(&loading::LoadingRow) -> f64| part(&rows[split.saturating_sub(1)..], f);
    let rate = format!(
        "continued at I = {}",
        scene::keys::format_float(l.continue_inertial_number)
    );
    let stored: Vec<&loading::LoadingRow> = rows.iter().filter(|r| !r.stored.is_empty()).collect();
    let marks = |f: &dyn Fn(&loading::LoadingRow) -> f64| -> Vec<Item> {
        let mut items = vec![
            Item::points(
                stored
                    .iter()
                    .map(|r| (100.0 * r.axial_strain, f(r)))
                    .collect(),
                palette(3),
                Marker::Dot,
            )
            .sized(6)
            .labelled("stored states"),
        ];
        for r in &stored {
            items.push(Item::Text {
                at: (100.0 * r.axial_strain, f(r)),
                text: format!("  {}", r.stored),
                colour: INK,
            });
        }
        items
    };
    let eta = |r: &loading::LoadingRow| r.eta;
    let ev = |r: &loading::LoadingRow| 100.0 * r.volumetric_strain;
    let mut a = Panel::new("stress ratio", "axial strain ε_a = −ε_yy (%)", "η = q/p")
        .with(Item::line(curve(&eta), palette(0), 2).labelled("isobaric loading, p = p0"));
    if continued {
        a = a.with(Item::line(after(&eta), palette(1), 2).labelled(&rate));
    }
    for m in marks(&eta) {
        a = a.with(m);
    }
    let mut b = Panel::new(
        "volumetric strain",
        "axial strain ε_a = −ε_yy (%)",
        "ε_v = −(ε_xx + ε_yy) (%, compression > 0)",
    )
    .with(Item::line(curve(&ev), palette(0), 2));
    if continued {
        b = b.with(Item::line(after(&ev), palette(1), 2));
    }
    for m in marks(&ev) {
        b = b.with(m);
    }
    let a = a.fit_ranges(true).legend_at(Legend::LowerRight);
    let b = b.fit_ranges(true).legend_at(Legend::LowerLeft);
    Figure::grid(
        "loading",
        format!("Loading curve — scene {}", d.scene.name),
        (1, 2),
        (760, 620),
        vec![a, b],
    )
    .with_note("Strains from the compacted state (iso); η = q/p with p = −tr σ/2, q = |s|/√2.")
}

/// Figure 2: stress probes and the elastic, total and plastic responses in
/// the three coordinate planes of the frame.
pub fn envelopes(s: &StateData) -> Figure {
    let probes = s.probes();
    let rg = rings(&probes);
    let planes = [(0, 1), (1, 2), (0, 2)];
    type Pick = fn(&Probe) -> Components;
    let quantities: [(&str, &str, &str, Pick); 4] = [
        ("stress probes", "dσ_", "/Δσ", |p| p.dsigma),
        ("elastic response", "dε_e,", "·k̄/Δσ", |p| p.deps_e),
        ("total response", "dε_", "·k̄/Δσ", |p| p.deps),
        ("plastic response", "dε_p,", "·k̄/Δσ", |p| p.deps_p),
    ];
    let mut panels = Vec::new();
    for (qi, (what, sym, scale, pick)) in quantities.iter().enumerate() {
        for (pi, &(i, j)) in planes.iter().enumerate() {
            let label = |k: usize| format!("{sym}{}{scale}", AXES[k]);
            let mut panel = Panel::new(
                format!("{what}, {}–{} plane", HATS[i], HATS[j]),
                label(i),
                label(j),
            );
            for (ring, elevation, idx) in &rg {
                let pts: Vec<(f64, f64)> = idx
                    .iter()
                    .map(|&k| {
                        let c = pick(&probes[k]);
                        (comp(&c, i), comp(&c, j))
                    })
                    .collect();
                // Join each ring in the d̂–ŝ plane, where it is a loop.
                if pi == 0 && pts.len() > 2 {
                    let mut closed = pts.clone();
                    closed.push(pts[0]);
                    panel = panel.with(Item::line(closed, ring_colour(*ring), 1));
                }
                let mut item = Item::points(pts, ring_colour(*ring), Marker::Dot).sized(3);
                if qi == 0 && pi == 0 {
                    item = item.labelled(ring_label(*elevation));
                }
                panel = panel.with(item);
            }
            let bad: Vec<(f64, f64)> = probes
                .iter()
                .filter(|p| !p.converged)
                .map(|p| {
                    let c = pick(p);
                    (comp(&c, i), comp(&c, j))
                })
                .collect();
            if !bad.is_empty() {
                panel = panel.with(
                    Item::points(bad, palette(3), Marker::Cross)
                        .sized(6)
                        .labelled("not converged"),
                );
            }
            let named = qi == 0 && pi == 1;
            let panel = with_pole(panel, &probes, named, |p| {
                let c = pick(p);
                (comp(&c, i), comp(&c, j))
            });
            // The half sphere leaves the lower half of the ŝ–q̂ plane of
            // the stress probes empty: the pole's legend goes there.
            let corner = if named && probes.iter().all(|p| p.dsigma.q > -0.1) {
                Legend::LowerRight
            } else {
                Legend::UpperLeft
            };
            panels.push(panel.square_ranges().legend_at(corner));
        }
    }
    state_figure(
        s,
        "envelopes",
        "Response envelopes",
        (4, 3),
        (470, 440),
        panels,
    )
    .with_note(format!(
        "Frame (d̂, ŝ, q̂) of the state's stress; Δσ = {}·p = {}, k̄ = E·r̄ = {}; plastic = total − elastic. Rings of directions joined in the d̂–ŝ plane; ▲ the pole probe.",
        num(s.dsigma / s.record.p),
        num(s.dsigma),
        num(s.record.kbar)
    ))
}

/// Figure 3: plastic flow directions, arrows from each probe's `dσ` along
/// its `dε_p`, projected on the in-plane `d̂–ŝ` plane and on the `ŝ–q̂`
/// plane.
pub fn flow(s: &StateData) -> Figure {
    let probes = s.probes();
    let used: Vec<&Probe> = probes.iter().filter(|p| p.used).collect();
    let longest = used.iter().map(|p| p.deps_p.norm()).fold(0.0_f64, f64::max);
    let scale = if longest > 0.0 { 0.5 / longest } else { 1.0 };
    let panel = |i: usize, j: usize, title: &str| {
        let mut panel = Panel::new(
            format!("{title}: {}–{} plane", HATS[i], HATS[j]),
            format!("dσ_{}/Δσ", AXES[i]),
            format!("dσ_{}/Δσ", AXES[j]),
        );
        for (ring, elevation, idx) in rings(&probes) {
            let mine: Vec<&Probe> = idx.iter().map(|&k| &probes[k]).filter(|p| p.used).collect();
            let arrows = mine
                .iter()
                .map(|p| {
                    let a = (comp(&p.dsigma, i), comp(&p.dsigma, j));
                    let b = (
                        a.0 + scale * comp(&p.deps_p, i),
                        a.1 + scale * comp(&p.deps_p, j),
                    );
                    (a, b)
                })
                .collect();
            panel = panel
                .with(Item::Arrows {
                    arrows,
                    colour: ring_colour(ring),
                    label: Some(ring_label(elevation)),
                })
                .with(
                    Item::points(
                        mine.iter()
                            .map(|p| (comp(&p.dsigma, i), comp(&p.dsigma, j)))
                            .collect(),
                        ring_colour(ring),
                        Marker::Dot,
                    )
                    .sized(2),
                );
        }
        with_pole(panel, &probes, true, |p| {
            (comp(&p.dsigma, i), comp(&p.dsigma, j))
        })
        .square_ranges()
    };
    state_figure(
        s,
        "flow",
        "Plastic flow directions",
        (1, 2),
        (700, 680),
        vec![
            panel(0, 1, "in-plane projection"),
            panel(1, 2, "out-of-plane projection"),
        ],
    )
    .with_note(format!(
        "Arrows start at dσ/Δσ and point along dε_p; length dε_p·k̄/Δσ × {} (the longest is 0.5).",
        num(scale)
    ))
}

/// Figure 4: `α_dεp` against `α_dσ`, measured from the principal axes of
/// the state's stress, coloured by the out-of-plane stress increment.
pub fn alpha(s: &StateData) -> Figure {
    let probes = s.probes();
    let sigma = s.set.sigma;
    let used: Vec<&Probe> = probes.iter().filter(|p| p.used).collect();
    let largest = used.iter().map(|p| p.deps_p.norm()).fold(0.0_f64, f64::max);
    let pts: Vec<(f64, f64, f64, bool)> = used
        .iter()
        .filter_map(|p| {
            let a_ds = axis_angle_between(&p.tensors.0, &sigma)?;
            let a_dp = axis_angle_between(&p.tensors.1, &sigma)?;
            Some((
                a_ds.to_degrees(),
                a_dp.to_degrees(),
                p.dsigma.q,
                p.deps_p.norm() >= 0.05 * largest,
            ))
        })
        .collect();
    let (qlo, qhi) = pts
        .iter()
        .fold((0.0_f64, 0.0_f64), |(a, b), p| (a.min(p.2), b.max(p.2)));
    let map = ColourMap {
        lo: qlo,
        hi: if qhi > qlo { qhi } else { qlo + 1.0 },
    };
    let big: Vec<(f64, f64, f64)> = pts
        .iter()
        .filter(|p| p.3)
        .map(|p| (p.0, p.1, p.2))
        .collect();
    let small: Vec<(f64, f64, f64)> = pts
        .iter()
        .filter(|p| !p.3)
        .map(|p| (p.0, p.1, p.2))
        .collect();
    let panel = Panel::new(
        "principal directions of dε_p and dσ",
        "α(dσ) − α(σ) (degrees)",
        "α(dε_p) − α(σ) (degrees)",
    )
    .with(
        Item::line(vec![(-90.0, -90.0), (90.0, 90.0)], GREY, 1)
            .dashed()
            .labelled("coaxial with dσ"),
    )
    .with(
        Item::line(vec![(-90.0, 0.0), (90.0, 0.0)], INK, 1)
            .dashed()
            .labelled("coaxial with σ"),
    )
    .with(Item::Coloured {
        pts: big,
        map,
        marker: Marker::Dot,
        size: 5,
    })
    .with(Item::Coloured {
        pts: small,
        map,
        marker: Marker::Ring,
        size: 5,
    })
    .ranges((-95.0, 95.0), (-95.0, 95.0))
    .legend_at(Legend::UpperLeft);
    let pole: Vec<(f64, f64)> = used
        .iter()
        .filter(|p| p.pole)
        .filter_map(|p| {
            Some((
                axis_angle_between(&p.tensors.0, &sigma)?.to_degrees(),
                axis_angle_between(&p.tensors.1, &sigma)?.to_degrees(),
            ))
        })
        .collect();
    let panel = match pole_mark(pole, true) {
        Some(item) => panel.with(item),
        None => panel,
    };
    state_figure(
        s,
        "alpha",
        "Direction angles",
        (1, 1),
        (760, 700),
        vec![panel],
    )
    .with_colour_bar(ColourBar {
        map,
        label: "dσ_q/Δσ".into(),
    })
    .with_note("α = ½·atan2(2A_xy, A_yy − A_xx), relative to α(σ) modulo 180°; hollow: |dε_p| < 5 % of the largest.")
}

/// Figure 5: in-plane plastic strains with the fitted `N̂1` line.
pub fn in_plane(s: &StateData) -> Figure {
    let probes = s.probes();
    let m1 = Components::new(s.fit.m1[0], s.fit.m1[1], s.fit.m1[2]);
    let loading = |p: &Probe| m1.d * p.dsigma.d + m1.s * p.dsigma.s + m1.q * p.dsigma.q.abs() > 0.0;
    let pick = |f: &dyn Fn(&Probe) -> bool| -> Vec<(f64, f64)> {
        probes
            .iter()
            .filter(|p| p.used && f(p))
            .map(|p| (p.deps_p.d, p.deps_p.s))
            .collect()
    };
    let reach = probes
        .iter()
        .filter(|p| p.used)
        .map(|p| p.deps_p.d.abs().max(p.deps_p.s.abs()))
        .fold(0.0_f64, f64::max)
        .max(1e-12)
        * 1.1;
    let (nd, ns) = (s.fit.n1[0], s.fit.n1[1]);
    let panel = Panel::new(
        "in-plane plastic strain dε_p,p",
        "dε_p,d·k̄/Δσ",
        "dε_p,s·k̄/Δσ",
    )
    .with(
        Item::line(
            vec![
                (-2.0 * reach * nd, -2.0 * reach * ns),
                (2.0 * reach * nd, 2.0 * reach * ns),
            ],
            INK,
            2,
        )
        .labelled(format!("fitted N̂1 = ({}, {})", num(nd), num(ns))),
    )
    .with(Item::points(pick(&loading), palette(0), Marker::Dot).labelled("loading, M̂1:dσ > 0"))
    .with(Item::points(pick(&|p| !loading(p)), palette(1), Marker::Ring).labelled("unloading"))
    .ranges((-reach, reach), (-reach, reach))
    .legend_at(Legend::UpperLeft);
    let panel = with_pole(panel, &probes, true, |p| (p.deps_p.d, p.deps_p.s));
    state_figure(
        s,
        "in-plane",
        "In-plane plastic strains",
        (1, 1),
        (760, 720),
        vec![panel],
    )
    .with_note(format!(
        "N̂1 by total least squares; {} % of the in-plane plastic strain lies along it.",
        num(100.0 * s.fit.n1_line_fraction)
    ))
}

/// A figure of one state: file `<stem>-<state>`, title `<title> — state …
/// (η = …)`, `grid` panels of `cell` pixels.
fn state_figure(
    s: &StateData,
    stem: &str,
    title: &str,
    grid: (usize, usize),
    cell: (u32, u32),
    panels: Vec<Panel>,
) -> Figure {
    Figure::grid(
        format!("{stem}-{}", s.name()),
        format!("{title} — state {} (η = {:.3})", s.name(), s.record.eta),
        grid,
        cell,
        panels,
    )
}

/// Dashed lines through the origin with the slopes of an interval
/// `[low, high]`, over `x0..x1`.
fn with_slope_interval(panel: Panel, [lo, hi]: [f64; 2], x0: f64, x1: f64) -> Panel {
    panel
        .with(
            Item::line(vec![(x0, lo * x0), (x1, lo * x1)], GREY, 1)
                .dashed()
                .labelled("interval"),
        )
        .with(Item::line(vec![(x0, hi * x0), (x1, hi * x1)], GREY, 1).dashed())
}

/// Figure 6, the loading-mechanism plot as the source draws it: the
/// in-plane plastic strain along `N̂1` against `M̂1:dσ`, every probe coloured
/// by its out-of-plane stress increment `dσ_q` (colour bar), the hinge of
/// slope `K1`, the pole probe marked. A loading direction without an
/// out-of-plane part would leave the probes with large `dσ_q` off the
/// hinge in one direction; the colours show whether they lie on it.
pub fn k1(s: &StateData) -> Figure {
    let probes = s.probes();
    let m1 = s.fit.m1;
    let n1 = Components::new(s.fit.n1[0], s.fit.n1[1], 0.0);
    let pts: Vec<(f64, f64, f64)> = probes
        .iter()
        .filter(|p| p.used)
        .map(|p| (loading_measure(&m1, p), n1.dot(&p.deps_p), p.dsigma.q))
        .collect();
    let map = map_over(pts.iter().map(|p| p.2));
    let (x0, x1) = padded(pts.iter().map(|p| p.0), true);
    let k = s.fit.k1_kbar;
    let mut panel = Panel::new(
        format!("K1·k̄ = {}{}", num(k), ci_text(s.fit.k1_kbar_ci)),
        "M̂1:dσ/Δσ  (dσ_q taken as |dσ_q|)",
        "N̂1:dε_p·k̄/Δσ",
    )
    .with(Item::Coloured {
        pts: pts.clone(),
        map,
        marker: Marker::Dot,
        size: 5,
    })
    .with(Item::line(vec![(x0, 0.0), (0.0, 0.0), (x1, k * x1)], INK, 2).labelled("K1·N̂1·<M̂1:dσ>"));
    if let Some(ci) = s.fit.k1_kbar_ci {
        panel = with_slope_interval(panel, ci, 0.0, x1);
    }
    let panel = with_pole(panel, &probes, true, |p| {
        (loading_measure(&m1, p), n1.dot(&p.deps_p))
    });
    let (_, y1) = padded(pts.iter().map(|p| p.1).chain([k * x1]), true);
    let (y0, _) = padded(pts.iter().map(|p| p.1), true);
    let panel = panel
        .ranges((x0, x1), (y0, y1))
        .legend_at(Legend::UpperLeft);
    state_figure(
        s,
        "k1",
        "Loading mechanism",
        (1, 1),
        (800, 640),
        vec![panel],
    )
    .with_colour_bar(ColourBar {
        map,
        label: "dσ_q/Δσ".into(),
    })
    .with_note(format!(
        "M̂1 = ({}, {}, {}) in (d̂, ŝ, q̂); hinge regression R² = {}; {} of {} probes loading; colour: dσ_q/Δσ.",
        num(m1[0]),
        num(m1[1]),
        num(m1[2]),
        s.fit.r2_in_plane.map_or("–".into(), num),
        s.fit.n_loading,
        s.fit.n_used
    ))
}

/// Figure 7, as the source draws it: the out-of-plane plastic strain
/// against the out-of-plane stress increment, slope `K2`, every probe
/// coloured by its loading measure `<M̂1:dσ>` (how far it loads the first
/// mechanism), the pole probe marked.
pub fn k2(s: &StateData) -> Figure {
    let probes = s.probes();
    let m1 = s.fit.m1;
    let pts: Vec<(f64, f64, f64)> = probes
        .iter()
        .filter(|p| p.used)
        .map(|p| (p.dsigma.q, p.deps_p.q, loading_measure(&m1, p).max(0.0)))
        .collect();
    let map = map_over(pts.iter().map(|p| p.2));
    let (x0, x1) = padded(pts.iter().map(|p| p.0), true);
    let k = s.fit.k2_kbar;
    let mut panel = Panel::new(
        format!("K2·k̄ = {}{}", num(k), ci_text(s.fit.k2_kbar_ci)),
        "dσ_q/Δσ",
        "dε_p,q·k̄/Δσ",
    )
    .with(Item::Coloured {
        pts: pts.clone(),
        map,
        marker: Marker::Dot,
        size: 5,
    })
    .with(Item::line(vec![(x0, k * x0), (x1, k * x1)], INK, 2).labelled("K2·dσ_q"));
    if let Some(ci) = s.fit.k2_kbar_ci {
        panel = with_slope_interval(panel, ci, x0, x1);
    }
    let panel = with_pole(panel, &probes, true, |p| (p.dsigma.q, p.deps_p.q));
    let (y0, y1) = padded(pts.iter().map(|p| p.1).chain([k * x0, k * x1]), true);
    let panel = panel
        .ranges((x0, x1), (y0, y1))
        .legend_at(Legend::UpperLeft);
    state_figure(
        s,
        "k2",
        "Out-of-plane mechanism",
        (1, 1),
        (800, 640),
        vec![panel],
    )
    .with_colour_bar(ColourBar {
        map,
        label: "<M̂1:dσ>/Δσ".into(),
    })
    .with_note(format!(
        "Slope through the origin over all used probes; R² = {}; colour: the loading measure <M̂1:dσ>/Δσ.",
        s.fit.r2_out_of_plane.map_or("–".into(), num)
    ))
}

/// One panel per model: the predicted against the measured plastic strain
/// of every used probe, component by component in `(d̂, ŝ, q̂)`, with the
/// model's error in sample (on the probes it was fitted to) and out of
/// sample (cross-validated) from `baselines.json`.
pub fn predicted(s: &StateData) -> Figure {
    let e = 1.0 / s.strain_scale();
    let probes = s.probes();
    let used: Vec<&Probe> = probes.iter().filter(|p| p.used).collect();
    let predict = |model: Model, p: &Probe| -> Option<Components> {
        let dp = match model {
            Model::NonCoaxial => s.rule?.plastic_strain_in(&s.basis, &p.tensors.0).ok()?,
            Model::DoubleShearing => s.double_shearing?.predict_in(&s.basis, &p.tensors.1),
            rule => s
                .model_rule(rule)?
                .plastic_strain_in(&s.basis, &p.tensors.0)
                .ok()?,
        };
        Some(s.basis.components(&dp) * e)
    };
    let mut panels = Vec::new();
    let mut all: Vec<f64> = Vec::new();
    for model in Model::ALL {
        let row = s.baseline(model);
        let inside = row.and_then(|b| b.score.rms_all);
        let outside = row
            .and_then(|b| b.cross_validated)
            .and_then(|c| c.score.rms_all);
        let mut panel = Panel::new(
            format!(
                "{}: error {} in sample, {} out of sample",
                model.name(),
                inside.map_or("–".into(), num),
                outside.map_or("–".into(), num)
            ),
            "predicted dε_p ·k̄/Δσ",
            "measured dε_p ·k̄/Δσ",
        );
        let mut pole = Vec::new();
        for (k, hat) in HATS.iter().enumerate() {
            let pts: Vec<(f64, f64)> = used
                .iter()
                .filter_map(|p| Some((comp(&predict(model, p)?, k), comp(&p.deps_p, k))))
                .collect();
            all.extend(pts.iter().flat_map(|q| [q.0, q.1]));
            pole.extend(
                used.iter()
                    .filter(|p| p.pole)
                    .filter_map(|p| Some((comp(&predict(model, p)?, k), comp(&p.deps_p, k)))),
            );
            panel = panel.with(
                Item::points(pts, palette(k), Marker::Dot).labelled(format!("{hat} component")),
            );
        }
        if let Some(item) = pole_mark(pole, true) {
            panel = panel.with(item);
        }
        panels.push(panel.legend_at(Legend::UpperLeft));
    }
    // The same range on both axes of every panel, so that the diagonal is
    // the diagonal and the panels compare.
    let (lo, hi) = padded(all.into_iter(), true);
    for p in &mut panels {
        p.items.insert(
            0,
            Item::line(vec![(lo, lo), (hi, hi)], GREY, 1)
                .dashed()
                .labelled("measured = predicted"),
        );
        p.x = (lo, hi);
        p.y = (lo, hi);
    }
    state_figure(
        s,
        "predicted",
        "Predicted against measured plastic strain, per model",
        (2, 2),
        (620, 600),
        panels,
    )
    .with_note("Errors (baselines.json): relative RMS, in sample and cross-validated. Double shearing predicts the volumetric part only.")
}

/// Figure 8: `K2/K1` against η with intervals (and the two moduli).
pub fn ratio(d: &RunData) -> Figure {
    type Value = (f64, Option<[f64; 2]>);
    let bars = |f: &dyn Fn(&StateData) -> Value| -> Vec<(f64, f64, f64, f64)> {
        d.probed
            .iter()
            .map(|s| {
                let (v, ci) = f(s);
                let [lo, hi] = ci.unwrap_or([v, v]);
                (s.record.eta, v, lo, hi)
            })
            .collect()
    };
    let ratio = bars(&|s| (s.fit.k2_over_k1, s.fit.k2_over_k1_ci));
    let k1 = bars(&|s| (s.fit.k1_kbar, s.fit.k1_kbar_ci));
    let k2 = bars(&|s| (s.fit.k2_kbar, s.fit.k2_kbar_ci));
    let eta_range = padded(d.probed.iter().map(|s| s.record.eta), true);
    let with_line =
        |pts: &[(f64, f64, f64, f64)]| pts.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>();
    let a = Panel::new("significance of non-coaxiality", "stress ratio η", "K2/K1")
        .with(Item::line(with_line(&ratio), GREY, 1))
        .with(Item::ErrorBars {
            pts: ratio.clone(),
            colour: palette(0),
            label: Some("K2/K1 with interval".into()),
        });
    let a = Panel {
        x: eta_range,
        y: padded(ratio.iter().flat_map(|p| [p.1, p.2, p.3]), true),
        ..a
    };
    let b = Panel::new("plastic moduli", "stress ratio η", "K·k̄")
        .with(Item::line(with_line(&k1), GREY, 1))
        .with(Item::line(with_line(&k2), GREY, 1))
        .with(Item::ErrorBars {
            pts: k1.clone(),
            colour: palette(0),
            label: Some("K1·k̄".into()),
        })
        .with(Item::ErrorBars {
            pts: k2.clone(),
            colour: palette(1),
            label: Some("K2·k̄".into()),
        });
    let b = Panel {
        x: eta_range,
        y: padded(k1.iter().chain(&k2).flat_map(|p| [p.1, p.2, p.3]), true),
        ..b
    };
    let level = 100.0 * d.fit_options.confidence;
    Figure::grid(
        "k2-over-k1",
        "K2/K1 against the stress ratio",
        (1, 2),
        (700, 600),
        vec![a, b],
    )
    .with_note(format!(
        "Intervals: {level:.0} % bootstrap ({} resamples over probes); where absent, no bootstrap was run.",
        d.fit_options.bootstrap
    ))
}

/// The parameters of every fitted state against η with their bootstrap
/// intervals, and the published values of the source as triangles: one
/// panel per parameter of [`reference::PARAMETERS`].
pub fn source(d: &RunData) -> Figure {
    let published = &d.published;
    let mut panels = Vec::new();
    for (k, quantity) in reference::PARAMETERS.into_iter().enumerate() {
        let label = quantity.label();
        let ours: Vec<(f64, f64, f64, f64)> = d
            .probed
            .iter()
            .map(|s| {
                let (v, ci) = reference::ours(s, quantity);
                let [lo, hi] = ci.unwrap_or([v, v]);
                (s.record.eta, v, lo, hi)
            })
            .collect();
        let theirs: Vec<(f64, f64)> = published
            .state
            .iter()
            .map(|p| (p.eta, reference::published_value(p, quantity)))
            .collect();
        // One legend, in the first panel (K1 grows with η: its upper left
        // is empty).
        let first = k == 0;
        let theirs_item = Item::points(theirs.clone(), palette(1), Marker::Triangle).sized(7);
        let panel = Panel::new(label, "stress ratio η", label)
            .with(Item::ErrorBars {
                pts: ours.clone(),
                colour: palette(0),
                label: first.then(|| "this run".into()),
            })
            .with(if first {
                theirs_item.labelled(published.source.citation.clone())
            } else {
                theirs_item
            });
        let etas = ours.iter().map(|p| p.0).chain(theirs.iter().map(|p| p.0));
        let values = ours
            .iter()
            .flat_map(|p| [p.1, p.2, p.3])
            .chain(theirs.iter().map(|p| p.1));
        // Moduli from zero; directions and the anisotropy over their range.
        let from_zero = quantity.key().starts_with('k');
        panels.push(Panel {
            x: padded(etas, false),
            y: padded(values, from_zero),
            ..panel.legend_at(Legend::UpperLeft)
        });
    }
    // The moduli as ratios to the published values, where a state of this
    // run matches a published one in η: a gap of 15 % that a 0–6 scale
    // hides is plain against the line at 1.
    let mut ratios = Panel::new(
        "ours / published",
        "stress ratio η",
        "ratio to the published value",
    );
    let mut all = vec![1.0];
    let mut etas = Vec::new();
    for (k, &quantity) in reference::PARAMETERS[..3].iter().enumerate() {
        let label = quantity.label();
        let pts: Vec<(f64, f64, f64, f64)> = d
            .probed
            .iter()
            .filter_map(|s| {
                let p = published
                    .state
                    .iter()
                    .filter(|p| (p.eta - s.record.eta).abs() <= reference::ETA_TOLERANCE)
                    .min_by(|a, b| {
                        (a.eta - s.record.eta)
                            .abs()
                            .total_cmp(&(b.eta - s.record.eta).abs())
                    })?;
                let theirs = reference::published_value(p, quantity);
                let (v, ci) = reference::ours(s, quantity);
                let [lo, hi] = ci.unwrap_or([v, v]);
                // Side by side, 0.006 apart in η.
                let x = s.record.eta + 0.006 * (k as f64 - 1.0);
                Some((x, v / theirs, lo / theirs, hi / theirs))
            })
            .collect();
        all.extend(pts.iter().flat_map(|p| [p.1, p.2, p.3]));
        etas.extend(pts.iter().map(|p| p.0));
        ratios = ratios.with(Item::ErrorBars {
            pts,
            colour: palette(k),
            label: Some((*label).to_owned()),
        });
    }
    if !etas.is_empty() {
        let x = padded(etas.iter().copied(), false);
        ratios = Panel {
            x,
            y: padded(all.into_iter(), false),
            ..ratios
                .with(Item::line(vec![(x.0, 1.0), (x.1, 1.0)], GREY, 1).dashed())
                .legend_at(Legend::LowerRight)
        };
        panels.push(ratios);
    }
    let level = 100.0 * d.fit_options.confidence;
    Figure::grid(
        "source",
        format!(
            "Against the source: this run ({} discs) and {} ({} discs)",
            d.scene.packing.n, published.source.citation, published.source.discs
        ),
        (panels.len().div_ceil(3), 3),
        (520, 460),
        panels,
    )
    .with_note(format!(
        "Bars: {level:.0} % bootstrap intervals over the probes of this one packing (not the scatter between packings); triangles: the published values ({}). Last panel: the moduli over the published values, with the same intervals, at the states matched in η.",
        reference::PUBLISHED_FILE
    ))
}

/// Figure 9: DEM, the fitted rule and double shearing side by side, in the
/// plane of the double-shearing relation
/// `dε1 + dε2 = A·(dε1 − dε2)·cos 2δ`.
pub fn double_shearing(s: &StateData) -> Figure {
    let sigma = s.set.sigma;
    let e = 1.0 / s.strain_scale();
    let sides = |dp: &plasticity::Sym2| {
        baselines::principal_sides(&sigma, dp).map(|(sum, diff)| (diff * e, sum * e))
    };
    let used: Vec<_> = s.used.iter().map(|&i| s.set.samples[i]).collect();
    let dem: Vec<(f64, f64)> = used.iter().filter_map(|smp| sides(&smp.deps_p())).collect();
    let rule: Vec<(f64, f64)> = match &s.rule {
        Some(r) => used
            .iter()
            .filter_map(|smp| r.plastic_strain_in(&s.basis, &smp.dsigma).ok())
            .filter_map(|dp| sides(&dp))
            .collect(),
        None => Vec::new(),
    };
    let ds: Vec<(f64, f64)> = match &s.double_shearing {
        Some(m) => used
            .iter()
            .filter_map(|smp| sides(&m.predict_in(&s.basis, &smp.deps_p())))
            .collect(),
        None => Vec::new(),
    };
    let all = dem.iter().chain(&rule).chain(&ds);
    let x = padded(all.clone().map(|p| p.0), true);
    let y = padded(all.map(|p| p.1), true);
    let a_line = s.double_shearing.map(|m| {
        Item::line(vec![(x.0, m.a() * x.0), (x.1, m.a() * x.1)], INK, 1)
            .dashed()
            .labelled(format!(
                "dε1 + dε2 = A·(dε1 − dε2)·cos 2δ, A = {}",
                num(m.a())
            ))
    });
    let error = |model: baselines::Model| {
        s.baselines
            .iter()
            .find(|b| b.model == model)
            .and_then(|b| b.score.rms_all)
            .map_or("–".into(), num)
    };
    let xl = "(dε1 − dε2)·cos 2δ ·k̄/Δσ";
    let yl = "(dε1 + dε2) ·k̄/Δσ";
    let mut panels = vec![
        {
            let panel = Panel::new("DEM (measured dε_p)", xl, yl)
                .with(Item::points(dem.clone(), palette(0), Marker::Dot).labelled("DEM probes"));
            let pole: Vec<(f64, f64)> = s
                .probes()
                .iter()
                .filter(|p| p.used && p.pole)
                .filter_map(|p| sides(&p.tensors.1))
                .collect();
            match pole_mark(pole, true) {
                Some(item) => panel.with(item),
                None => panel,
            }
        },
        Panel::new(
            format!(
                "fitted non-coaxial rule (error {})",
                error(baselines::Model::NonCoaxial)
            ),
            xl,
            yl,
        )
        .with(
            Item::points(dem.clone(), GREY, Marker::Ring)
                .sized(3)
                .labelled("DEM"),
        )
        .with(Item::points(rule, palette(2), Marker::Dot).labelled("rule prediction")),
        Panel::new(
            format!(
                "double shearing (R² of its relation {})",
                s.baselines
                    .iter()
                    .find(|b| b.model == baselines::Model::DoubleShearing)
                    .and_then(|b| b.r2_in_plane)
                    .map_or("–".into(), num)
            ),
            xl,
            yl,
        )
        .with(
            Item::points(dem, GREY, Marker::Ring)
                .sized(3)
                .labelled("DEM"),
        )
        .with(Item::points(ds, palette(1), Marker::Dot).labelled("double-shearing prediction")),
    ];
    for p in &mut panels {
        if let Some(l) = &a_line {
            p.items.insert(0, l.clone());
        }
        p.x = x;
        p.y = y;
        p.legend = Legend::UpperLeft;
    }
    state_figure(
        s,
        "double-shearing",
        "Double-shearing comparison",
        (1, 3),
        (620, 620),
        panels,
    )
    .with_note("δ: angle from the principal axis of σ1 to that of dε1. Error of the rule: relative RMS over all probes (baselines.json). Double shearing keeps the measured deviatoric dε_p and predicts only its volumetric part, so it is judged by the R² of its relation.")
}

/// Figure 10: measured against incrementally-linear predicted plastic
/// strains (the non-linearity check).
pub fn linearity(s: &StateData) -> Figure {
    let e = 1.0 / s.strain_scale();
    let probes = s.probes();
    let m1 = Components::new(s.fit.m1[0], s.fit.m1[1], s.fit.m1[2]);
    let mut comps: [Vec<(f64, f64)>; 3] = Default::default();
    let mut dev: Vec<(f64, f64)> = Vec::new();
    if let Some(lin) = &s.linear {
        for p in probes.iter().filter(|p| p.used) {
            let pred = s.basis.components(&lin.compliance.apply(&p.tensors.0)) * e;
            for (k, c) in comps.iter_mut().enumerate() {
                c.push((comp(&pred, k), comp(&p.deps_p, k)));
            }
            let load = m1.d * p.dsigma.d + m1.s * p.dsigma.s + m1.q * p.dsigma.q.abs();
            dev.push((load, (p.deps_p - pred).norm()));
        }
    }
    let all: Vec<(f64, f64)> = comps.iter().flatten().copied().collect();
    let m = all
        .iter()
        .flat_map(|p| [p.0.abs(), p.1.abs()])
        .fold(0.0_f64, f64::max)
        .max(1e-12)
        * 1.08;
    let mut a = Panel::new(
        "measured against linear prediction",
        "C:dσ ·k̄/Δσ  (constant compliance C)",
        "measured dε_p ·k̄/Δσ",
    )
    .with(
        Item::line(vec![(-m, -m), (m, m)], INK, 1)
            .dashed()
            .labelled("measured = predicted"),
    );
    for (k, c) in comps.iter().enumerate() {
        a = a.with(
            Item::points(c.clone(), palette(k), Marker::Dot)
                .labelled(format!("{} component", HATS[k])),
        );
    }
    if let Some(lin) = &s.linear {
        let pole: Vec<(f64, f64)> = probes
            .iter()
            .filter(|p| p.used && p.pole)
            .flat_map(|p| {
                let pred = s.basis.components(&lin.compliance.apply(&p.tensors.0)) * e;
                (0..3).map(move |k| (comp(&pred, k), comp(&p.deps_p, k)))
            })
            .collect();
        if let Some(item) = pole_mark(pole, true) {
            a = a.with(item);
        }
    }
    let a = a.ranges((-m, m), (-m, m)).legend_at(Legend::UpperLeft);
    let b = Panel::new(
        "deviation from linearity",
        "M̂1:dσ/Δσ (loading measure of the fitted rule)",
        "|dε_p − C:dσ| ·k̄/Δσ",
    )
    .with(Item::points(dev, palette(3), Marker::Dot))
    .fit_ranges(true);
    let (r2, rms) = match &s.linear {
        Some(l) => (
            l.r2.map_or("–".into(), num),
            l.relative_rms.map_or("–".into(), num),
        ),
        None => ("–".into(), "–".into()),
    };
    state_figure(
        s,
        "linearity",
        "Incremental non-linearity",
        (1, 2),
        (700, 640),
        vec![a, b],
    )
    .with_note(format!(
        "C fitted to all used probes by least squares: R² = {r2}, relative RMS deviation = {rms} (fits.json: {}, {}).",
        s.fit.linear_r2.map_or("–".into(), num),
        s.fit.linear_relative_rms.map_or("–".into(), num)
    ))
}

/// Every figure of the run: the loading curve, K2/K1 and the comparison
/// with the source once, the others once per probed state.
pub fn all(d: &RunData) -> Vec<Figure> {
    let mut out = vec![loading(d)];
    if !d.probed.is_empty() {
        out.push(ratio(d));
        out.push(source(d));
    }
    for s in &d.probed {
        out.push(envelopes(s));
        out.push(flow(s));
        out.push(alpha(s));
        out.push(in_plane(s));
        out.push(k1(s));
        out.push(k2(s));
        out.push(double_shearing(s));
        out.push(linearity(s));
        out.push(predicted(s));
    }
    out
}

/// The per-state figures in report order: `(stem prefix, caption)`.
pub const PER_STATE: [(&str, &str); 9] = [
    (
        "envelopes",
        "Response envelopes: stress probes and the elastic, total and plastic responses",
    ),
    (
        "flow",
        "Plastic flow directions, in-plane and out-of-plane projections",
    ),
    ("alpha", "α(dε_p) against α(dσ), coloured by dσ_q"),
    ("in-plane", "In-plane plastic strains with the fitted N̂1"),
    (
        "k1",
        "Loading mechanism: N̂1:dε_p against M̂1:dσ coloured by dσ_q, hinge of slope K1",
    ),
    (
        "k2",
        "Out-of-plane plastic strain against dσ_q coloured by the loading measure: slope K2",
    ),
    (
        "double-shearing",
        "DEM, the fitted rule and double shearing",
    ),
    (
        "linearity",
        "Measured against incrementally-linear predicted plastic strains",
    ),
    (
        "predicted",
        "Predicted against measured plastic strain, one panel per model",
    ),
];
