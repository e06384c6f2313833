//! How a render's cost grows with the scene and the image, so a user can predict a render
//! before starting it: whole `illum render` processes (load, build, render, write a PNG) of
//! 10k, 100k, 1M and 10M triangles at 256², 1080p and 4K, locally (lavapipe) and globally (the
//! path tracer), with wall time and peak memory, and the growth exponents fitted to them.
//!
//! `cargo bench --bench growth` (the full table; the 10M × 4K global cell alone takes about a
//! minute on two cores), `cargo bench --bench growth -- --quick` (10k–1M at 256² and 1080p),
//! `-- --spp N` (path tracer samples a pixel, 4 by default). Needs `/usr/bin/time` (Debian's
//! `time`) for the peak resident memory of each process. The table is docs/performance.md's
//! "How cost grows".
//!
//! The scene: four UV spheres of N/4 triangles each in a 2 × 2 block on a floor, one point
//! light; the camera frames the block, so the spheres fill about half of the image. Its
//! tessellation is the only thing that changes with N, and the camera only its pixel count.

use std::path::Path;
use std::process::Command;

const TRIANGLES: [u64; 4] = [10_000, 100_000, 1_000_000, 10_000_000];
const SIZES: [(&str, u32, u32); 3] = [
    ("256²", 256, 256),
    ("1080p", 1920, 1080),
    ("4K", 3840, 2160),
];

/// One measured process.
struct Cell {
    triangles: u64,
    pixels: u64,
    seconds: f64,
    peak_mib: f64,
}

/// Stacks and slices of a sphere of about `triangles` triangles (2·stacks·slices, slices =
/// 2·stacks, less the 2·slices degenerate ones at the poles).
fn sphere_tessellation(triangles: u64) -> (u64, u64) {
    let stacks = ((triangles as f64 / 4.0).sqrt().round() as u64).max(2);
    (stacks, 2 * stacks)
}

fn scene_toml(triangles: u64) -> (String, u64) {
    let (stacks, slices) = sphere_tessellation(triangles / 4);
    let per_sphere = 2 * stacks * slices - 2 * slices;
    let mut text = String::from(
        "[camera]\neye = [0.0, 3.0, 7.0]\ntarget = [0.0, 0.0, 0.0]\nfovy = 40.0\nnear = 1.0\n\
         far = 30.0\n\n[[light]]\nposition = [-3.0, 5.0, 4.0, 1.0]\n\n[[object]]\n\
         name = \"floor\"\nmesh = { kind = \"plane\", size = 12.0 }\ntranslate = [0.0, -1.0, 0.0]\n\
         material = { diffuse = [0.6, 0.6, 0.6] }\n",
    );
    for (i, (x, z)) in [(-1.1, -1.1), (1.1, -1.1), (-1.1, 1.1), (1.1, 1.1)]
        .iter()
        .enumerate()
    {
        text += &format!(
            "\n[[object]]\nname = \"sphere{i}\"\nmesh = {{ kind = \"sphere\", stacks = {stacks}, \
             slices = {slices} }}\ntranslate = [{x}, 0.0, {z}]\nmaterial = \"brass\"\n"
        );
    }
    (text, 4 * per_sphere + 2)
}

/// Runs `illum render` under `/usr/bin/time`; wall seconds and peak resident MiB.
fn measure(scene: &Path, mode: &str, width: u32, height: u32, spp: u32, dir: &Path) -> (f64, f64) {
    let out = dir.join(format!("{mode}-{width}.png"));
    let o = Command::new("/usr/bin/time")
        .args(["-f", "growth: %e s %M KiB"])
        .arg(env!("CARGO_BIN_EXE_illum"))
        .arg("render")
        .arg(scene)
        .args(["--mode", mode, "--no-progress", "-q"])
        .args([
            "--width",
            &width.to_string(),
            "--height",
            &height.to_string(),
        ])
        .args(["--spp", &spp.to_string(), "-o"])
        .arg(&out)
        .output()
        .expect("/usr/bin/time (Debian's `time`)");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "illum render failed: {err}");
    let line = err
        .lines()
        .rev()
        .find(|l| l.starts_with("growth: "))
        .expect("time's line");
    let words: Vec<&str> = line.split_whitespace().collect();
    let seconds: f64 = words[1].parse().unwrap();
    let kib: f64 = words[3].parse().unwrap();
    (seconds, kib / 1024.0)
}

