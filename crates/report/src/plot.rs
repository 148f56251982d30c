//! Figures as data, drawn with plotters to PNG and SVG.
//!
//! A [`Figure`] is a grid of [`Panel`]s, each a list of [`Item`]s in data
//! coordinates. The figure modules build them from the run folder; this
//! module owns everything that touches plotters, so the same description is
//! drawn identically by the bitmap and the SVG backends.
//!
//! Text is laid out with an embedded font (DejaVu Sans, registered once with
//! plotters' `ab_glyph` support), so figures render the same on a machine
//! without system fonts.

use anyhow::{Context, Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The font family every text uses.
const FONT: &str = "DejaVu Sans";

/// The font list an SVG names: the embedded font first (the PNG's), then
/// the one it derives from, with the same metrics, then a generic family.
const SVG_FONTS: &str = "DejaVu Sans, Bitstream Vera Sans, Verdana, sans-serif";

/// Register the embedded font with plotters (once per process).
pub fn register_fonts() -> Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        let regular =
            plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
                .is_ok();
        let bold =
            plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok();
        regular && bold
    });
    if ok {
        Ok(())
    } else {
        Err(anyhow!("the embedded figure font could not be read"))
    }
}

/// An RGB colour.
pub type Colour = RGBColor;

/// Ten well-separated colours (Tableau 10).
pub const PALETTE: [Colour; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour `i` of [`PALETTE`] (cycling).
pub fn palette(i: usize) -> Colour {
    PALETTE[i % PALETTE.len()]
}

/// Grey for reference lines and background data.
pub const GREY: Colour = RGBColor(160, 160, 160);
/// Near-black for model lines.
pub const INK: Colour = RGBColor(30, 30, 30);

/// A sequential colour map (viridis, piecewise linear through its key
/// colours) over `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColourMap {
    /// Value of the first colour.
    pub lo: f64,
    /// Value of the last colour.
    pub hi: f64,
}

impl ColourMap {
    const KEYS: [(u8, u8, u8); 6] = [
        (68, 1, 84),
        (65, 68, 135),
        (42, 120, 142),
        (34, 168, 132),
        (122, 209, 81),
        (253, 231, 37),
    ];

    /// The colour of `v` (clamped to the range).
    pub fn colour(&self, v: f64) -> Colour {
        let span = self.hi - self.lo;
        let t = if span > 0.0 && v.is_finite() {
            ((v - self.lo) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let x = t * (Self::KEYS.len() - 1) as f64;
        let i = (x.floor() as usize).min(Self::KEYS.len() - 2);
        let f = x - i as f64;
        let (a, b) = (Self::KEYS[i], Self::KEYS[i + 1]);
        let mix = |p: u8, q: u8| (f64::from(p) + f * (f64::from(q) - f64::from(p))).round() as u8;
        RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
    }
}

/// Marker shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Filled circle.
    Dot,
    /// Hollow circle.
    Ring,
    /// Diagonal cross.
    Cross,
    /// Filled triangle.
    Triangle,
}

/// Something drawn in a panel, in data coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// Markers of one colour.
    Points {
        /// Positions.
        pts: Vec<(f64, f64)>,
        /// Colour.
        colour: Colour,
        /// Shape.
        marker: Marker,
        /// Size in pixels.
        size: u32,
        /// Legend entry.
        label: Option<String>,
    },
    /// Markers coloured by a value through a colour map.
    Coloured {
        /// Positions and values.
        pts: Vec<(f64, f64, f64)>,
        /// The map.
        map: ColourMap,
        /// Shape.
        marker: Marker,
        /// Size in pixels.
        size: u32,
    },
    /// A polyline.
    Line {
        /// Vertices.
        pts: Vec<(f64, f64)>,
        /// Colour.
        colour: Colour,
        /// Width in pixels.
        width: u32,
        /// Dashed.
        dashed: bool,
        /// Legend entry.
        label: Option<String>,
    },
    /// Arrows from a start to an end point.
    Arrows {
        /// `(start, end)` pairs.
        arrows: Vec<((f64, f64), (f64, f64))>,
        /// Colour.
        colour: Colour,
        /// Legend entry.
        label: Option<String>,
    },
    /// Points with vertical error bars `(x, y, low, high)`.
    ErrorBars {
        /// Points and intervals.
        pts: Vec<(f64, f64, f64, f64)>,
        /// Colour.
        colour: Colour,
        /// Legend entry.
        label: Option<String>,
    },
    /// A text at a data position.
    Text {
        /// Position of its top-left corner.
        at: (f64, f64),
        /// The text.
        text: String,
        /// Colour.
        colour: Colour,
    },
}

