//! The ray sets both tracer benchmarks use, chosen so that figures compare with other tracers:
//! coherent = a square of pinhole rays (vertical FOV 39.3077°) from `eye` towards `target`;
//! incoherent = origins uniform in a box, directions uniform on the sphere (hashed, so every
//! run traces the same rays). Also the triangle soup of a scene's objects.

use glam::Vec3;

fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x21f0_aaad);
    x ^= x >> 15;
    x = x.wrapping_mul(0x735a_2d97);
    x ^ (x >> 15)
}

fn unit(i: u32, k: u32) -> f32 {
    (hash(i.wrapping_mul(4).wrapping_add(k) ^ 0x9e37_79b9) >> 8) as f32 / (1u32 << 24) as f32
}

/// `n` (rounded down to a square) pinhole rays, row by row from the top left.
pub fn coherent(n: usize, eye: Vec3, target: Vec3) -> Vec<(Vec3, Vec3)> {
    let side = (n as f64).sqrt() as usize;
    let fwd = (target - eye).normalize();
    let right = fwd.cross(Vec3::Y).normalize();
    let up = right.cross(fwd);
    let half = (39.3077f32.to_radians() / 2.0).tan();
    (0..side * side)
        .map(|i| {
            let (x, y) = ((i % side) as f32, (i / side) as f32);
            let sx = (2.0 * (x + 0.5) / side as f32 - 1.0) * half;
            let sy = (1.0 - 2.0 * (y + 0.5) / side as f32) * half;
            (eye, (fwd + sx * right + sy * up).normalize())
        })
        .collect()
}

/// `n` rays with origins uniform in the box `[lo, hi]` and directions uniform on the sphere.
pub fn incoherent(n: usize, lo: Vec3, hi: Vec3) -> Vec<(Vec3, Vec3)> {
    (0..n as u32)
        .map(|i| {
            let o = lo + (hi - lo) * Vec3::new(unit(i, 0), unit(i, 1), unit(i, 2));
            let z = 1.0 - 2.0 * unit(i, 3);
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = 2.0 * std::f32::consts::PI * unit(i ^ 0x5555, 3);
            (o, Vec3::new(r * phi.cos(), r * phi.sin(), z))
        })
        .collect()
}

/// Every triangle of `objects`, in object space (the benchmarks' objects have no transform).
pub fn triangles(objects: &[illum::scene::Object]) -> Vec<[Vec3; 3]> {
    objects
        .iter()
        .flat_map(|o| (0..o.mesh.triangle_count()).map(|t| o.mesh.triangle(t)))
        .collect()
}
