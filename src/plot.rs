//! Minimal dependency-free SVG plots: learning curves and trajectories for the reports.

use crate::math::Elementary;

use std::fmt::Write;

/// One line series.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Points.
    pub points: Vec<[f64; 2]>,
    /// CSS colour.
    pub color: &'a str,
}

const W: f64 = 640.0;
const H: f64 = 220.0;
const PAD: f64 = 48.0;
/// Width of the legend column right of the panels.
const LEGEND: f64 = 150.0;

/// Round tick positions in `[lo, hi]`, about five of them (steps of 1, 2 or 5 times a power of 10).
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let raw = (hi - lo) / 5.0;
    if !(raw.is_finite() && raw > 0.0) {
        return vec![lo, hi];
    }
    let mag = 10f64.dpowf(raw.dlog10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn bounds(series: &[Series]) -> (f64, f64, f64, f64) {
    let mut b = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in series {
        for p in &s.points {
            if p[0].is_finite() && p[1].is_finite() {
                b = (b.0.min(p[0]), b.1.max(p[0]), b.2.min(p[1]), b.3.max(p[1]));
            }
        }
    }
    if !b.0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    if b.1 <= b.0 {
        b.1 = b.0 + 1.0;
    }
    if b.3 <= b.2 {
        b.3 = b.2 + 1e-12_f64.max(b.2.abs() * 0.1);
    }
    b
}

/// How a panel's axes fit the data.
#[derive(Clone, Copy)]
enum Fit {
    /// Both axes span the data.
    Data,
    /// Equal scales on both axes (trajectories in the plane).
    Equal,
    /// x spans the data, y is this range (e.g. a success rate in [0, 1]).
    Y(f64, f64),
}

/// A panel of `series` with axis labels, `h` high, drawn `dy` below the top.
#[allow(clippy::too_many_arguments)]
fn panel(
    out: &mut String,
    series: &[Series],
    xlabel: &str,
    ylabel: &str,
    dy: f64,
    h: f64,
    fit: Fit,
) {
    let (mut x0, mut x1, mut y0, mut y1) = bounds(series);
    match fit {
        Fit::Data => {}
        Fit::Equal => {
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            let half = 0.5 * ((x1 - x0) / (W - 2.0 * PAD)).max((y1 - y0) / (h - 2.0 * PAD));
            x0 = cx - half * (W - 2.0 * PAD);
            x1 = cx + half * (W - 2.0 * PAD);
            y0 = cy - half * (h - 2.0 * PAD);
            y1 = cy + half * (h - 2.0 * PAD);
        }
        Fit::Y(lo, hi) => (y0, y1) = (lo, hi),
    }
    let sx = |x: f64| PAD + (x - x0) / (x1 - x0) * (W - 2.0 * PAD);
    let sy = |y: f64| dy + h - PAD + -(y - y0) / (y1 - y0) * (h - 2.0 * PAD);
    let _ = writeln!(
        out,
        r##"<rect x="{PAD}" y="{}" width="{}" height="{}" fill="none" stroke="#999"/>"##,
        dy + PAD,
        W - 2.0 * PAD,
        h - 2.0 * PAD
    );
    let _ = writeln!(
        out,
        r##"<text x="{}" y="{}" font-size="12" text-anchor="middle">{xlabel}</text>"##,
        W / 2.0,
        dy + h - 12.0
    );
    let _ = writeln!(
        out,
        r##"<text x="14" y="{}" font-size="12" text-anchor="middle" transform="rotate(-90 14 {})">{ylabel}</text>"##,
        dy + h / 2.0,
        dy + h / 2.0
    );
    for v in ticks(x0, x1) {
        let x = sx(v);
        let _ = writeln!(
            out,
            r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#eee"/><text x="{x:.1}" y="{:.1}" font-size="10" text-anchor="middle">{}</text>"##,
            dy + PAD,
            dy + h - PAD,
            dy + h - PAD + 14.0,
            fmt(v)
        );
    }
    for v in ticks(y0, y1) {
        let y = sy(v);
        let _ = writeln!(
            out,
            r##"<line x1="{PAD}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" font-size="10" text-anchor="end">{}</text>"##,
            W - PAD,
            PAD - 4.0,
            y + 3.5,
            fmt(v)
        );
    }
    for s in series {
        let mut d = String::new();
        for (k, p) in s
            .points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
            .enumerate()
        {
            let _ = write!(
                d,
                "{}{:.1},{:.1} ",
                if k == 0 { "M" } else { "L" },
                sx(p[0]),
                sy(p[1])
            );
        }
        let _ = writeln!(
            out,
            r##"<path d="{d}" fill="none" stroke="{}" stroke-width="1.5"/>"##,
            s.color
        );
    }
    // the legend, right of the panel: one row per labelled series
    for (row, s) in series.iter().filter(|s| !s.label.is_empty()).enumerate() {
        let y = dy + PAD + 10.0 + 13.0 * row as f64;
        let _ = writeln!(
            out,
            r##"<line x1="{}" y1="{:.1}" x2="{}" y2="{:.1}" stroke="{c}" stroke-width="2"/><text x="{}" y="{:.1}" font-size="11" fill="{c}">{}</text>"##,
            W - PAD + 8.0,
            y - 3.5,
            W - PAD + 22.0,
            y - 3.5,
            W - PAD + 26.0,
            y,
            s.label,
            c = s.color
        );
    }
}

/// An axis number: 3 decimals without trailing zeros (`2`, `0.5`, `0.125`), or 3 significant
/// digits in exponent form when very small or large.
fn fmt(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e4) {
        format!("{v:.2e}")
    } else {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".into()
        } else {
            s.into()
        }
    }
}