impl Item {
    /// Markers without a legend entry.
    pub fn points(pts: Vec<(f64, f64)>, colour: Colour, marker: Marker) -> Item {
        Item::Points {
            pts,
            colour,
            marker,
            size: 4,
            label: None,
        }
    }

    /// A solid line without a legend entry.
    pub fn line(pts: Vec<(f64, f64)>, colour: Colour, width: u32) -> Item {
        Item::Line {
            pts,
            colour,
            width,
            dashed: false,
            label: None,
        }
    }

    /// The same item with a legend entry.
    pub fn labelled(mut self, text: impl Into<String>) -> Item {
        let text = Some(text.into());
        match &mut self {
            Item::Points { label, .. }
            | Item::Line { label, .. }
            | Item::Arrows { label, .. }
            | Item::ErrorBars { label, .. } => *label = text,
            Item::Coloured { .. } | Item::Text { .. } => {}
        }
        self
    }

    /// The same line, dashed.
    pub fn dashed(mut self) -> Item {
        if let Item::Line { dashed, .. } = &mut self {
            *dashed = true;
        }
        self
    }

    /// The same markers at another size.
    pub fn sized(mut self, s: u32) -> Item {
        if let Item::Points { size, .. } | Item::Coloured { size, .. } = &mut self {
            *size = s;
        }
        self
    }

    /// Every coordinate the item puts in the panel.
    fn coords(&self) -> Vec<(f64, f64)> {
        match self {
            Item::Points { pts, .. } | Item::Line { pts, .. } => pts.clone(),
            Item::Coloured { pts, .. } => pts.iter().map(|p| (p.0, p.1)).collect(),
            Item::Arrows { arrows, .. } => arrows.iter().flat_map(|a| [a.0, a.1]).collect(),
            Item::ErrorBars { pts, .. } => pts
                .iter()
                .flat_map(|p| [(p.0, p.1), (p.0, p.2), (p.0, p.3)])
                .collect(),
            Item::Text { at, .. } => vec![*at],
        }
    }

    fn has_label(&self) -> bool {
        matches!(
            self,
            Item::Points { label: Some(_), .. }
                | Item::Line { label: Some(_), .. }
                | Item::Arrows { label: Some(_), .. }
                | Item::ErrorBars { label: Some(_), .. }
        )
    }
}

/// Where a panel's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Legend {
    /// Upper left corner.
    UpperLeft,
    /// Upper right corner.
    UpperRight,
    /// Lower left corner.
    LowerLeft,
    /// Lower right corner.
    LowerRight,
}

/// One chart: axes with labels and the items drawn on them.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Caption above the chart.
    pub title: String,
    /// x axis label (quantity, units or normalisation).
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// x range.
    pub x: (f64, f64),
    /// y range.
    pub y: (f64, f64),
    /// What is drawn, in order.
    pub items: Vec<Item>,
    /// Legend position (drawn when an item has a label).
    pub legend: Legend,
}

impl Panel {
    /// A panel with ranges fitted to its items (see [`Panel::fit_ranges`]).
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Panel {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x: (-1.0, 1.0),
            y: (-1.0, 1.0),
            items: Vec::new(),
            legend: Legend::UpperLeft,
        }
    }

    /// Add an item.
    pub fn with(mut self, item: Item) -> Panel {
        self.items.push(item);
        self
    }

    /// Set the legend position.
    pub fn legend_at(mut self, legend: Legend) -> Panel {
        self.legend = legend;
        self
    }

    /// Fit both ranges to the items, padded by 6 %, the origin included
    /// when `origin`.
    pub fn fit_ranges(mut self, origin: bool) -> Panel {
        let c: Vec<(f64, f64)> = self.items.iter().flat_map(Item::coords).collect();
        self.x = padded(c.iter().map(|p| p.0), origin);
        self.y = padded(c.iter().map(|p| p.1), origin);
        self
    }

    /// Both ranges equal and symmetric about the origin, covering every item
    /// (for projections of Mandel space, where lengths must compare).
    pub fn square_ranges(mut self) -> Panel {
        let m = self
            .items
            .iter()
            .flat_map(Item::coords)
            .flat_map(|p| [p.0.abs(), p.1.abs()])
            .filter(|v| v.is_finite())
            .fold(0.0_f64, f64::max);
        let m = if m > 0.0 { 1.08 * m } else { 1.0 };
        self.x = (-m, m);
        self.y = (-m, m);
        self
    }

    /// Set the ranges by hand.
    pub fn ranges(mut self, x: (f64, f64), y: (f64, f64)) -> Panel {
        self.x = x;
        self.y = y;
        self
    }
}

