//! `bench.csv`: one row per measurement, the numbers behind the chart.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{BenchError, BenchReport, BenchRow, chart};
use crate::scene::Shading;

/// The CSV's first line. `tessellation` is the factor on the scene's primitives (1 = as the
/// file has them), `ambient` the fitted global ambient (R G B) on fitted rows.
pub const CSV_HEADER: &str =
    "method,shading,tessellation,spp,seconds,rmse,relmse,flip,triangles,ambient";

fn shading_name(s: Shading) -> &'static str {
    match s {
        Shading::Flat => "flat",
        Shading::Gouraud => "gouraud",
        Shading::Phong => "phong",
    }
}

fn csv_row(row: &BenchRow) -> String {
    let opt = |v: Option<String>| v.unwrap_or_default();
    format!(
        "{},{},{},{},{:.6},{:.6e},{:.6e},{:.6},{},{}",
        row.method.name(),
        opt(row.shading.map(|s| shading_name(s).to_owned())),
        opt(row.tessellation.map(|t| t.to_string())),
        opt(row.spp.map(|s| s.to_string())),
        row.seconds,
        row.errors.rmse,
        row.errors.relmse,
        row.errors.flip,
        row.triangles,
        opt(row.ambient.map(|a| format!("{} {} {}", a.x, a.y, a.z))),
    )
}

/// The CSV text of `rows`, header first.
pub fn write_csv(rows: &[BenchRow]) -> String {
    let mut text = String::new();
    writeln!(text, "{CSV_HEADER}").expect("writing to a String");
    for row in rows {
        writeln!(text, "{}", csv_row(row)).expect("writing to a String");
    }
    text
}

/// Writes `bench.csv`, `bench.png` and `bench.svg` into `dir`; returns their paths.
pub fn write_report(report: &BenchReport, dir: &Path) -> Result<Vec<PathBuf>, BenchError> {
    let csv = dir.join("bench.csv");
    std::fs::write(&csv, write_csv(&report.rows)).map_err(|source| BenchError::Io {
        path: csv.clone(),
        action: "write",
        source,
    })?;
    let title = format!(
        "{} ({}x{}): time against error",
        report.scene, report.width, report.height
    );
    let png = dir.join("bench.png");
    let svg = dir.join("bench.svg");
    chart::draw(&report.rows, &title, &png)?;
    chart::draw(&report.rows, &title, &svg)?;
    Ok(vec![csv, png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmark::{Errors, Method};

    #[test]
    fn csv_has_one_line_per_row_and_every_column() {
        let rows = vec![
            BenchRow {
                method: Method::PathTracer,
                shading: None,
                tessellation: None,
                triangles: 36,
                spp: Some(4),
                seconds: 0.5,
                errors: Errors {
                    rmse: 0.1,
                    relmse: 0.2,
                    flip: 0.3,
                },
                ambient: None,
            },
            BenchRow {
                method: Method::LocalFittedAmbient,
                shading: Some(Shading::Phong),
                tessellation: Some(0.5),
                triangles: 100,
                spp: None,
                seconds: 0.01,
                errors: Errors {
                    rmse: 0.05,
                    relmse: 0.06,
                    flip: 0.07,
                },
                ambient: Some(glam::Vec3::new(0.1, 0.2, 0.3)),
            },
        ];
        let text = write_csv(&rows);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        let columns = CSV_HEADER.split(',').count();
        assert!(
            lines.iter().all(|l| l.split(',').count() == columns),
            "{text}"
        );
        assert!(lines[1].starts_with("path-tracer,,,4,0.500000,1.000000e-1"));
        assert!(lines[2].starts_with("local-fitted-ambient,phong,0.5,,"));
        assert!(lines[2].ends_with(",100,0.1 0.2 0.3"));
    }
}
