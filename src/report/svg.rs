//! Line plots as SVG text: axes with round ticks (at least three per axis), curves, bands
//! of mean ± SD, and a legend below the plot area, where it covers nothing.

use crate::numeric::{axis_step, tick_decimals};
use std::fmt::Write;

/// One curve of a plot.
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub name: String,
    /// A CSS colour.
    pub color: &'static str,
    /// `(x, y)` points; a `None` value breaks the line (a gap: nothing measured there).
    pub points: Vec<(f64, Option<f64>)>,
    pub dashed: bool,
    /// A band `(x, lo, hi)` drawn under the line (mean ± SD).
    pub band: Vec<(f64, f64, f64)>,
}

/// A plot: its title, axes and curves.
#[derive(Clone, Debug, Default)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

const WIDTH: f64 = 720.0;
const HEIGHT: f64 = 260.0;
const LEFT: f64 = 64.0;
const RIGHT: f64 = 16.0;
const TOP: f64 = 28.0;
const BOTTOM: f64 = 40.0;
const LEGEND_ROW: f64 = 18.0;

/// XML text escaped for an element's content or an attribute.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

impl Plot {
    /// The plot as an inline `<svg>` element; "no data" in its middle where no series has a
    /// point.
    pub fn svg(&self) -> String {
        let legend_rows = self.series.len().div_ceil(3);
        let height = HEIGHT + legend_rows as f64 * LEGEND_ROW;
        let mut out = String::new();
        let _ = write!(
            out,
            r#"<svg class="plot" role="img" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {WIDTH} {height}" width="{WIDTH}" height="{height}"><title>{}</title>"#,
            escape(&self.title)
        );
        let _ = write!(
            out,
            r#"<text x="{LEFT}" y="18" class="title">{}</text>"#,
            escape(&self.title)
        );
        let Some(([x0, x1], [y0, y1])) = self.bounds() else {
            let _ = write!(
                out,
                r#"<text x="{}" y="{}" text-anchor="middle" class="none">not measured</text></svg>"#,
                WIDTH / 2.0,
                HEIGHT / 2.0
            );
            return out;
        };
        let area = [LEFT, TOP, WIDTH - RIGHT, HEIGHT - BOTTOM];
        let sx = |x: f64| area[0] + (x - x0) / (x1 - x0) * (area[2] - area[0]);
        let sy = |y: f64| area[3] - (y - y0) / (y1 - y0) * (area[3] - area[1]);
        self.axes(&mut out, [x0, x1], [y0, y1], area, (&sx, &sy));
        for s in &self.series {
            if !s.band.is_empty() {
                let upper = s
                    .band
                    .iter()
                    .map(|(x, _, hi)| format!("{:.1},{:.1}", sx(*x), sy(*hi)));
                let lower =
                    (s.band.iter().rev()).map(|(x, lo, _)| format!("{:.1},{:.1}", sx(*x), sy(*lo)));
                let points: Vec<String> = upper.chain(lower).collect();
                let _ = write!(
                    out,
                    r#"<polygon points="{}" fill="{}" fill-opacity="0.18" stroke="none"/>"#,
                    points.join(" "),
                    s.color
                );
            }
            for run in runs(&s.points) {
                let points: Vec<String> = run
                    .iter()
                    .map(|(x, y)| format!("{:.1},{:.1}", sx(*x), sy(*y)))
                    .collect();
                let _ = write!(
                    out,
                    r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1.6"{}/>"#,
                    points.join(" "),
                    s.color,
                    if s.dashed {
                        r#" stroke-dasharray="6 4""#
                    } else {
                        ""
                    }
                );
            }
        }
        for (k, s) in self.series.iter().enumerate() {
            let (col, row) = (k % 3, k / 3);
            let x = LEFT + col as f64 * 220.0;
            let y = HEIGHT + row as f64 * LEGEND_ROW + 4.0;
            let _ = write!(
                out,
                r#"<line x1="{x}" y1="{y}" x2="{}" y2="{y}" stroke="{}" stroke-width="2"{}/><text x="{}" y="{}" class="legend">{}</text>"#,
                x + 24.0,
                s.color,
                if s.dashed {
                    r#" stroke-dasharray="6 4""#
                } else {
                    ""
                },
                x + 30.0,
                y + 4.0,
                escape(&s.name)
            );
        }
        out.push_str("</svg>");
        out
    }