/// The range of `values` (finite ones) padded by 6 % each side, including 0
/// when `origin`; `(-1, 1)` for no values, widened around a single value.
pub fn padded(values: impl Iterator<Item = f64>, origin: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    if origin {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    let span = hi - lo;
    if span <= 0.0 {
        let w = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - w, hi + w);
    }
    (lo - 0.06 * span, hi + 0.06 * span)
}

/// A colour bar beside the panels.
#[derive(Debug, Clone, PartialEq)]
pub struct ColourBar {
    /// The map.
    pub map: ColourMap,
    /// Its label.
    pub label: String,
}

/// A figure: a title, a grid of panels, an optional colour bar and a note
/// under the panels.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem (`figures/<name>.png`, `.svg`).
    pub name: String,
    /// Title over the whole figure.
    pub title: String,
    /// Size in pixels.
    pub size: (u32, u32),
    /// Rows and columns of the grid.
    pub grid: (usize, usize),
    /// Panels, row by row.
    pub panels: Vec<Panel>,
    /// Colour bar on the right.
    pub colour_bar: Option<ColourBar>,
    /// A line of explanation under the panels.
    pub note: Option<String>,
}

impl Figure {
    /// A figure of `panels` on a `rows × cols` grid, each panel about
    /// `cell` pixels.
    pub fn grid(
        name: impl Into<String>,
        title: impl Into<String>,
        (rows, cols): (usize, usize),
        cell: (u32, u32),
        panels: Vec<Panel>,
    ) -> Figure {
        Figure {
            name: name.into(),
            title: title.into(),
            size: (cell.0 * cols as u32, cell.1 * rows as u32 + 90),
            grid: (rows, cols),
            panels,
            colour_bar: None,
            note: None,
        }
    }

    /// Add a colour bar (widening the figure).
    pub fn with_colour_bar(mut self, bar: ColourBar) -> Figure {
        self.size.0 += 150;
        self.colour_bar = Some(bar);
        self
    }

    /// Add a note under the panels.
    pub fn with_note(mut self, note: impl Into<String>) -> Figure {
        self.note = Some(note.into());
        self
    }

    /// Write `dir/<name>.png` and `dir/<name>.svg`; returns both paths.
    pub fn write(&self, dir: &Path) -> Result<[PathBuf; 2]> {
        register_fonts()?;
        let png = dir.join(format!("{}.png", self.name));
        let svg = dir.join(format!("{}.svg", self.name));
        {
            let root = BitMapBackend::new(&png, self.size).into_drawing_area();
            self.draw(&root, true)
                .map_err(|e| anyhow!("{e}"))
                .with_context(|| format!("drawing {}", png.display()))?;
        }
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, self.size).into_drawing_area();
            self.draw(&root, false)
                .map_err(|e| anyhow!("{e}"))
                .with_context(|| format!("drawing {}", svg.display()))?;
        }
        let text = text.replace(
            &format!("font-family=\"{FONT}\""),
            &format!("font-family=\"{SVG_FONTS}\""),
        );
        std::fs::write(&svg, text).with_context(|| format!("writing {}", svg.display()))?;
        Ok([png, svg])
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        bitmap: bool,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let t = |s: &str| text_for(s, bitmap);
        root.fill(&WHITE)?;
        let body = root.titled(
            &t(&self.title),
            (FONT, 26).into_font().style(FontStyle::Bold),
        )?;
        let (w, h) = body.dim_in_pixel();
        let (body, foot) =
            body.split_vertically(h.saturating_sub(if self.note.is_some() { 34 } else { 0 }));
        if let Some(note) = &self.note {
            foot.draw(&Text::new(
                t(note),
                (12, 6),
                (FONT, 16).into_font().color(&INK),
            ))?;
        }
        let (panels_area, bar_area) = match &self.colour_bar {
            Some(_) => {
                let (a, b) = body.split_horizontally(w.saturating_sub(150));
                (a, Some(b))
            }
            None => (body, None),
        };
        let (rows, cols) = self.grid;
        let cells = panels_area.split_evenly((rows, cols));
        for (panel, area) in self.panels.iter().zip(cells.iter()) {
            draw_panel(area, panel, bitmap)?;
        }
        if let (Some(bar), Some(area)) = (&self.colour_bar, bar_area) {
            draw_colour_bar(&area, bar, bitmap)?;
        }
        root.present()
    }
}

