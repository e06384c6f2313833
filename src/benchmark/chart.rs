//! The time-against-error chart: RMSE over seconds on log-log axes, one series per method
//! (path tracer by spp; local model per shading across tessellation levels, as set up and with
//! the fitted ambient), and the 1/√t slope through the path tracer's first point, which an
//! unbiased Monte Carlo estimator follows. PNG or SVG by the file's extension (plotters); text
//! uses an embedded DejaVu Sans subset so no system font library is needed.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::combinators::{LogCoord, WithKeyPoints};
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::{BenchError, BenchRow, Method};
use crate::scene::Shading;

const SIZE: (u32, u32) = (960, 640);
/// The minor grid: faint, so that the points and labels stand out.
const MINOR_GRID: RGBColor = RGBColor(238, 238, 238);

fn log_axis(lo: f64, hi: f64) -> WithKeyPoints<LogCoord<f64>> {
    let (bold, light) = log_key_points(lo, hi);
    (lo..hi)
        .log_scale()
        .with_key_points(bold)
        .with_light_points(light)
}
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

/// Makes the embedded font the one plotters draws as "sans-serif" (charts, colour bars).
pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        if plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_err() {
            log::warn!("the embedded chart font did not load; labels will be missing");
        }
    });
}

/// One line on the chart.
struct Series {
    label: String,
    colour: RGBColor,
    marker: Marker,
    points: Vec<(f64, f64)>,
    /// Text next to each point (the tessellation factor of local rows), or empty.
    point_labels: Vec<String>,
}

#[derive(Clone, Copy)]
enum Marker {
    Square,
    Circle,
    Triangle,
}

fn shading_colour(shading: Option<Shading>, fitted: bool) -> RGBColor {
    match (shading, fitted) {
        (Some(Shading::Flat), false) => RGBColor(230, 120, 40),
        (Some(Shading::Flat), true) => RGBColor(160, 60, 0),
        (Some(Shading::Gouraud), false) => RGBColor(60, 170, 60),
        (Some(Shading::Gouraud), true) => RGBColor(0, 100, 20),
        (Some(Shading::Phong), false) => RGBColor(70, 130, 230),
        (Some(Shading::Phong), true) => RGBColor(20, 40, 160),
        (None, _) => RGBColor(0, 0, 0),
    }
}

