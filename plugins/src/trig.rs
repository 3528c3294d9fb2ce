//! Exact derivatives of sine and cosine.

/// (sin(θ + kπ/2), cos(θ + kπ/2)) from (sin θ, cos θ), exactly (no new rounding): the k-th
/// derivatives of sin and cos at θ, since d/dθ (sin θ, cos θ) = (cos θ, −sin θ).
pub(crate) fn quarter_turns((sin, cos): (f64, f64), k: usize) -> (f64, f64) {
    match k % 4 {
        0 => (sin, cos),
        1 => (cos, -sin),
        2 => (-sin, -cos),
        _ => (-cos, sin),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against sin and cos of θ + kπ/2, which differ only by the rounding of the shifted angle.
    #[test]
    fn are_the_shifted_sine_and_cosine() {
        for theta in [-7.3, -1.0, 0.0, 0.4, 2.9, 11.0] {
            for k in 0..9 {
                let (s, c) = quarter_turns(f64::sin_cos(theta), k);
                let (es, ec) = (theta + k as f64 * std::f64::consts::FRAC_PI_2).sin_cos();
                let tol = 8.0 * f64::EPSILON * (theta.abs() + k as f64 * 2.0 + 1.0);
                assert!(
                    (s - es).abs() <= tol && (c - ec).abs() <= tol,
                    "θ = {theta}, k = {k}: ({s}, {c}) vs ({es}, {ec})"
                );
            }
        }
    }
}