/// The opening of an SVG `height` px high (the panels and the legend column wide) with its title.
fn open_svg(title: &str, height: f64) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{height}" font-family="sans-serif"><rect width="100%" height="100%" fill="white"/>"##,
        W + LEGEND
    );
    let _ = writeln!(
        out,
        r##"<text x="{}" y="16" font-size="14" text-anchor="middle">{title}</text>"##,
        W / 2.0
    );
    out
}

/// Stacked panels sharing an x label, each `(series, ylabel)`.
pub fn stacked(title: &str, xlabel: &str, panels: &[(Vec<Series>, &str)]) -> String {
    stacked_fit(title, xlabel, panels, Fit::Data)
}

/// [`stacked`] with every panel's y axis spanning `y` (e.g. `(0, 1)` for success rates).
pub fn stacked_y(
    title: &str,
    xlabel: &str,
    panels: &[(Vec<Series>, &str)],
    y: (f64, f64),
) -> String {
    stacked_fit(title, xlabel, panels, Fit::Y(y.0, y.1))
}

fn stacked_fit(title: &str, xlabel: &str, panels: &[(Vec<Series>, &str)], fit: Fit) -> String {
    let mut out = open_svg(title, 24.0 + H * panels.len() as f64);
    for (i, (series, ylabel)) in panels.iter().enumerate() {
        panel(
            &mut out,
            series,
            xlabel,
            ylabel,
            24.0 + H * i as f64,
            H,
            fit,
        );
    }
    out.push_str("</svg>\n");
    out
}

/// One panel with equal axis scales (trajectories in the plane), as high as the data's aspect
/// ratio asks (between 220 and 640 px).
pub fn plane(title: &str, series: &[Series]) -> String {
    let (x0, x1, y0, y1) = bounds(series);
    let h = (2.0 * PAD + (W - 2.0 * PAD) * (y1 - y0) / (x1 - x0)).clamp(H, W);
    let mut out = open_svg(title, h + 24.0);
    panel(&mut out, series, "x / L", "y / L", 24.0, h, Fit::Equal);
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_numbers_drop_trailing_zeros() {
        assert_eq!(fmt(2.0), "2");
        assert_eq!(fmt(-4.0), "-4");
        assert_eq!(fmt(0.5), "0.5");
        assert_eq!(fmt(0.125), "0.125");
        assert_eq!(fmt(0.0), "0");
        assert_eq!(fmt(-0.0001), "-1.00e-4");
        assert_eq!(fmt(20.0), "20");
        assert_eq!(fmt(12345.0), "1.23e4");
    }

    #[test]
    fn ticks_are_round_and_inside_the_range() {
        assert_eq!(ticks(-4.0, 4.0), vec![-4.0, -2.0, 0.0, 2.0, 4.0]);
        assert_eq!(ticks(0.5, 10.0), vec![2.0, 4.0, 6.0, 8.0, 10.0]);
        let t = ticks(0.0, 1.0);
        assert_eq!(t.len(), 6);
        assert!((t[3] - 0.6).abs() < 1e-12);
        assert_eq!(ticks(1.0, 1.0), vec![1.0, 1.0]);
    }

    #[test]
    fn the_legend_sits_beside_the_plot_and_skips_unlabelled_series() {
        let series = [
            Series {
                label: "",
                points: vec![[0.0, 0.0], [4.0, 0.0]],
                color: "#555",
            },
            Series {
                label: "passed",
                points: vec![[0.0, 0.0], [4.0, 2.0]],
                color: "#1f77b4",
            },
        ];
        let svg = plane("t", &series);
        assert!(svg.contains(&format!("width=\"{}\"", W + LEGEND)));
        // one legend row, right of the plot area, and none for the unlabelled wall
        let rows: Vec<&str> = svg
            .lines()
            .filter(|l| l.contains("font-size=\"11\""))
            .collect();
        assert_eq!(rows.len(), 1, "{rows:?}");
        assert!(
            rows[0].contains(&format!("x=\"{}\"", W - PAD + 26.0)) && rows[0].contains(">passed<")
        );
    }
}
