//! Where samples go: error-driven allocation's plan ([`super::TraceOptions::distribute`]) and
//! adaptive sampling's convergence test ([`super::TraceOptions::adaptive`]).

use super::film::{Film, Pixel};
use super::lights::luminance;

/// Sample targets for error-driven allocation: every pixel has `base` samples; the rest of a
/// budget of `spp` a pixel on average goes out in proportion to each pixel's standard
/// deviation (the root of the sum over channels of one sample's variance, since image error
/// is measured per channel), at most `15·base` extra a pixel, in multiples of 8 (one packet).
/// What the capped pixels cannot take is shared among the others (water-filling).
///
/// With `n_i ∝ σ_i` the sum of the pixels' variances `Σ σ_i²/n_i` is smallest for the total
/// (Neyman allocation); on the Cornell box a few hundred pixels on the light's edges hold a
/// third of a uniform render's squared error.
pub fn plan(film: &Film, base: u32, spp: u32) -> Vec<u32> {
    let (pixels, width) = (&film.pixels, film.width as usize);
    let own: Vec<f64> = (0..pixels.len())
        .map(|i| film.sample_variance(i).iter().sum::<f64>().sqrt())
        .collect();
    // A pixel whose first samples all missed rare bright paths looks converged: its share is
    // at least the mean deviation around it, and a quarter of the image's median.
    let mut sorted = own.clone();
    sorted.sort_by(f64::total_cmp);
    let floor = 0.25 * sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    let height = pixels.len() / width.max(1);
    let sigma: Vec<f64> = (0..pixels.len())
        .map(|i| {
            let (x, y) = (i % width, i / width);
            let (mut sum, mut n) = (0.0, 0.0);
            for yy in y.saturating_sub(1)..(y + 2).min(height) {
                for xx in x.saturating_sub(1)..(x + 2).min(width) {
                    sum += own[yy * width + xx];
                    n += 1.0;
                }
            }
            own[i].max(sum / n).max(floor)
        })
        .collect();
    let cap = 15.0 * base as f64;
    let budget = (spp - base) as f64 * pixels.len() as f64;
    let mut capped = vec![false; pixels.len()];
    // Extra samples per unit of deviation among the pixels not capped.
    let mut rate = 0.0;
    for _ in 0..32 {
        let (mut left, mut free_sigma) = (budget, 0.0);
        for (&s, &c) in sigma.iter().zip(&capped) {
            if c {
                left -= cap;
            } else {
                free_sigma += s;
            }
        }
        if free_sigma <= 0.0 || left <= 0.0 {
            break;
        }
        rate = left / free_sigma;
        let mut more = false;
        for (&s, c) in sigma.iter().zip(capped.iter_mut()) {
            if !*c && s * rate > cap {
                *c = true;
                more = true;
            }
        }
        if !more {
            break;
        }
    }
    let uniform = sigma.iter().all(|&s| s == 0.0);
    sigma
        .iter()
        .zip(&capped)
        .map(|(&s, &c)| {
            let extra = if uniform {
                (spp - base) as f64
            } else if c {
                cap
            } else {
                (s * rate).min(cap)
            };
            base + (extra / 8.0).round() as u32 * 8
        })
        .collect()
}

pub fn mark_converged(pixels: &[Pixel], converged: &mut [bool], threshold: f32) {
    for (p, c) in pixels.iter().zip(converged.iter_mut()) {
        if *c {
            continue;
        }
        let m = p.mean();
        let mean = luminance(glam::Vec3::new(m[0] as f32, m[1] as f32, m[2] as f32)) as f64;
        let se = p.lum_variance_of_mean().sqrt();
        *c = se <= threshold as f64 * mean.max(1e-3);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trace::film::FilmLayers;

    /// A film of `n` pixels, each with `count` samples alternating 1 ± √v (sample variance
    /// v·count/(count−1)).
    fn film_with_variances(width: u32, variances: &[f64], count: u32) -> Film {
        let height = variances.len() as u32 / width;
        let layers = FilmLayers {
            sum_sq: true,
            aovs: false,
        };
        let mut film = Film::new(width, height, layers).unwrap();
        for (i, &v) in variances.iter().enumerate() {
            let d = v.sqrt();
            for k in 0..count {
                let x = if k % 2 == 0 { 1.0 + d } else { 1.0 - d };
                film.pixels[i].sum = film.pixels[i].sum.map(|s| s + x);
                film.sum_sq[i] = film.sum_sq[i].map(|s| s + x * x);
                film.pixels[i].count += 1;
            }
        }
        film
    }

    /// Extra samples go in proportion to each pixel's standard deviation, in whole packets,
    /// capped at 16 times the first share (what the cap leaves goes to the others); a pixel
    /// that looks converged among noisy neighbours still gets a share; the total stays near
    /// the budget.
    #[test]
    fn plan_shares_by_standard_deviation_within_the_budget() {
        let (width, base) = (50, 16);
        let mut variances = vec![0.01; 1000];
        variances[60] = 0.04; // twice the deviation of the others
        variances[500] = 0.0; // looks converged
        variances[999] = 1e6; // an outlier in a corner: capped
        let film = film_with_variances(width, &variances, base);
        let plan = plan(&film, base, 32);
        assert!(plan.iter().all(|&n| n >= base && (n - base) % 8 == 0));
        assert_eq!(plan[999], 16 * base);
        assert!(plan[60] > plan[200], "{} vs {}", plan[60], plan[200]);
        assert!(plan[500] > base, "{}", plan[500]);
        let total: u64 = plan.iter().map(|&n| n as u64).sum();
        let budget = 32 * 1000;
        assert!(total.abs_diff(budget) <= 8 * 1000, "{total}");
        assert!(
            plan[200] > base,
            "the cap's leftovers are shared: {}",
            plan[200]
        );
    }
}