/// The least-squares slope of log y against log x.
fn exponent(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|&(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let cov: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let var: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    cov / var
}

/// Least squares `seconds ≈ c₀ + c₁·triangles + c₂·pixels` over all cells: the fixed cost, the
/// cost a triangle and the cost a pixel, for predicting a render from its two sizes.
fn linear_model(cells: &[Cell]) -> [f64; 3] {
    let rows: Vec<[f64; 3]> = cells
        .iter()
        .map(|c| [1.0, c.triangles as f64 / 1e6, c.pixels as f64 / 1e6])
        .collect();
    let mut a = [[0.0f64; 4]; 3];
    for (row, c) in rows.iter().zip(cells) {
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] += row[i] * row[j];
            }
            a[i][3] += row[i] * c.seconds;
        }
    }
    // Gauss-Jordan on the 3×3 normal equations; the columns are in millions, so all three are
    // of a size and the system is well conditioned.
    for col in 0..3 {
        let pivot = (col..3)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap();
        a.swap(col, pivot);
        let p = a[col][col];
        for v in &mut a[col] {
            *v /= p;
        }
        for r in 0..3 {
            if r != col {
                let f = a[r][col];
                let pivot_row = a[col];
                for (v, pv) in a[r].iter_mut().zip(pivot_row) {
                    *v -= f * pv;
                }
            }
        }
    }
    [a[0][3], a[1][3] / 1e6, a[2][3] / 1e6]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let spp: u32 = args
        .iter()
        .position(|a| a == "--spp")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(4);
    let dir = tempfile::tempdir().unwrap();
    let triangle_counts: &[u64] = if quick { &TRIANGLES[..3] } else { &TRIANGLES };
    let sizes = if quick { &SIZES[..2] } else { &SIZES[..] };
    for (mode, what) in [
        ("local", "local (lavapipe, Gouraud, 1 light)"),
        ("global", "path tracer"),
    ] {
        let what = if mode == "global" {
            format!("{what}, {spp} spp")
        } else {
            what.to_string()
        };
        println!("\n{what}: whole process, wall s / peak MiB\n");
        let header: Vec<&str> = sizes.iter().map(|s| s.0).collect();
        println!("| triangles | {} |", header.join(" | "));
        println!("| ---: |{}", " ---: |".repeat(sizes.len()));
        let mut cells = Vec::new();
        for &n in triangle_counts {
            let (text, exact) = scene_toml(n);
            let scene = dir.path().join(format!("growth-{n}.toml"));
            std::fs::write(&scene, text).unwrap();
            let mut row = Vec::new();
            for &(_, w, h) in sizes {
                let (seconds, peak_mib) = measure(&scene, mode, w, h, spp, dir.path());
                row.push(format!("{seconds:.2} s / {peak_mib:.0} MiB"));
                cells.push(Cell {
                    triangles: exact,
                    pixels: u64::from(w) * u64::from(h),
                    seconds,
                    peak_mib,
                });
            }
            println!("| {exact} | {} |", row.join(" | "));
        }
        println!();
        for &(name, w, h) in sizes {
            let px = u64::from(w) * u64::from(h);
            let at: Vec<&Cell> = cells.iter().filter(|c| c.pixels == px).collect();
            let time: Vec<(f64, f64)> =
                at.iter().map(|c| (c.triangles as f64, c.seconds)).collect();
            let mem: Vec<(f64, f64)> = at
                .iter()
                .map(|c| (c.triangles as f64, c.peak_mib))
                .collect();
            println!(
                "at {name}: time ∝ triangles^{:.2}, peak memory ∝ triangles^{:.2}",
                exponent(&time),
                exponent(&mem)
            );
        }
        let [fixed, per_triangle, per_pixel] = linear_model(&cells);
        println!(
            "predict: {fixed:.2} s + {:.3} µs a triangle + {:.3} µs a pixel",
            per_triangle * 1e6,
            per_pixel * 1e6
        );
        for &n in triangle_counts {
            let at: Vec<&Cell> = cells
                .iter()
                .filter(|c| c.triangles == scene_toml(n).1)
                .collect();
            let time: Vec<(f64, f64)> = at.iter().map(|c| (c.pixels as f64, c.seconds)).collect();
            let mem: Vec<(f64, f64)> = at.iter().map(|c| (c.pixels as f64, c.peak_mib)).collect();
            println!(
                "at {n} triangles: time ∝ pixels^{:.2}, peak memory ∝ pixels^{:.2}",
                exponent(&time),
                exponent(&mem)
            );
        }
    }
}
