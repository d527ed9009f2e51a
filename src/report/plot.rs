//! Line plots as SVG: panels side by side, each with a linear or logarithmic axis on either
//! side, curves drawn as lines and markers (with error bars where given), dashed vertical
//! marks and a legend; and SVG → PNG rasterisation with `resvg` (system fonts for the labels;
//! without any, the PNG is drawn without text).

use std::fmt::Write;

/// The curves' colours, in order.
pub const COLOURS: [&str; 6] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"];

/// How an axis maps values to positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// Positions proportional to the value.
    Linear,
    /// Positions proportional to the value's decimal logarithm (values > 0 only).
    Log,
}

/// Where an axis is labelled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ticks {
    /// A grid line and a label `1e{d}` at every whole decade `10^d` of the range.
    Decades,
    /// A tick mark and a label at every multiple of the step inside the range.
    Every(f64),
}

/// One axis of a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub label: String,
    pub scale: Scale,
    /// The range's ends in the axis's own coordinate: the value on a linear axis, its decimal
    /// logarithm on a log axis (`lo < hi`).
    pub lo: f64,
    pub hi: f64,
    /// Drawn from `hi` to `lo` (an x axis that decreases to the right).
    pub reversed: bool,
    pub ticks: Ticks,
}

impl Axis {
    /// A log axis over the whole decades that hold every positive, finite one of `values`
    /// (at least one decade; decades 0 … 1 where there is none), labelled at each decade.
    pub fn log_fit(label: &str, values: impl IntoIterator<Item = f64>) -> Axis {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.into_iter().filter(|v| *v > 0.0 && v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        let (lo, hi) = if lo.is_finite() {
            let (a, b) = (lo.log10().floor(), hi.log10().ceil());
            (a, if b > a { b } else { a + 1.0 })
        } else {
            (0.0, 1.0)
        };
        Axis {
            label: label.to_string(),
            scale: Scale::Log,
            lo,
            hi,
            reversed: false,
            ticks: Ticks::Decades,
        }
    }

    /// A linear axis from the smallest to the largest finite one of `values` (widened by 1 on
    /// either side where they are all equal or there is none), ticked every `step`.
    pub fn linear_fit(label: &str, values: impl IntoIterator<Item = f64>, step: f64) -> Axis {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.into_iter().filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if !(hi > lo) {
            let mid = if lo.is_finite() { lo } else { 0.0 };
            (lo, hi) = (mid - 1.0, mid + 1.0);
        }
        Axis {
            label: label.to_string(),
            scale: Scale::Linear,
            lo,
            hi,
            reversed: false,
            ticks: Ticks::Every(step),
        }
    }

    /// The same axis drawn from `hi` to `lo`.
    pub fn reversed(self) -> Axis {
        Axis { reversed: true, ..self }
    }

    /// `v` in the axis's own coordinate (its logarithm on a log axis; `None` where a log axis
    /// cannot show it).
    fn coordinate(&self, v: f64) -> Option<f64> {
        match self.scale {
            Scale::Linear => v.is_finite().then_some(v),
            Scale::Log => (v > 0.0 && v.is_finite()).then(|| v.log10()),
        }
    }

    /// Whether `v` lies inside the range.
    pub fn contains(&self, v: f64) -> bool {
        self.coordinate(v).is_some_and(|c| c >= self.lo && c <= self.hi)
    }

    /// The position of `v` along the axis: 0 at its start, 1 at its end (outside [0, 1] beyond
    /// the range). On a log axis a value ≤ 0 maps to the position of 1e-300.
    pub fn fraction(&self, v: f64) -> f64 {
        let c = match self.scale {
            Scale::Linear => v,
            Scale::Log => v.max(1e-300).log10(),
        };
        if self.reversed {
            (self.hi - c) / (self.hi - self.lo)
        } else {
            (c - self.lo) / (self.hi - self.lo)
        }
    }

    /// The values the axis is labelled at, with their labels.
    fn tick_values(&self) -> Vec<(f64, String)> {
        match self.ticks {
            Ticks::Decades => ((self.lo as i32)..=(self.hi as i32))
                .map(|d| (10f64.powi(d), format!("1e{d}")))
                .collect(),
            Ticks::Every(step) => {
                let (lo, hi) = match self.scale {
                    Scale::Linear => (self.lo, self.hi),
                    Scale::Log => (10f64.powf(self.lo), 10f64.powf(self.hi)),
                };
                let mut out = Vec::new();
                let mut t = (hi / step).floor() * step;
                while t >= lo - 1e-9 * step.abs() {
                    out.push((t, format!("{t}")));
                    t -= step;
                }
                out
            }
        }
    }
}

/// How a curve's points are marked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Marker {
    /// A filled circle of this radius (px).
    Dot(f64),
    /// An open square of this side (px).
    Square(f64),
}