/// Text as the backend renders it. plotters' bitmap text ignores glyph
/// bearings, so a combining mark (the hat of `N̂`, the bar of `k̄`) would be
/// drawn after its letter: for the bitmap it is moved before the letter so
/// that both start at the same pen position. SVG text is left as it is.
fn text_for(s: &str, bitmap: bool) -> String {
    if !bitmap {
        return s.to_owned();
    }
    let mut out: Vec<char> = Vec::with_capacity(s.len());
    for c in s.chars() {
        if ('\u{0300}'..='\u{036f}').contains(&c) && !out.is_empty() {
            let base = out.pop().expect("not empty");
            out.push(c);
            out.push(base);
        } else {
            out.push(c);
        }
    }
    out.into_iter().collect()
}

fn style_of(colour: Colour, filled: bool, width: u32) -> ShapeStyle {
    ShapeStyle {
        color: colour.to_rgba(),
        filled,
        stroke_width: width,
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    bitmap: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let t = |s: &str| text_for(s, bitmap);
    let (x0, x1) = p.x;
    let (y0, y1) = p.y;
    let mut chart = ChartBuilder::on(area)
        .caption(t(&p.title), (FONT, 20))
        .margin(12)
        .x_label_area_size(56)
        .y_label_area_size(82)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let fx = |v: &f64| tick(*v, x1 - x0);
    let fy = |v: &f64| tick(*v, y1 - y0);
    chart
        .configure_mesh()
        .x_desc(t(&p.x_label))
        .y_desc(t(&p.y_label))
        .axis_desc_style((FONT, 18))
        .label_style((FONT, 15))
        .x_labels(7)
        .y_labels(7)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;
    // Axes through the origin, where it is in view.
    let axis = style_of(GREY, false, 1);
    if x0 < 0.0 && x1 > 0.0 {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, y0), (0.0, y1)],
            axis,
        )))?;
    }
    if y0 < 0.0 && y1 > 0.0 {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x0, 0.0), (x1, 0.0)],
            axis,
        )))?;
    }
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let per_px = (
        (x1 - x0) / f64::from(pw.max(1)),
        (y1 - y0) / f64::from(ph.max(1)),
    );
    for item in &p.items {
        draw_item(&mut chart, item, per_px, bitmap)?;
    }
    if p.items.iter().any(Item::has_label) {
        let pos = match p.legend {
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
            Legend::UpperRight => SeriesLabelPosition::UpperRight,
            Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
        };
        chart
            .configure_series_labels()
            .position(pos)
            .background_style(WHITE.mix(0.85))
            .border_style(GREY)
            .label_font((FONT, 15))
            .draw()?;
    }
    Ok(())
}