    /// The data's bounds, the value axis padded by 5 %; `None` without a point.
    fn bounds(&self) -> Option<([f64; 2], [f64; 2])> {
        let points = (self.series.iter()).flat_map(|s| {
            (s.points.iter().filter_map(|(x, y)| Some((*x, (*y)?))))
                .chain(s.band.iter().flat_map(|(x, lo, hi)| [(*x, *lo), (*x, *hi)]))
        });
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        let mut any = false;
        for (x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
            any = true;
        }
        if !any {
            return None;
        }
        if x1 - x0 < 1e-9 {
            x1 = x0 + 1.0;
        }
        // A flat curve still gets an axis of distinct marks: at least 1 % of its value.
        let pad = ((y1 - y0) * 0.05)
            .max(0.01 * y0.abs().max(y1.abs()))
            .max(1e-6);
        Some(([x0, x1], [y0 - pad, y1 + pad]))
    }

    /// Frame, grid, ticks and axis labels.
    fn axes(
        &self,
        out: &mut String,
        x: [f64; 2],
        y: [f64; 2],
        area: [f64; 4],
        (sx, sy): (&dyn Fn(f64) -> f64, &dyn Fn(f64) -> f64),
    ) {
        let _ = write!(
            out,
            r#"<rect x="{}" y="{}" width="{}" height="{}" class="frame"/>"#,
            area[0],
            area[1],
            area[2] - area[0],
            area[3] - area[1]
        );
        let x_step = axis_step(x[1] - x[0], (area[2] - area[0]) as f32 / 3.0);
        for v in marks(x, x_step) {
            let _ = write!(
                out,
                r#"<line x1="{0:.1}" y1="{1}" x2="{0:.1}" y2="{2}" class="grid"/><text x="{0:.1}" y="{3}" text-anchor="middle" class="tick">{4:.5$}</text>"#,
                sx(v),
                area[1],
                area[3],
                area[3] + 14.0,
                v,
                tick_decimals(x_step)
            );
        }
        let y_step = axis_step(y[1] - y[0], (area[3] - area[1]) as f32);
        for v in marks(y, y_step) {
            let _ = write!(
                out,
                r#"<line x1="{1}" y1="{0:.1}" x2="{2}" y2="{0:.1}" class="grid"/><text x="{3}" y="{4:.1}" text-anchor="end" class="tick">{5:.6$}</text>"#,
                sy(v),
                area[0],
                area[2],
                area[0] - 4.0,
                sy(v) + 4.0,
                v,
                tick_decimals(y_step)
            );
        }
        let _ = write!(
            out,
            r#"<text x="{}" y="{}" text-anchor="middle" class="axis">{}</text><text x="12" y="{}" text-anchor="middle" class="axis" transform="rotate(-90 12 {})">{}</text>"#,
            (area[0] + area[2]) / 2.0,
            area[3] + 32.0,
            escape(&self.x_label),
            (area[1] + area[3]) / 2.0,
            (area[1] + area[3]) / 2.0,
            escape(&self.y_label)
        );
    }
}

/// The multiples of `step` within `range`.
fn marks(range: [f64; 2], step: f64) -> impl Iterator<Item = f64> {
    let first = (range[0] / step).ceil() as i64;
    let last = (range[1] / step).floor() as i64;
    (first..=last).map(move |k| k as f64 * step)
}

/// The unbroken runs of a series' points.
fn runs(points: &[(f64, Option<f64>)]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (x, y) in points {
        match y.filter(|y| y.is_finite() && x.is_finite()) {
            Some(y) => out.last_mut().expect("one run").push((*x, y)),
            None if !out.last().expect("one run").is_empty() => out.push(Vec::new()),
            None => {}
        }
    }
    out.retain(|r| r.len() > 1);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plot_has_its_curves_ticks_and_legend_and_says_when_nothing_is_measured() {
        let plot = Plot {
            title: "speed <m/s>".into(),
            x_label: "time [s]".into(),
            y_label: "speed [m/s]".into(),
            series: vec![Series {
                name: "model".into(),
                color: "#333",
                points: vec![
                    (0.0, Some(8.0)),
                    (1.0, Some(8.2)),
                    (2.0, None),
                    (3.0, Some(8.1)),
                    (4.0, Some(8.4)),
                ],
                ..Series::default()
            }],
        };
        let svg = plot.svg();
        assert_eq!(
            svg.matches("<polyline").count(),
            2,
            "the gap breaks the line"
        );
        assert!(svg.contains("speed &lt;m/s&gt;"));
        assert!(
            svg.matches(r#"class="tick""#).count() >= 6,
            "three ticks per axis or more"
        );
        let empty = Plot {
            title: "lean".into(),
            ..Plot::default()
        };
        assert!(empty.svg().contains("not measured"));
    }
}
