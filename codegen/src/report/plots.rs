//! SVG plots of a validation (the paper's Figs. 5–7: full and simplified components along the
//! trajectory, one small multiple per component) and of a sweep's trade-off (cost against the
//! global RMS error of `Γ`, Pareto front highlighted).
//!
//! Plotted with plotters' SVG backend without font features: text goes into the SVG as
//! `<text>` elements and the viewer's sans-serif font renders it, so nothing depends on the
//! system's fonts.

use plotters::coord::Shift;
use plotters::prelude::*;

pub use super::markdown::pct;

use crate::error::Error;
use crate::validate::{Series, Sweep};

/// The full model's colour.
const FULL: RGBColor = RGBColor(31, 119, 180);
/// The simplified model's colour.
const SIMPLIFIED: RGBColor = RGBColor(214, 39, 40);
const GREY: RGBColor = RGBColor(150, 150, 150);
const FONT: &str = "sans-serif";
/// Points drawn per curve at most (the curves are smooth; more only makes the file heavy).
const MAX_POINTS: usize = 800;

fn plot_error(e: impl std::fmt::Display) -> Error {
    Error::Output(std::io::Error::other(format!("plotting failed: {e}")))
}

/// How the small multiples are arranged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// `M` as the paper prints it: the lower triangle of an `n × n` grid, series given row
    /// by row (`M11, M21, M22, …`).
    Triangle(usize),
    /// A grid with this many columns, series in reading order.
    Grid(usize),
}

/// Every `stride`-th sample (and the last), at most [`MAX_POINTS`] points.
fn thin(t: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let n = t.len().min(y.len());
    let stride = n.div_ceil(MAX_POINTS).max(1);
    let mut pts: Vec<(f64, f64)> = (0..n).step_by(stride).map(|i| (t[i], y[i])).collect();
    if n > 0 && (n - 1) % stride != 0 {
        pts.push((t[n - 1], y[n - 1]));
    }
    pts
}

fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let span = hi - lo;
    let pad = if span > 1e-12 * lo.abs().max(hi.abs()) && span > 0.0 {
        0.06 * span
    } else {
        0.05 * lo.abs().max(hi.abs()).max(1e-9)
    };
    (lo - pad, hi + pad)
}

