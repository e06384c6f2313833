#[path = "../tests/trace_support/mod.rs"]
#[allow(dead_code)]
mod common;
use glam::Vec4;
use illum::trace::{TraceOptions, render};
fn main() {
    let spp: u32 = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(256);
    let reference = common::cbox_reference();
    let scene = common::cbox_scene(256);
    let mut opts = TraceOptions::from_scene(&scene);
    opts.spp = spp;
    opts.threads = Some(2);
    let out = render(&scene, &opts).expect("render");
    let img = &out.rendered.color;
    println!("spp {spp} RMSE {:.5} mean ours {:?} ref {:?}", common::rmse(img, &reference), common::mean_rgb(img), common::mean_rgb(&reference));
    // where is the error: border pixels of edges vs interior
    let w = 256usize;
    let mut diff = illum::image::Image::new(256, 256, Vec4::ZERO);
    let mut rows = vec![0f64; 16];
    for (i, (p, q)) in img.pixels.iter().zip(&reference.pixels).enumerate() {
        let d = (*p - *q).truncate();
        rows[(i / w) / 16] += d.length_squared() as f64;
        diff.pixels[i] = ((d.abs()) * 10.0).extend(1.0);
    }
    for (k, r) in rows.iter().enumerate() { println!("rows {:3}-{:3}: rmse {:.5}", k*16, k*16+15, (r / (3.0*16.0*256.0)).sqrt()); }
    let mut big = 0; let mut big_sq = 0f64;
    for (p, q) in img.pixels.iter().zip(&reference.pixels) { let d = (*p - *q).truncate(); if d.abs().max_element() > 0.05 { big += 1; big_sq += d.length_squared() as f64; } }
    let total: f64 = img.pixels.iter().zip(&reference.pixels).map(|(p,q)| (*p-*q).truncate().length_squared() as f64).sum();
    println!("{big} pixels with |d|>0.05 carry {:.1}% of squared error; RMSE without them {:.5}", 100.0*big_sq/total, ((total-big_sq)/(3.0*65536.0)).sqrt());
    // find the light rows: pixels with ref.x > 5
    for y in 0..256u32 { let xs: Vec<u32> = (0..256).filter(|&x| reference.pixels[(y*256+x) as usize].x > 2.0).collect(); if !xs.is_empty() { println!("row {y}: light x {}..{}", xs[0], xs[xs.len()-1]); } }
    for y in [36u32, 40] { for x in 98..108u32 { let i=(y*256+x) as usize; print!("[{x}: {:.3} {:.3}] ", img.pixels[i].x, reference.pixels[i].x); } println!(); for x in 148..158u32 { let i=(y*256+x) as usize; print!("[{x}: {:.3} {:.3}] ", img.pixels[i].x, reference.pixels[i].x); } println!(); }
    for x in [128u32] { for y in 28..48u32 { let i=(y*256+x) as usize; print!("[{y}: {:.3} {:.3}] ", img.pixels[i].x, reference.pixels[i].x); } println!(); }
    common::save_png(&diff, std::path::Path::new("/tmp/cbox_diff.png"));
    common::save_png(img, std::path::Path::new("/tmp/cbox_ours.png"));
    common::save_png(&reference, std::path::Path::new("/tmp/cbox_ref.png"));
}
#[allow(dead_code)]
fn unused() {}
