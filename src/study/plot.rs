//! The studies' log-log line plots (on [`crate::report::plot`]), and their text files.

pub use crate::report::plot::svg_to_png;
use crate::report::plot::{Axis, COLOURS, Chart, Curve, Layout, Marker, svg};

/// One curve: a name and its points (both coordinates > 0).
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// One panel of a figure.
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// Panels side by side, log-log, with decade grid lines and a legend.
pub fn loglog_svg(panels: &[Panel]) -> String {
    let charts: Vec<Chart> = panels
        .iter()
        .map(|p| Chart {
            title: p.title.clone(),
            x: Axis::log_fit(&p.x_label, p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0))),
            y: Axis::log_fit(&p.y_label, p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1))),
            curves: p
                .series
                .iter()
                .enumerate()
                .map(|(i, s)| Curve {
                    name: s.name.clone(),
                    colour: COLOURS[i % COLOURS.len()].to_string(),
                    points: s.points.clone(),
                    errors: Vec::new(),
                    line: true,
                    marker: Marker::Dot(3.0),
                })
                .collect(),
            marks: Vec::new(),
        })
        .collect();
    let layout = Layout {
        panel: (460.0, 380.0),
        margins: [70.0, 20.0, 36.0, 50.0],
        legend_width: 130.0,
    };
    svg(&charts, &layout)
}

/// Writes a text file atomically (temporary name, then rename).
pub fn write_text(path: &std::path::Path, text: &str) -> Result<(), String> {
    crate::output::write_atomically(path, |tmp| std::fs::write(tmp, text).map_err(|e| e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svg_has_every_series_and_rasterises() {
        let p = Panel {
            title: "t".into(),
            x_label: "spp".into(),
            y_label: "MAE".into(),
            series: vec![
                Series {
                    name: "nds".into(),
                    points: vec![(1.0, 0.1), (2.0, 0.07), (4.0, 0.05)],
                },
                Series {
                    name: "shadow-aware".into(),
                    points: vec![(1.0, 0.01), (2.0, 0.007)],
                },
            ],
        };
        let svg = loglog_svg(&[p]);
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(svg.contains("shadow-aware") && svg.contains("1e-3"));
        let dir = tempfile::tempdir().unwrap();
        let png = dir.path().join("p.png");
        svg_to_png(&svg, &png).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
    }
}