/// Compact tick labels: at most 3 significant digits without trailing zeros, scientific
/// notation far from 1.
fn tick(x: f64) -> String {
    let a = x.abs();
    if a < 1e-12 {
        "0".to_string()
    } else if !(1e-2..1e5).contains(&a) {
        format!("{x:.1e}")
    } else {
        let digits = (2 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

fn legend(area: &DrawingArea<SVGBackend<'_>, Shift>, x: i32, y: i32) -> Result<(), Error> {
    let style = (FONT, 15).into_font().color(&BLACK);
    area.draw(&PathElement::new(
        vec![(x, y), (x + 30, y)],
        FULL.stroke_width(2),
    ))
    .map_err(plot_error)?;
    area.draw(&Text::new("full model", (x + 36, y - 8), style.clone()))
        .map_err(plot_error)?;
    let x2 = x + 150;
    for k in 0..3 {
        area.draw(&PathElement::new(
            vec![(x2 + 11 * k, y), (x2 + 11 * k + 7, y)],
            SIMPLIFIED.stroke_width(2),
        ))
        .map_err(plot_error)?;
    }
    area.draw(&Text::new("simplified model", (x2 + 36, y - 8), style))
        .map_err(plot_error)?;
    Ok(())
}

/// One SVG with a small multiple per component: full (solid blue) and simplified (dashed red)
/// against time. `unit` labels the y axes (`kg·m²`, `N·m`).
pub fn components_svg(
    title: &str,
    t: &[f64],
    series: &[Series],
    layout: Layout,
    unit: &str,
) -> Result<String, Error> {
    let (rows, cols, cells): (usize, usize, Vec<(usize, usize)>) = match layout {
        Layout::Triangle(n) => (
            n,
            n,
            (0..n).flat_map(|i| (0..=i).map(move |j| (i, j))).collect(),
        ),
        Layout::Grid(c) => {
            let c = c.max(1);
            let r = series.len().div_ceil(c).max(1);
            (r, c, (0..series.len()).map(|k| (k / c, k % c)).collect())
        }
    };
    let (pw, ph) = match layout {
        Layout::Triangle(_) => (270u32, 190u32),
        Layout::Grid(_) => (400u32, 250u32),
    };
    let header = 70u32;
    let size = (pw * cols as u32 + 20, ph * rows as u32 + header);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let (top, body) = root.split_vertically(header);
        top.draw(&Text::new(
            title.to_string(),
            (14, 12),
            (FONT, 22).into_font().color(&BLACK),
        ))
        .map_err(plot_error)?;
        legend(&top, 16, 52)?;
        let body = body.margin(0, 10, 10, 10);
        let panels = body.split_evenly((rows, cols));
        for (s, &(r, c)) in series.iter().zip(&cells) {
            let area = &panels[r * cols + c];
            panel(area, s, t, unit)?;
        }
        root.present().map_err(plot_error)?;
    }
    Ok(svg)
}

fn panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    s: &Series,
    t: &[f64],
    unit: &str,
) -> Result<(), Error> {
    let full = thin(t, &s.full);
    let simp = thin(t, &s.simplified);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &(_, y) in full.iter().chain(&simp) {
        lo = lo.min(y);
        hi = hi.max(y);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (-1.0, 1.0);
    }
    let (lo, hi) = padded(lo, hi);
    let (t0, t1) = match (t.first(), t.last()) {
        (Some(&a), Some(&b)) if b > a => (a, b),
        (Some(&a), _) => (a, a + 1.0),
        _ => (0.0, 1.0),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(display_name(&s.name), (FONT, 15).into_font())
        .margin(4)
        .x_label_area_size(30)
        .y_label_area_size(58)
        .build_cartesian_2d(t0..t1, lo..hi)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_labels(5)
        .y_labels(5)
        .x_desc("t (s)")
        .y_desc(unit)
        .x_label_formatter(&|x| tick(*x))
        .y_label_formatter(&|y| tick(*y))
        .label_style((FONT, 11))
        .axis_desc_style((FONT, 11))
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(232, 232, 232))
        .draw()
        .map_err(plot_error)?;
    chart
        .draw_series(LineSeries::new(full, FULL.stroke_width(2)))
        .map_err(plot_error)?;
    chart
        .draw_series(DashedLineSeries::new(
            simp,
            6,
            4,
            SIMPLIFIED.stroke_width(2),
        ))
        .map_err(plot_error)?;
    Ok(())
}

/// `M21` → `M21`, `tau3` → `Γ3`.
fn display_name(name: &str) -> String {
    match name.strip_prefix("tau") {
        Some(i) => format!("Γ{i}"),
        None => name.to_string(),
    }
}

/// The top level's trade-off: each error budget as a point (global `e_RMS(Γ)`, operations of
/// `torque`), joined in the order of the budgets, each labelled with its budget; the exact
/// recursive form's operations as a line.
pub fn budget_tradeoff_svg(b: &crate::report::budget_sweep::BudgetSweep) -> Result<String, Error> {
    let pts: Vec<(f64, f64)> = b
        .points
        .iter()
        .map(|p| (p.e_rms_percent, p.operations as f64))
        .collect();
    let x1 = pts
        .iter()
        .map(|p| p.0)
        .filter(|x| x.is_finite())
        .fold(0.0f64, f64::max);
    let x1 = if x1 > 0.0 { 1.15 * x1 } else { 1.0 };
    let y1 = pts
        .iter()
        .map(|p| p.1)
        .fold(b.exact_operations as f64, f64::max)
        * 1.1;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Choosing an error budget: operations of torque against its RMS error",
                (FONT, 20).into_font(),
            )
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..x1, 0.0..y1)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("global e_RMS(Γ) along the trajectory (%)")
            .y_desc("operations of torque (multiplications + additions)")
            .x_label_formatter(&|x| tick(*x))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(232, 232, 232))
            .draw()
            .map_err(plot_error)?;
        let exact = b.exact_operations as f64;
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, exact), (x1, exact)],
                GREY.stroke_width(1),
            ))
            .map_err(plot_error)?
            .label("exact recursive form")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREY.stroke_width(1)));
        chart
            .draw_series(LineSeries::new(pts.clone(), SIMPLIFIED.stroke_width(2)))
            .map_err(plot_error)?
            .label("torque at each budget")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], SIMPLIFIED.stroke_width(2))
            });
        chart
            .draw_series(
                pts.iter()
                    .map(|&xy| Circle::new(xy, 5, SIMPLIFIED.filled())),
            )
            .map_err(plot_error)?;
        let label_style = (FONT, 12).into_font().color(&BLACK);
        chart
            .draw_series(b.points.iter().zip(&pts).map(|(p, &xy)| {
                EmptyElement::at(xy) + Text::new(p.budget.clone(), (8, -16), label_style.clone())
            }))
            .map_err(plot_error)?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(GREY)
            .label_font((FONT, 13))
            .draw()
            .map_err(plot_error)?;
        root.present().map_err(plot_error)?;
    }
    Ok(svg)
}