/// Groups rows into series: the path tracer in spp order, each (method, shading) of the local
/// model in tessellation order. Points with a non-positive time or error cannot sit on log axes
/// and are left out.
fn series(rows: &[BenchRow]) -> Vec<Series> {
    let mut out: Vec<Series> = Vec::new();
    let mut keys: Vec<(Method, Option<Shading>)> = Vec::new();
    for row in rows {
        let key = (row.method, row.shading);
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    for (method, shading) in keys {
        let mut mine: Vec<&BenchRow> = rows
            .iter()
            .filter(|r| r.method == method && r.shading == shading)
            .collect();
        mine.sort_by(|a, b| {
            (a.spp, a.tessellation)
                .partial_cmp(&(b.spp, b.tessellation))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let drawable = |r: &&&BenchRow| {
            let (t, e) = (r.seconds, r.errors.rmse);
            t > 0.0 && e > 0.0 && t.is_finite() && e.is_finite()
        };
        let points: Vec<(f64, f64)> = mine
            .iter()
            .filter(drawable)
            .map(|r| (r.seconds, r.errors.rmse))
            .collect();
        // Tessellation levels beside the points of the first local series that has more than
        // one (every local series shares the levels; labelling all would overlap).
        let tessellated = method == Method::Local
            && mine.iter().filter_map(|r| r.tessellation).count() > 1
            && !out
                .iter()
                .any(|s: &Series| s.point_labels.iter().any(|l| !l.is_empty()));
        let point_labels: Vec<String> = mine
            .iter()
            .filter(drawable)
            .map(|r| match r.tessellation {
                Some(t) if tessellated => format!("x{t}"),
                _ => String::new(),
            })
            .collect();
        let shading_name = shading
            .map(|s| format!("{s:?}").to_lowercase())
            .unwrap_or_default();
        let levels = || {
            let t: Vec<String> = mine
                .iter()
                .filter_map(|r| r.tessellation)
                .map(|t| format!("{t}"))
                .collect();
            if t.len() > 1 {
                format!(" (tess. x{})", t.join(", x"))
            } else {
                String::new()
            }
        };
        let (label, marker) = match method {
            Method::PathTracer => {
                let spp: Vec<u32> = mine.iter().filter_map(|r| r.spp).collect();
                let range = match (spp.first(), spp.last()) {
                    (Some(a), Some(b)) => format!(" ({a}-{b} spp)"),
                    _ => String::new(),
                };
                (format!("path tracer{range}"), Marker::Square)
            }
            Method::Local => (format!("local {shading_name}{}", levels()), Marker::Circle),
            Method::LocalFittedAmbient => (
                format!(
                    "local {shading_name} + fitted ambient{}",
                    fitted_note(&mine)
                ),
                Marker::Triangle,
            ),
        };
        out.push(Series {
            label,
            colour: shading_colour(shading, method == Method::LocalFittedAmbient),
            marker,
            points,
            point_labels,
        });
    }
    out
}

/// What the fitted ambient was: its mean over channels, or, when the fit is 0 everywhere, what
/// that means: the local model is closest to the reference with no global ambient at all (it is
/// already as bright as the reference where ambient would add light; the fit cannot go below 0),
/// so the series is the local model with the scene's global ambient replaced by 0.
fn fitted_note(rows: &[&BenchRow]) -> String {
    let ambients: Vec<glam::Vec3> = rows.iter().filter_map(|r| r.ambient).collect();
    if ambients.is_empty() {
        return String::new();
    }
    if ambients.iter().all(|a| a.max_element() <= 0.0) {
        return " = 0 (best with no global ambient at all)".into();
    }
    let mean = ambients.iter().map(|a| a.element_sum() / 3.0).sum::<f32>() / ambients.len() as f32;
    format!(" (mean {})", tick(mean as f64))
}

/// Log-axis labels: 1, 2 and 5 times each power of ten inside `lo..hi` (so that a range below
/// 0.01 still has labels), and the minor grid at the other integer multiples.
fn log_key_points(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut bold, mut light) = (Vec::new(), Vec::new());
    let first = lo.log10().floor() as i32;
    let last = hi.log10().ceil() as i32;
    for e in first..=last {
        let p = 10f64.powi(e);
        for m in 1..10 {
            let v = m as f64 * p;
            if v < lo || v > hi {
                continue;
            }
            if [1, 2, 5].contains(&m) {
                bold.push(v);
            } else {
                light.push(v);
            }
        }
    }
    (bold, light)
}

/// A log-axis tick label with two significant digits, trailing zeros dropped: 0.0003, 0.12, 5.
fn tick(v: f64) -> String {
    if v >= 10.0 || v <= 0.0 {
        return format!("{v:.0}");
    }
    let digits = ((-v.log10()).floor() + 2.0).max(0.0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// Draws the chart into `path` (`.png` or `.svg`).
pub fn draw(rows: &[BenchRow], title: &str, path: &Path) -> Result<(), BenchError> {
    register_font();
    let chart_error = |message: String| BenchError::Chart {
        path: path.to_path_buf(),
        message,
    };
    let svg = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    if svg {
        return plot(SVGBackend::new(path, SIZE).into_drawing_area(), rows, title)
            .map_err(chart_error);
    }
    let mut rgb = vec![0u8; 3 * (SIZE.0 * SIZE.1) as usize];
    plot(
        BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area(),
        rows,
        title,
    )
    .map_err(chart_error)?;
    image::save_buffer_with_format(
        path,
        &rgb,
        SIZE.0,
        SIZE.1,
        image::ExtendedColorType::Rgb8,
        image::ImageFormat::Png,
    )
    .map_err(|e| chart_error(e.to_string()))
}

fn plot<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    rows: &[BenchRow],
    title: &str,
) -> Result<(), String> {
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| err.to_string();
    let all = series(rows);
    let points: Vec<(f64, f64)> = all.iter().flat_map(|s| s.points.iter().copied()).collect();
    if points.is_empty() {
        return Err("nothing to plot (no positive times and errors)".into());
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in &points {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let (x0, x1, y0, y1) = (x0 / 1.5, x1 * 1.5, y0 / 1.5, y1 * 1.5);

    root.fill(&WHITE).map_err(e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(log_axis(x0, x1), log_axis(y0, y1))
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("seconds (wall time per image)")
        .y_desc("RMSE against the reference")
        .x_label_formatter(&|x| tick(*x))
        .y_label_formatter(&|y| tick(*y))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .bold_line_style(RGBColor(200, 200, 200))
        .light_line_style(MINOR_GRID)
        .draw()
        .map_err(e)?;

    // 1/√t through the path tracer's first point.
    if let Some(&(t0, e0)) = all
        .iter()
        .find(|s| s.label.starts_with("path tracer"))
        .and_then(|s| s.points.first())
    {
        let slope: Vec<(f64, f64)> = (0..=64)
            .map(|i| x0 * (x1 / x0).powf(i as f64 / 64.0))
            .map(|t| (t, e0 * (t0 / t).sqrt()))
            .filter(|&(_, y)| y >= y0 && y <= y1)
            .collect();
        let grey = RGBColor(150, 150, 150);
        chart
            .draw_series(LineSeries::new(slope, grey.stroke_width(1)))
            .map_err(e)?
            .label("1/sqrt(t) through the first path-traced point")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey));
    }
    for s in &all {
        let colour = s.colour;
        let line = chart
            .draw_series(LineSeries::new(s.points.clone(), colour.stroke_width(2)))
            .map_err(e)?
            .label(s.label.clone());
        // The legend shows the line with the series' marker on it.
        let stroke = colour.stroke_width(2);
        let path = move |x: i32, y: i32| {
            EmptyElement::at((x, y)) + PathElement::new(vec![(0, 0), (24, 0)], stroke)
        };
        match s.marker {
            Marker::Square => line.legend(move |(x, y)| {
                path(x, y) + Rectangle::new([(9, -3), (15, 3)], colour.filled())
            }),
            Marker::Circle => {
                line.legend(move |(x, y)| path(x, y) + Circle::new((12, 0), 4, colour.filled()))
            }
            Marker::Triangle => line.legend(move |(x, y)| {
                path(x, y) + TriangleMarker::new((12, 0), 6, colour.filled())
            }),
        };
        let pts = s.points.iter().copied();
        match s.marker {
            Marker::Square => chart
                .draw_series(pts.map(|p| {
                    EmptyElement::at(p) + Rectangle::new([(-3, -3), (3, 3)], colour.filled())
                }))
                .map(|_| ()),
            Marker::Circle => chart
                .draw_series(pts.map(|p| Circle::new(p, 4, colour.filled())))
                .map(|_| ()),
            Marker::Triangle => chart
                .draw_series(pts.map(|p| TriangleMarker::new(p, 6, colour.filled())))
                .map(|_| ()),
        }
        .map_err(e)?;
        let style = TextStyle::from(("sans-serif", 12)).color(&colour);
        chart
            .draw_series(
                s.points
                    .iter()
                    .zip(&s.point_labels)
                    .filter(|(_, l)| !l.is_empty())
                    .map(|(&p, l)| {
                        EmptyElement::at(p) + Text::new(l.clone(), (6, -16), style.clone())
                    }),
            )
            .map_err(e)?;
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerLeft)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmark::Errors;

    fn row(method: Method, shading: Option<Shading>, spp: Option<u32>, t: f64, e: f64) -> BenchRow {
        BenchRow {
            method,
            shading,
            tessellation: shading.map(|_| 1.0),
            triangles: 10,
            spp,
            seconds: t,
            errors: Errors {
                rmse: e,
                relmse: e,
                flip: e,
            },
            ambient: None,
        }
    }

    #[test]
    fn writes_png_and_svg_with_labels() {
        let rows = vec![
            row(Method::PathTracer, None, Some(1), 0.1, 0.2),
            row(Method::PathTracer, None, Some(2), 0.2, 0.14),
            row(Method::Local, Some(Shading::Phong), None, 0.01, 0.3),
            row(
                Method::LocalFittedAmbient,
                Some(Shading::Phong),
                None,
                0.01,
                0.1,
            ),
            // Zero error cannot be drawn on log axes and is skipped, not an error.
            row(Method::Local, Some(Shading::Flat), None, 0.01, 0.0),
        ];
        let dir = tempfile::tempdir().unwrap();
        let (png, svg) = (dir.path().join("c.png"), dir.path().join("c.svg"));
        draw(&rows, "test chart", &png).unwrap();
        draw(&rows, "test chart", &svg).unwrap();
        let image = image::open(&png).unwrap().to_rgb8();
        assert_eq!(image.dimensions(), SIZE);
        // Text was drawn: the embedded font loaded (dark pixels near the title row).
        let dark_in_title = (0..SIZE.0)
            .flat_map(|x| (0..30).map(move |y| (x, y)))
            .filter(|&(x, y)| image.get_pixel(x, y).0[0] < 100)
            .count();
        assert!(
            dark_in_title > 50,
            "title not drawn: {dark_in_title} dark pixels"
        );
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(
            text.contains("path tracer (1-2 spp)"),
            "legend names the spp range"
        );
        assert!(text.contains("local phong + fitted ambient"));
        assert!(text.contains("1/sqrt(t)"));
    }

    #[test]
    fn legend_markers_tessellation_labels_small_ticks_and_a_zero_fit() {
        let pt = |spp: u32, t: f64, e: f64| row(Method::PathTracer, None, Some(spp), t, e);
        let local = |method: Method, tess: f64, t: f64, e: f64| BenchRow {
            tessellation: Some(tess),
            ambient: (method == Method::LocalFittedAmbient).then_some(glam::Vec3::ZERO),
            ..row(method, Some(Shading::Phong), None, t, e)
        };
        let rows = vec![
            pt(1, 0.1, 0.05),
            pt(4, 0.4, 0.012),
            pt(16, 1.6, 0.004),
            local(Method::Local, 1.0, 0.01, 0.03),
            local(Method::Local, 2.0, 0.02, 0.02),
            local(Method::Local, 4.0, 0.04, 0.015),
            local(Method::LocalFittedAmbient, 1.0, 0.01, 0.03),
        ];
        let dir = tempfile::tempdir().unwrap();
        let svg = dir.path().join("c.svg");
        draw(&rows, "t", &svg).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        // Three circles on the local series and one on its legend line.
        assert_eq!(text.matches("<circle").count(), 4, "{text}");
        // Every <text> element's content (plotters writes it on its own line).
        let texts: Vec<&str> = text
            .split("<text")
            .skip(1)
            .filter_map(|t| Some(t.split_once('>')?.1.split('<').next()?.trim()))
            .collect();
        for label in ["x1", "x2", "x4"] {
            assert!(
                texts.contains(&label),
                "tessellation label {label} missing: {texts:?}"
            );
        }
        // Labels below 0.01, where the last path-traced point is.
        assert!(texts.contains(&"0.005"), "no y label below 0.01: {texts:?}");
        assert!(text.contains("= 0 (best with no global ambient at all)"));
        // The minor grid is drawn in its own faint grey, at most 6 lines per decade per axis.
        let minor = text.matches("stroke=\"#EEEEEE\"").count();
        assert!(minor > 0 && minor <= 6 * 6, "{minor} minor grid lines");
        // The PNG draws the same.
        draw(&rows, "t", &dir.path().join("c.png")).unwrap();
    }

    #[test]
    fn log_key_points_are_1_2_5_per_decade() {
        let (bold, light) = log_key_points(0.0025, 0.35);
        let close = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12 * y)
        };
        assert!(
            close(&bold, &[0.005, 0.01, 0.02, 0.05, 0.1, 0.2]),
            "{bold:?}"
        );
        assert_eq!(light.len(), 6 + 6 + 1);
    }

    #[test]
    fn tick_labels_keep_small_values() {
        assert_eq!(tick(0.0003), "0.0003");
        assert_eq!(tick(0.02), "0.02");
        assert_eq!(tick(0.5), "0.5");
        assert_eq!(tick(0.11), "0.11");
        assert_eq!(tick(5.0), "5");
        assert_eq!(tick(20.0), "20");
    }

    #[test]
    fn nothing_to_plot_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let rows = vec![row(Method::Local, Some(Shading::Flat), None, 0.0, 0.1)];
        assert!(draw(&rows, "t", &dir.path().join("c.png")).is_err());
    }
}