/// One curve of a panel.
#[derive(Clone, Debug)]
pub struct Curve {
    /// Its legend entry.
    pub name: String,
    pub colour: String,
    /// `(x, y)` points; those an axis cannot show, or outside the x axis's range, are left out.
    pub points: Vec<(f64, f64)>,
    /// ±1σ of each point's `y`, drawn as bars (empty: none).
    pub errors: Vec<f64>,
    /// Whether the points are joined by a line.
    pub line: bool,
    pub marker: Marker,
}

/// One panel: its axes, curves and dashed vertical marks.
#[derive(Clone, Debug)]
pub struct Chart {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub curves: Vec<Curve>,
    /// Dashed vertical lines at these `x`, each labelled (those inside the x axis's range).
    pub marks: Vec<(f64, String)>,
}

/// The size of the panels and their margins (px).
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    /// One panel's width and height.
    pub panel: (f64, f64),
    /// Left, right, top and bottom margins of the plotting area inside a panel.
    pub margins: [f64; 4],
    /// The legend's width, from the plotting area's right edge.
    pub legend_width: f64,
}

/// The plotting area of one panel, in the document's pixels.
struct Area {
    left: f64,
    top: f64,
    width: f64,
    height: f64,
}

impl Area {
    fn sx(&self, axis: &Axis, x: f64) -> f64 {
        self.left + axis.fraction(x) * self.width
    }

    fn sy(&self, axis: &Axis, y: f64) -> f64 {
        self.top + self.height - axis.fraction(y) * self.height
    }
}

/// Text escaped for SVG.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The charts side by side as one SVG document.
pub fn svg(charts: &[Chart], layout: &Layout) -> String {
    let (pw, ph) = layout.panel;
    let [ml, mr, mt, mb] = layout.margins;
    let width = pw * charts.len() as f64;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{ph}" viewBox="0 0 {width} {ph}" font-family="DejaVu Sans, sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/>"#
    );
    for (k, chart) in charts.iter().enumerate() {
        let ox = k as f64 * pw;
        let area = Area {
            left: ox + ml,
            top: mt,
            width: pw - ml - mr,
            height: ph - mt - mb,
        };
        draw_frame(&mut s, chart, &area, ox, ph);
        draw_marks(&mut s, chart, &area);
        for curve in &chart.curves {
            draw_curve(&mut s, chart, curve, &area);
        }
        draw_legend(&mut s, &chart.curves, &area, layout.legend_width);
    }
    s.push_str("</svg>\n");
    s
}

/// The title, the ticks and grid lines, the box and the axes' labels of one panel.
fn draw_frame(s: &mut String, chart: &Chart, a: &Area, ox: f64, ph: f64) {
    let (bottom, right) = (a.top + a.height, a.left + a.width);
    let _ = writeln!(
        s,
        r##"<text x="{}" y="22" text-anchor="middle" font-size="14">{}</text>"##,
        a.left + a.width / 2.0,
        escape(&chart.title)
    );
    // Ticks: grid lines at decades, tick marks elsewhere.
    for (v, label) in chart.x.tick_values() {
        let x = a.sx(&chart.x, v);
        let _ = match chart.x.ticks {
            Ticks::Decades => writeln!(
                s,
                r##"<line x1="{x}" y1="{}" x2="{x}" y2="{bottom}" stroke="#ddd"/><text x="{x}" y="{}" text-anchor="middle">{label}</text>"##,
                a.top,
                bottom + 16.0
            ),
            Ticks::Every(_) => writeln!(
                s,
                r##"<line x1="{x}" y1="{bottom}" x2="{x}" y2="{}" stroke="#333"/><text x="{x}" y="{}" text-anchor="middle">{label}</text>"##,
                bottom + 4.0,
                bottom + 17.0
            ),
        };
    }
    for (v, label) in chart.y.tick_values() {
        let y = a.sy(&chart.y, v);
        let (x1, x2) = match chart.y.ticks {
            Ticks::Decades => (a.left, right),
            Ticks::Every(_) => (a.left - 4.0, a.left),
        };
        let stroke = if chart.y.ticks == Ticks::Decades {
            "#ddd"
        } else {
            "#333"
        };
        let _ = writeln!(
            s,
            r##"<line x1="{x1}" y1="{y}" x2="{x2}" y2="{y}" stroke="{stroke}"/><text x="{}" y="{}" text-anchor="end">{label}</text>"##,
            a.left - 6.0,
            y + 4.0
        );
    }
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#333"/>"##,
        a.left, a.top, a.width, a.height
    );
    let (yx, yy) = (ox + 16.0, a.top + a.height / 2.0);
    let _ = writeln!(
        s,
        r##"<text x="{}" y="{}" text-anchor="middle">{}</text><text x="{yx}" y="{yy}" text-anchor="middle" transform="rotate(-90 {yx} {yy})">{}</text>"##,
        a.left + a.width / 2.0,
        ph - 12.0,
        escape(&chart.x.label),
        escape(&chart.y.label)
    );
}