/// The sweep's trade-off: every `(k_t, k_p)` as a point (cost, global `e_RMS(Γ)`), the
/// Pareto front in red and joined, `chosen` (the report's `k_t, k_p`) ringed.
pub fn tradeoff_svg(sweep: &Sweep, chosen: Option<(f64, f64)>) -> Result<String, Error> {
    let pts: Vec<(f64, f64)> = sweep
        .points
        .iter()
        .map(|p| (p.cost() as f64, p.global.tau))
        .collect();
    let (mut x0, mut x1, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for &(x, y) in pts.iter().filter(|(x, y)| x.is_finite() && y.is_finite()) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        (x0, x1, y1) = (0.0, 1.0, 1.0);
    }
    let (x0, x1) = padded(x0, x1);
    // head room for the legend above the highest point
    let y1 = if y1 > 0.0 { 1.3 * y1 } else { 1.0 };
    let y0 = 0.0;
    let x_desc = if sweep.cost == "ops" {
        "operations of Γ_s in harmonic form (multiplications + additions)"
    } else {
        "terms of M_s and H_s"
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Choosing k_t, k_p: cost against the global RMS error of Γ",
                (FONT, 20).into_font(),
            )
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(x0.max(0.0)..x1, y0..y1)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("global e_RMS(Γ) (%)")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| tick(*y))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(232, 232, 232))
            .draw()
            .map_err(plot_error)?;
        let mut front: Vec<(f64, f64)> = sweep
            .points
            .iter()
            .zip(&pts)
            .filter(|(p, _)| p.pareto)
            .map(|(_, &xy)| xy)
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(front, SIMPLIFIED.stroke_width(2)))
            .map_err(plot_error)?
            .label("Pareto front")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], SIMPLIFIED.stroke_width(2))
            });
        chart
            .draw_series(
                sweep
                    .points
                    .iter()
                    .zip(&pts)
                    .filter(|(p, _)| !p.pareto)
                    .map(|(_, &xy)| Circle::new(xy, 5, GREY.filled())),
            )
            .map_err(plot_error)?
            .label("dominated")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, GREY.filled()));
        chart
            .draw_series(
                sweep
                    .points
                    .iter()
                    .zip(&pts)
                    .filter(|(p, _)| p.pareto)
                    .map(|(_, &xy)| Circle::new(xy, 6, SIMPLIFIED.filled())),
            )
            .map_err(plot_error)?
            .label("on the front")
            .legend(|(x, y)| Circle::new((x + 10, y), 6, SIMPLIFIED.filled()));
        // labels `k_t/k_p` in percent beside each point; points that fall on top of each
        // other share one label
        let label_style = (FONT, 12).into_font().color(&BLACK);
        let (dx, dy) = ((x1 - x0.max(0.0)) * 0.012, (y1 - y0) * 0.015);
        let mut groups: Vec<((f64, f64), Vec<String>)> = Vec::new();
        for (p, &(x, y)) in sweep.points.iter().zip(&pts) {
            let label = format!("{}/{}", pct(p.kt), pct(p.kp));
            match groups
                .iter_mut()
                .find(|((gx, gy), _)| (gx - x).abs() <= dx && (gy - y).abs() <= dy)
            {
                Some((_, labels)) => labels.push(label),
                None => groups.push(((x, y), vec![label])),
            }
        }
        chart
            .draw_series(groups.into_iter().map(|(xy, labels)| {
                EmptyElement::at(xy) + Text::new(labels.join(", "), (9, -16), label_style.clone())
            }))
            .map_err(plot_error)?;
        if let Some((kt, kp)) = chosen {
            let ring: Vec<(f64, f64)> = sweep
                .points
                .iter()
                .zip(&pts)
                .filter(|(p, _)| p.kt == kt && p.kp == kp)
                .map(|(_, &xy)| xy)
                .collect();
            chart
                .draw_series(
                    ring.into_iter()
                        .map(|xy| Circle::new(xy, 11, BLACK.stroke_width(2))),
                )
                .map_err(plot_error)?
                .label(format!("this report's k_t/k_p = {}/{} %", pct(kt), pct(kp)))
                .legend(|(x, y)| Circle::new((x + 10, y), 7, BLACK.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(GREY)
            .label_font((FONT, 14))
            .draw()
            .map_err(plot_error)?;
        root.draw(&Text::new(
            "point labels: k_t / k_p in %",
            (20, 580),
            (FONT, 13).into_font().color(&BLACK),
        ))
        .map_err(plot_error)?;
        root.present().map_err(plot_error)?;
    }
    Ok(svg)
}
