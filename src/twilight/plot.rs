//! The sweep's figure (SVG): horizontal illuminance and zenith luminance against the star's
//! elevation on log axes, ±1σ bars, published clear-sky values for comparison, and the civil,
//! nautical and astronomical boundaries; and a contact sheet of the frames.

use super::Step;
use crate::photometry::estimate::Measure;
use crate::report::plot::{Axis, COLOURS, Chart, Curve, Layout, Marker, escape, svg};
use std::fmt::Write;

/// Published clear-sky horizontal illuminance (lux) at a star elevation: the AMS Glossary of
/// Meteorology (entries "civil twilight", "nautical twilight", "astronomical twilight"; R. L.
/// Lee Jr.): ∼585–410 lx at sunset, ∼3.5–2 lx at −6°, ∼0.008 lx at −12°, ∼6×10⁻⁴ lx at −18°
/// (the middle of each range here).
pub const PUBLISHED_ILLUMINANCE: [(f64, f64); 4] = [(-0.833, 500.0), (-6.0, 2.75), (-12.0, 8e-3), (-18.0, 6e-4)];

/// Published clear-sky zenith luminance (cd/m²) near sea level: Koomen et al. 1952, JOSA 42,
/// 353, Tables I–II, Maryland (30 m): 15, 2.0, 0.06, 1.5e-3, 1.2e-4 c/ft² at 0°, −3°, −6°, −9°,
/// −12° (1 c/ft² = 10.764 cd/m²).
pub const PUBLISHED_ZENITH: [(f64, f64); 5] = [
    (0.0, 161.0),
    (-3.0, 21.5),
    (-6.0, 0.646),
    (-9.0, 1.61e-2),
    (-12.0, 1.29e-3),
];

/// Two panels side by side; x linear in elevation (decreasing to the right), y log.
pub fn sweep_svg(steps: &[Step]) -> String {
    // (elevation, mean, stderr) of one measure per step.
    let measured = |of: fn(&Step) -> Measure| -> Vec<(f64, f64, f64)> {
        steps
            .iter()
            .map(|s| {
                let m = of(s);
                (s.elevation_deg, m.mean, m.stderr)
            })
            .collect()
    };
    let illuminance = measured(|s| s.illuminance.total());
    let zenith = measured(|s| s.zenith.luminance());
    let x = Axis::linear_fit("star elevation (°)", steps.iter().map(|s| s.elevation_deg), 3.0).reversed();
    let charts = [
        chart(
            "Horizontal illuminance at the camera",
            "illuminance (lux)",
            &x,
            &illuminance,
            (&PUBLISHED_ILLUMINANCE, "AMS Glossary, clear sky"),
        ),
        chart(
            "Zenith luminance",
            "luminance (cd/m²)",
            &x,
            &zenith,
            (&PUBLISHED_ZENITH, "Koomen et al. 1952, sea level"),
        ),
    ];
    let layout = Layout {
        panel: (520.0, 400.0),
        margins: [72.0, 20.0, 36.0, 52.0],
        legend_width: 210.0,
    };
    svg(&charts, &layout)
}

/// One panel of the sweep: its `(x, mean, stderr)` points as a line with ±1σ bars, the
/// published values inside the sweep's range as squares, y log over both, and the twilight
/// boundaries.
fn chart(title: &str, y_label: &str, x: &Axis, points: &[(f64, f64, f64)], published: (&[(f64, f64)], &str)) -> Chart {
    let (published, published_label) = published;
    let published: Vec<(f64, f64)> = published.iter().copied().filter(|q| x.contains(q.0)).collect();
    let y = Axis::log_fit(y_label, points.iter().map(|q| q.1).chain(published.iter().map(|q| q.1)));
    let boundaries = [
        (0.0, "sunset"),
        (-6.0, "civil"),
        (-12.0, "nautical"),
        (-18.0, "astronomical"),
    ];
    Chart {
        title: title.to_string(),
        x: x.clone(),
        y,
        curves: vec![
            Curve {
                name: "dusk (±1σ)".to_string(),
                colour: COLOURS[0].to_string(),
                points: points.iter().map(|q| (q.0, q.1)).collect(),
                errors: points.iter().map(|q| q.2).collect(),
                line: true,
                marker: Marker::Dot(2.0),
            },
            Curve {
                name: published_label.to_string(),
                colour: COLOURS[1].to_string(),
                points: published,
                errors: Vec::new(),
                line: false,
                marker: Marker::Square(8.0),
            },
        ],
        marks: boundaries.iter().map(|&(e, name)| (e, name.to_string())).collect(),
    }
}

/// A grid of the frames (8-bit RGB, equal sizes), each labelled, as SVG with the PNGs embedded.
pub fn contact_sheet_svg(frames: &[super::FrameImage], labels: &[String]) -> Result<String, String> {
    use base64::Engine;
    let cols = (frames.len() as f64).sqrt().ceil().max(1.0) as usize;
    let rows = frames.len().div_ceil(cols);
    let (fw, fh) = (frames[0].width as f64, frames[0].height as f64);
    let (cw, chh) = (fw + 8.0, fh + 24.0);
    let (w, h) = (cw * cols as f64 + 8.0, chh * rows as f64 + 8.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="DejaVu Sans, sans-serif" font-size="11"><rect width="100%" height="100%" fill="#111"/>"##
    );
    for (i, (f, label)) in frames.iter().zip(labels).enumerate() {
        let (x, y) = (8.0 + (i % cols) as f64 * cw, 8.0 + (i / cols) as f64 * chh);
        let png = crate::film::png_io::encode_png(f.width, f.height, &f.srgb)?;
        let b64 = base64::engine::general_purpose::STANDARD.encode(png);
        let _ = writeln!(
            s,
            r##"<image x="{x}" y="{y}" width="{fw}" height="{fh}" xlink:href="data:image/png;base64,{b64}"/><text x="{}" y="{}" fill="#ddd" text-anchor="middle">{}</text>"##,
            x + fw / 2.0,
            y + fh + 15.0,
            escape(label)
        );
    }
    s.push_str("</svg>\n");
    Ok(s)
}