/// The dashed vertical marks inside the x axis's range, each with its label along it.
fn draw_marks(s: &mut String, chart: &Chart, a: &Area) {
    for (v, name) in chart.marks.iter().filter(|m| chart.x.contains(m.0)) {
        let x = a.sx(&chart.x, *v);
        let (lx, ly) = (x - 3.0, a.top + 60.0);
        let _ = writeln!(
            s,
            r##"<line x1="{x}" y1="{}" x2="{x}" y2="{}" stroke="#999" stroke-dasharray="4 3"/><text x="{lx}" y="{ly}" font-size="10" fill="#666" transform="rotate(-90 {lx} {ly})">{}</text>"##,
            a.top,
            a.top + a.height,
            escape(name)
        );
    }
}

/// One curve: its line, its error bars and its markers (the points both axes can show, inside
/// the x axis's range).
fn draw_curve(s: &mut String, chart: &Chart, curve: &Curve, a: &Area) {
    let c = &curve.colour;
    let shown: Vec<(f64, f64, f64)> = curve
        .points
        .iter()
        .enumerate()
        .filter(|(_, q)| chart.x.contains(q.0) && chart.y.coordinate(q.1).is_some())
        .map(|(i, q)| (q.0, q.1, curve.errors.get(i).copied().unwrap_or(0.0)))
        .collect();
    if curve.line {
        let pts: Vec<String> = shown
            .iter()
            .map(|q| format!("{:.2},{:.2}", a.sx(&chart.x, q.0), a.sy(&chart.y, q.1)))
            .collect();
        let _ = writeln!(
            s,
            r##"<polyline fill="none" stroke="{c}" stroke-width="2" points="{}"/>"##,
            pts.join(" ")
        );
    }
    for &(x, y, e) in &shown {
        let (px, py) = (a.sx(&chart.x, x), a.sy(&chart.y, y));
        if e > 0.0 {
            // On a log axis the bar's lower end stops three decades below the point.
            let low = match chart.y.scale {
                Scale::Linear => y - e,
                Scale::Log => (y - e).max(y * 1e-3),
            };
            let _ = writeln!(
                s,
                r##"<line x1="{px:.2}" y1="{:.2}" x2="{px:.2}" y2="{:.2}" stroke="{c}"/>"##,
                a.sy(&chart.y, low),
                a.sy(&chart.y, y + e)
            );
        }
        let _ = match curve.marker {
            Marker::Dot(r) => writeln!(s, r##"<circle cx="{px:.2}" cy="{py:.2}" r="{r}" fill="{c}"/>"##),
            Marker::Square(d) => writeln!(
                s,
                r##"<rect x="{:.2}" y="{:.2}" width="{d}" height="{d}" fill="none" stroke="{c}" stroke-width="1.5"/>"##,
                px - d / 2.0,
                py - d / 2.0
            ),
        };
    }
}

/// The legend in the panel's top right corner: a line for a curve drawn with one, else its
/// marker, then its name.
fn draw_legend(s: &mut String, curves: &[Curve], a: &Area, legend_width: f64) {
    let lx = a.left + a.width - legend_width;
    for (i, curve) in curves.iter().enumerate() {
        let (c, ly) = (&curve.colour, a.top + 14.0 + 16.0 * i as f64);
        let _ = if curve.line {
            writeln!(
                s,
                r##"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{c}" stroke-width="2"/>"##,
                lx + 20.0
            )
        } else {
            match curve.marker {
                Marker::Dot(r) => writeln!(s, r##"<circle cx="{}" cy="{ly}" r="{r}" fill="{c}"/>"##, lx + 10.0),
                Marker::Square(d) => writeln!(
                    s,
                    r##"<rect x="{}" y="{}" width="{d}" height="{d}" fill="none" stroke="{c}" stroke-width="1.5"/>"##,
                    lx + 10.0 - d / 2.0,
                    ly - d / 2.0
                ),
            }
        };
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{}">{}</text>"##,
            lx + 26.0,
            ly + 4.0,
            escape(&curve.name)
        );
    }
}

/// Rasterises an SVG document to a PNG file (written atomically).
pub fn svg_to_png(svg: &str, path: &std::path::Path) -> Result<(), String> {
    let mut opt = resvg::usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    let tree = resvg::usvg::Tree::from_str(svg, &opt).map_err(|e| format!("bad SVG: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pix = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or("empty SVG")?;
    resvg::render(&tree, resvg::tiny_skia::Transform::identity(), &mut pix.as_mut());
    // Drop alpha (the plots have an opaque background) and write through the atomic PNG writer.
    let rgb: Vec<u8> = pix.data().chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    crate::film::png_io::write_png(path, size.width(), size.height(), &rgb)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A log axis fits whole decades around its values and maps their ends to 0 and 1; a
    /// linear one maps its ends to 0 and 1, reversed to 1 and 0, and its ticks are the step's
    /// multiples inside the range, from the top.
    #[test]
    fn axes_map_their_range_to_the_unit_interval() {
        let y = Axis::log_fit("y", [0.007, 0.1, 0.0, f64::NAN, 3.0]);
        assert_eq!((y.lo, y.hi), (-3.0, 1.0));
        assert!((y.fraction(1e-3)).abs() < 1e-12 && (y.fraction(10.0) - 1.0).abs() < 1e-12);
        assert!((y.fraction(0.1) - 0.5).abs() < 1e-12);
        assert_eq!(y.tick_values().len(), 5);
        assert!(!y.contains(0.0) && y.contains(0.5) && !y.contains(20.0));
        let one = Axis::log_fit("y", [5.0, 5.0]);
        assert_eq!((one.lo, one.hi), (0.0, 1.0));
        let x = Axis::linear_fit("x", [0.0, -10.0, -2.5], 3.0).reversed();
        assert_eq!((x.lo, x.hi), (-10.0, 0.0));
        assert_eq!(x.fraction(0.0), 0.0);
        assert_eq!(x.fraction(-10.0), 1.0);
        assert!((x.fraction(-2.5) - 0.25).abs() < 1e-12);
        let ticks: Vec<f64> = x.tick_values().iter().map(|t| t.0).collect();
        assert_eq!(ticks, vec![0.0, -3.0, -6.0, -9.0]);
        let flat = Axis::linear_fit("x", [-6.0], 3.0);
        assert_eq!((flat.lo, flat.hi), (-7.0, -5.0));
    }

    /// Points an axis cannot show (≤ 0 on a log axis) or outside the x range are left out of
    /// the line and the markers; error bars and marks are drawn where given.
    #[test]
    fn curves_leave_out_what_the_axes_cannot_show() {
        let chart = Chart {
            title: "t".into(),
            x: Axis::linear_fit("x", [0.0, -6.0], 3.0).reversed(),
            y: Axis::log_fit("y", [1.0, 100.0]),
            curves: vec![
                Curve {
                    name: "a".into(),
                    colour: COLOURS[0].into(),
                    points: vec![(0.0, 100.0), (-3.0, 0.0), (-6.0, 1.0)],
                    errors: vec![10.0, 0.0, 0.5],
                    line: true,
                    marker: Marker::Dot(2.0),
                },
                Curve {
                    name: "b & c".into(),
                    colour: COLOURS[1].into(),
                    points: vec![(-3.0, 10.0), (-12.0, 0.01)],
                    errors: Vec::new(),
                    line: false,
                    marker: Marker::Square(8.0),
                },
            ],
            marks: vec![(-6.0, "civil".into()), (-12.0, "nautical".into())],
        };
        let layout = Layout {
            panel: (400.0, 300.0),
            margins: [70.0, 20.0, 36.0, 50.0],
            legend_width: 130.0,
        };
        let svg = svg(&[chart], &layout);
        assert_eq!(svg.matches("<polyline").count(), 1);
        assert_eq!(svg.matches("<circle").count(), 2);
        // One square for the point inside the range, one in the legend.
        assert_eq!(svg.matches("<rect x=").count(), 3);
        assert!(svg.contains("civil") && !svg.contains("nautical") && svg.contains("b &amp; c"));
        let polyline = svg.lines().find(|l| l.starts_with("<polyline")).unwrap();
        assert_eq!(polyline.matches(',').count(), 2, "{polyline}");
    }
}