type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Draw markers (colour per point from `colour`), with a legend entry in
/// the first point's colour when `label` is given.
fn draw_markers<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    pts: &[(f64, f64)],
    colour: impl Fn(usize) -> Colour,
    marker: Marker,
    size: u32,
    label: Option<String>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let s = size as i32;
    let kept: Vec<((f64, f64), Colour)> = pts
        .iter()
        .enumerate()
        .filter(|(_, p)| p.0.is_finite() && p.1.is_finite())
        .map(|(i, &p)| (p, colour(i)))
        .collect();
    let lc = if label.is_some() { colour(0) } else { INK };
    match marker {
        Marker::Dot | Marker::Ring => {
            let filled = marker == Marker::Dot;
            let w = if filled { 1 } else { 2 };
            let series = chart.draw_series(
                kept.iter()
                    .map(|&(p, c)| Circle::new(p, s, style_of(c, filled, w))),
            )?;
            if let Some(l) = label {
                series
                    .label(l)
                    .legend(move |(x, y)| Circle::new((x + 8, y), 5, style_of(lc, filled, w)));
            }
        }
        Marker::Cross => {
            let series = chart.draw_series(
                kept.iter()
                    .map(|&(p, c)| Cross::new(p, s, style_of(c, false, 2))),
            )?;
            if let Some(l) = label {
                series
                    .label(l)
                    .legend(move |(x, y)| Cross::new((x + 8, y), 5, style_of(lc, false, 2)));
            }
        }
        Marker::Triangle => {
            let series = chart.draw_series(
                kept.iter()
                    .map(|&(p, c)| TriangleMarker::new(p, s + 1, style_of(c, true, 1))),
            )?;
            if let Some(l) = label {
                series.label(l).legend(move |(x, y)| {
                    TriangleMarker::new((x + 8, y), 6, style_of(lc, true, 1))
                });
            }
        }
    }
    Ok(())
}

fn draw_item<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    item: &Item,
    per_px: (f64, f64),
    bitmap: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    match item {
        Item::Points {
            pts,
            colour,
            marker,
            size,
            label,
        } => {
            let label = label.as_ref().map(|l| text_for(l, bitmap));
            draw_markers(chart, pts, |_| *colour, *marker, *size, label)?;
        }
        Item::Coloured {
            pts,
            map,
            marker,
            size,
        } => {
            let xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
            draw_markers(chart, &xy, |i| map.colour(pts[i].2), *marker, *size, None)?;
        }
        Item::Line {
            pts,
            colour,
            width,
            dashed,
            label,
        } => {
            let pts: Vec<(f64, f64)> = pts
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            let style = style_of(*colour, false, *width);
            let s = if *dashed {
                chart.draw_series(
                    dashes(&pts, per_px)
                        .into_iter()
                        .map(|seg| PathElement::new(seg, style)),
                )?
            } else {
                chart.draw_series(std::iter::once(PathElement::new(pts, style)))?
            };
            if let Some(l) = label {
                let c = *colour;
                let w = *width;
                let s = s.label(text_for(l, bitmap));
                // The legend's sample is drawn as the line is: dashed or not.
                if *dashed {
                    s.legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (9, 0)], style_of(c, false, w))
                            + PathElement::new(vec![(15, 0), (18, 0)], style_of(c, false, w))
                    });
                } else {
                    s.legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], style_of(c, false, w))
                    });
                }
            }
        }
        Item::Arrows {
            arrows,
            colour,
            label,
        } => {
            let style = style_of(*colour, false, 1);
            let mut paths = Vec::with_capacity(arrows.len());
            for &(a, b) in arrows {
                if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
                    continue;
                }
                paths.push(vec![a, b]);
                // Head in pixel space: 8 px long, ±25°.
                let (dx, dy) = ((b.0 - a.0) / per_px.0, (b.1 - a.1) / per_px.1);
                let len = dx.hypot(dy);
                if len > 1.0 {
                    let (ux, uy) = (dx / len, dy / len);
                    let head = 8.0_f64.min(0.6 * len);
                    let (c, s) = (25f64.to_radians().cos(), 25f64.to_radians().sin());
                    for sgn in [1.0, -1.0] {
                        let hx = -(ux * c - sgn * uy * s) * head;
                        let hy = -(sgn * ux * s + uy * c) * head;
                        paths.push(vec![b, (b.0 + hx * per_px.0, b.1 + hy * per_px.1)]);
                    }
                }
            }
            let s = chart.draw_series(paths.into_iter().map(|p| PathElement::new(p, style)))?;
            if let Some(l) = label {
                let c = *colour;
                s.label(text_for(l, bitmap)).legend(move |(x, y)| {
                    PathElement::new(
                        vec![
                            (x, y),
                            (x + 18, y),
                            (x + 13, y - 4),
                            (x + 18, y),
                            (x + 13, y + 4),
                        ],
                        style_of(c, false, 1),
                    )
                });
            }
        }
        Item::ErrorBars { pts, colour, label } => {
            let style = style_of(*colour, false, 2);
            let w = 5.0 * per_px.0;
            let mut paths = Vec::new();
            for &(x, _, lo, hi) in pts {
                if x.is_finite() && lo.is_finite() && hi.is_finite() {
                    paths.push(vec![(x, lo), (x, hi)]);
                    paths.push(vec![(x - w, lo), (x + w, lo)]);
                    paths.push(vec![(x - w, hi), (x + w, hi)]);
                }
            }
            chart.draw_series(paths.into_iter().map(|p| PathElement::new(p, style)))?;
            let centres: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
            let label = label.as_ref().map(|l| text_for(l, bitmap));
            draw_markers(chart, &centres, |_| *colour, Marker::Dot, 5, label)?;
        }
        Item::Text { at, text, colour } => {
            if at.0.is_finite() && at.1.is_finite() {
                chart.draw_series(std::iter::once(Text::new(
                    text_for(text, bitmap),
                    *at,
                    (FONT, 15).into_font().color(colour),
                )))?;
            }
        }
    }
    Ok(())
}

