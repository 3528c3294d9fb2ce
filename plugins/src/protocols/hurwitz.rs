//! Whether the companion matrix A(k_1, …, k_{d}) of (41) is Hurwitz.
//!
//! A(k) has the characteristic polynomial λ^d + k_d λ^{d−1} + ⋯ + k_2 λ + k_1, so it is Hurwitz
//! (every eigenvalue in the open left half plane) exactly when that polynomial is: the
//! Routh–Hurwitz criterion, with no sign change and no zero in the first column of the Routh
//! array.

/// Whether A(k_1, …, k_d) is Hurwitz (`gains` = [k_1, …, k_d]; d = 0 is trivially Hurwitz).
pub fn is_hurwitz(gains: &[f64]) -> bool {
    let d = gains.len();
    if d == 0 {
        return true;
    }
    if !gains.iter().all(|g| g.is_finite()) {
        return false;
    }
    // polynomial coefficients from the highest power: 1, k_d, k_{d-1}, …, k_1
    let mut coeffs = Vec::with_capacity(d + 1);
    coeffs.push(1.0);
    coeffs.extend(gains.iter().rev());
    routh_stable(&coeffs)
}

/// The Routh–Hurwitz test for a₀ λⁿ + a₁ λⁿ⁻¹ + ⋯ + aₙ with a₀ > 0.
fn routh_stable(a: &[f64]) -> bool {
    let n = a.len() - 1;
    if a.iter().any(|c| *c <= 0.0) {
        return false; // a necessary condition, and it keeps the array free of zero pivots here
    }
    let width = n / 2 + 1;
    let row = |start: usize| -> Vec<f64> { (0..width).map(|k| a.get(start + 2 * k).copied().unwrap_or(0.0)).collect() };
    let (mut upper, mut lower) = (row(0), row(1));
    for _ in 1..n {
        let pivot = lower[0];
        if pivot <= 0.0 {
            return false;
        }
        let next: Vec<f64> = (0..width)
            .map(|k| {
                let b = upper.get(k + 1).copied().unwrap_or(0.0);
                let c = lower.get(k + 1).copied().unwrap_or(0.0);
                (pivot * b - upper[0] * c) / pivot
            })
            .collect();
        upper = lower;
        lower = next;
    }
    lower[0] > 0.0
}

/// The companion matrix A(k_1, …, k_d) of (41).
pub fn companion(gains: &[f64]) -> nalgebra::DMatrix<f64> {
    let d = gains.len();
    let mut a = nalgebra::DMatrix::zeros(d, d);
    for i in 0..d.saturating_sub(1) {
        a[(i, i + 1)] = 1.0;
    }
    for (j, k) in gains.iter().enumerate() {
        a[(d - 1, j)] = -k;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn known_polynomials() {
        assert!(is_hurwitz(&[]));
        assert!(is_hurwitz(&[2.0])); // λ + 2
        assert!(!is_hurwitz(&[0.0])); // λ: a pole at 0
        assert!(is_hurwitz(&[2.0, 3.0])); // λ² + 3λ + 2 = (λ+1)(λ+2)
        assert!(!is_hurwitz(&[2.0, -3.0]));
        assert!(is_hurwitz(&[6.0, 11.0, 6.0])); // (λ+1)(λ+2)(λ+3)
        assert!(!is_hurwitz(&[6.0, 1.0, 1.0])); // λ³ + λ² + λ + 6: a₁a₂ < a₃
    }

    proptest! {
        /// The Routh test agrees with the eigenvalues of the companion matrix.
        #[test]
        fn agrees_with_the_eigenvalues(gains in proptest::collection::vec(-1.0f64..8.0, 1..6)) {
            let eig = companion(&gains).complex_eigenvalues();
            let max_re = eig.iter().map(|c| c.re).fold(f64::NEG_INFINITY, f64::max);
            // away from the boundary, where rounding could decide
            prop_assume!(max_re.abs() > 1e-6);
            prop_assert_eq!(is_hurwitz(&gains), max_re < 0.0, "gains {:?}, max Re λ = {}", gains, max_re);
        }
    }
}
