//! Minimal dependency-free SVG plots: learning curves and trajectories for the reports.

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
    for (v, anchor, x, y) in [
        (x0, "start", sx(x0), dy + h - PAD + 14.0),
        (x1, "end", sx(x1), dy + h - PAD + 14.0),
    ] {
        let _ = writeln!(
            out,
            r##"<text x="{x}" y="{y}" font-size="10" text-anchor="{anchor}">{}</text>"##,
            fmt(v)
        );
    }
    for (v, y) in [(y0, sy(y0)), (y1, sy(y1) + 8.0)] {
        let _ = writeln!(
            out,
            r##"<text x="{}" y="{y}" font-size="10" text-anchor="end">{}</text>"##,
            PAD - 4.0,
            fmt(v)
        );
    }
    for (i, s) in series.iter().enumerate() {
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
        let _ = writeln!(
            out,
            r##"<text x="{}" y="{}" font-size="11" fill="{}">{}</text>"##,
            PAD + 8.0,
            dy + PAD + 14.0 + 13.0 * i as f64,
            s.color,
            s.label
        );
    }
}

fn fmt(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e4) {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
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
    let mut out = String::new();
    let total = 24.0 + H * panels.len() as f64;
    let _ = writeln!(
        out,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{total}" font-family="sans-serif"><rect width="100%" height="100%" fill="white"/>"##
    );
    let _ = writeln!(
        out,
        r##"<text x="{}" y="16" font-size="14" text-anchor="middle">{title}</text>"##,
        W / 2.0
    );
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
    let mut out = String::new();
    let _ = writeln!(
        out,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{}" font-family="sans-serif"><rect width="100%" height="100%" fill="white"/>"##,
        h + 24.0
    );
    let _ = writeln!(
        out,
        r##"<text x="{}" y="16" font-size="14" text-anchor="middle">{title}</text>"##,
        W / 2.0
    );
    panel(&mut out, series, "x / L", "y / L", 24.0, h, Fit::Equal);
    out.push_str("</svg>\n");
    out
}