/// A polyline cut into dashes of 9 px with gaps of 6 px.
fn dashes(pts: &[(f64, f64)], per_px: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let (on, off) = (9.0, 6.0);
    let mut out = Vec::new();
    let mut phase = 0.0; // position within the on+off period, in pixels
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = ((b.0 - a.0) / per_px.0).hypot((b.1 - a.1) / per_px.1);
        if len <= 0.0 {
            continue;
        }
        let at = |s: f64| (a.0 + (b.0 - a.0) * s / len, a.1 + (b.1 - a.1) * s / len);
        let mut s = 0.0;
        while s < len {
            let in_period = phase % (on + off);
            if in_period < on {
                let e = (s + on - in_period).min(len);
                out.push(vec![at(s), at(e)]);
                phase += e - s;
                s = e;
            } else {
                let e = (s + on + off - in_period).min(len);
                phase += e - s;
                s = e;
            }
        }
    }
    out
}

fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    bar: &ColourBar,
    bitmap: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (lo, hi) = (bar.map.lo, bar.map.hi);
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 1.0, lo + 1.0)
    };
    let mut chart = ChartBuilder::on(area)
        .margin_top(60)
        .margin_bottom(70)
        .margin_left(10)
        .margin_right(10)
        .y_label_area_size(70)
        .x_label_area_size(0)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    let fmt = |v: &f64| tick(*v, hi - lo);
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .x_labels(0)
        .y_labels(6)
        .y_label_formatter(&fmt)
        .y_desc(text_for(&bar.label, bitmap))
        .axis_desc_style((FONT, 17))
        .label_style((FONT, 14))
        .draw()?;
    let n = 64;
    chart.draw_series((0..n).map(|i| {
        let a = lo + (hi - lo) * i as f64 / n as f64;
        let b = lo + (hi - lo) * (i + 1) as f64 / n as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            style_of(bar.map.colour(0.5 * (a + b)), true, 0),
        )
    }))?;
    Ok(())
}

/// A tick label on an axis spanning `span`: short, without trailing zeros,
/// `0` for a value that is zero to rounding.
pub fn tick(v: f64, span: f64) -> String {
    if v == 0.0 || v.abs() <= 1e-9 * span.abs() {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.1e}");
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_owned() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combining_marks_move_before_their_letter_for_the_bitmap() {
        assert_eq!(text_for("N\u{302}1", true), "\u{302}N1");
        assert_eq!(text_for("N\u{302}1", false), "N\u{302}1");
    }

    #[test]
    fn padded_ranges_cover_the_data() {
        let (lo, hi) = padded([1.0, 3.0].into_iter(), true);
        assert!(lo < 0.0 && hi > 3.0);
        assert_eq!(padded(std::iter::empty(), false), (-1.0, 1.0));
        let (lo, hi) = padded([2.0].into_iter(), false);
        assert!(lo < 2.0 && hi > 2.0);
    }

    #[test]
    fn dashes_alternate() {
        let d = dashes(&[(0.0, 0.0), (30.0, 0.0)], (1.0, 1.0));
        assert_eq!(d.len(), 2);
        assert!((d[0][1].0 - 9.0).abs() < 1e-12);
        assert!((d[1][0].0 - 15.0).abs() < 1e-12);
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.25, 1.0), "0.25");
        assert_eq!(tick(2.0, 1.0), "2");
        assert_eq!(tick(-0.0004, 1e-3), "-4.0e-4");
        assert_eq!(tick(-5.6e-17, 0.6), "0");
    }
}
