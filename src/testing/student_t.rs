//! Student's t distribution: the two-sided p-value of a t statistic, through the regularised
//! incomplete beta function (continued fraction, modified Lentz; Press et al., Numerical Recipes,
//! ch. 6.4) and a Lanczos log-gamma (g = 7, 9 terms).

/// Two-sided p-value `P(|T| ≥ |t|)` for Student's t with `dof` degrees of freedom (`dof > 0`).
pub fn two_sided_p(t: f64, dof: f64) -> f64 {
    if t.is_nan() || dof.is_nan() || dof <= 0.0 {
        return f64::NAN;
    }
    if t.is_infinite() {
        return 0.0;
    }
    // P(|T| ≥ t) = I_{ν/(ν+t²)}(ν/2, 1/2); 1 − x is passed separately to keep its digits when
    // x is within rounding of 1 (large ν, small t).
    let (x, one_minus_x) = (dof / (dof + t * t), t * t / (dof + t * t));
    regularized_incomplete_beta(x, one_minus_x, 0.5 * dof, 0.5)
}

/// `I_x(a, b)` for `a, b > 0`, `x` in [0, 1], given `y = 1 − x` accurately as well.
fn regularized_incomplete_beta(x: f64, y: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if y <= 0.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * y.ln();
    let front = ln_front.exp();
    // The continued fraction converges fast for x < (a + 1) / (a + b + 2); use symmetry beyond.
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_continued_fraction(x, a, b) / a
    } else {
        1.0 - front * beta_continued_fraction(y, b, a) / b
    }
}

fn beta_continued_fraction(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    const EPS: f64 = 1e-15;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=300 {
        let m = m as f64;
        let m2 = 2.0 * m;
        // Even step.
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        h *= d * c;
        // Odd step.
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let step = d * c;
        h *= step;
        if (step - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

/// `ln Γ(x)` for `x > 0` (Lanczos, g = 7; relative error about 1e-15).
fn ln_gamma(x: f64) -> f64 {
    const COEFFICIENTS: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 − x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let series = COEFFICIENTS[1..]
        .iter()
        .enumerate()
        .fold(COEFFICIENTS[0], |s, (i, c)| s + c / (x + i as f64 + 1.0));
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + series.ln()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn close(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol, "{a} vs {b}");
    }

    #[test]
    fn ln_gamma_known_values() {
        close(ln_gamma(1.0), 0.0, 1e-13);
        close(ln_gamma(5.0), 24f64.ln(), 1e-13);
        close(ln_gamma(0.5), PI.sqrt().ln(), 1e-13);
        close(ln_gamma(100.5), 361.435_540_467_777_6, 1e-9);
    }

    #[test]
    fn matches_closed_forms_for_one_two_and_three_degrees() {
        for &t in &[0.0, 0.3, 1.0, 2.5, 7.0, 40.0] {
            // ν = 1 (Cauchy): P(|T| ≥ t) = 1 − 2 atan(t) / π.
            close(two_sided_p(t, 1.0), 1.0 - 2.0 * f64::atan(t) / PI, 1e-12);
            // ν = 2: 1 − t / sqrt(2 + t²).
            close(two_sided_p(t, 2.0), 1.0 - t / (2.0 + t * t).sqrt(), 1e-12);
            // ν = 3: 1 − (2/π)(t / (√3 (1 + t²/3)) + atan(t / √3)).
            let s3 = 3f64.sqrt();
            let cdf = t / (s3 * (1.0 + t * t / 3.0)) + f64::atan(t / s3);
            close(two_sided_p(t, 3.0), 1.0 - 2.0 * cdf / PI, 1e-12);
        }
    }

    #[test]
    fn large_dof_approaches_the_normal() {
        // Normal two-sided tails: 0.05 at 1.959963985, 5.733e-7 at 5. At ν = 10⁶ the t tail
        // is larger by about (t³ + t) φ(t) / (2ν): 2.8e-7 at 1.96, 1.7e-4 relative at 5.
        close(two_sided_p(1.959_963_985, 1e6), 0.05, 5e-7);
        let p5 = two_sided_p(5.0, 1e6);
        assert!((p5 / 5.733_031_437_583_892e-7 - 1.0).abs() < 5e-4, "{p5}");
        // Realistic Welch degrees of freedom (tens of thousands of samples) stay accurate.
        close(two_sided_p(0.0, 3e4), 1.0, 1e-12);
        assert_eq!(two_sided_p(f64::INFINITY, 10.0), 0.0);
        assert!(two_sided_p(1.0, 0.0).is_nan());
    }
}
