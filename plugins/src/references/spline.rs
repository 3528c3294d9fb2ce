//! The minimum-snap spline through knots: among all paths ξ(t) that pass through the knots
//! (t_k, ξ_k) and start and end at rest (ξ' = ξ'' = ξ''' = 0 at t_0 and t_n), the one that
//! minimises the snap energy ∫ |ξ⁗|² dt. It is a septic polynomial on each segment, with
//! continuous derivatives up to the 6th at every interior knot (the 7th jumps there): the
//! Euler–Lagrange equation ξ⁽⁸⁾ = 0 between knots, and the natural conditions of the free
//! derivatives at interior knots, which are the continuity of ξ⁽⁴⁾, ξ⁽⁵⁾, ξ⁽⁶⁾.
//!
//! How it is computed, once, when the reference is built:
//!
//! - On a segment [t_a, t_b], T = t_b − t_a, s = (t − t_a)/T, the septic p(s) = Σ c_i sⁱ is fixed
//!   by its Hermite data y = (ξ_a, T ξ'_a, T² ξ''_a, T³ ξ'''_a, ξ_b, T ξ'_b, T² ξ''_b, T³ ξ'''_b):
//!   c = C y ([`hermite_map`]).
//! - Its snap energy is ∫ |ξ⁗|² dt = T⁻⁷ yᵀ Q y with Q = Cᵀ G C, G_ij = ∫₀¹ (sⁱ)⁗ (sʲ)⁗ ds.
//! - The unknowns are the velocity, acceleration and jerk at the interior knots; the energy is a
//!   strictly convex quadratic in them, block tridiagonal (3 × 3 blocks, one per knot, the
//!   same for the three coordinates), and its minimiser solves H u = −g, which a block
//!   Cholesky–Thomas sweep solves without pivoting (H is symmetric positive definite).
//!
//! Derivatives are exact: d^k ξ / dt^k = p^(k)(s) / T^k, from the coefficients.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::{Derivatives, MAX_ORDER};

/// The number of coefficients of a septic.
const N: usize = 8;
/// The highest derivative fixed at each end of a segment (velocity, acceleration, jerk).
const HERMITE: usize = 3;

type Matrix8 = SMatrix<f64, N, N>;
type Vector8 = SVector<f64, N>;

/// A minimum-snap septic spline through knots, at rest at both ends.
#[derive(Clone, Debug)]
pub(crate) struct SepticSpline {
    times: Vec<f64>,
    /// The first and the last knot's positions (held before and after).
    ends: [Vector3<f64>; 2],
    /// Per segment, per coordinate, the coefficients c_0..c_7 of p(s).
    segments: Vec<[[f64; N]; 3]>,
}

/// i (i − 1) ⋯ (i − j + 1): the j-th derivative of sⁱ is this times s^(i−j) (0 when j > i).
fn falling(i: usize, j: usize) -> f64 {
    if j > i { 0.0 } else { (i - j + 1..=i).map(|v| v as f64).product() }
}

/// C: the coefficients of the septic on [0, 1] with the given value and first three
/// derivatives at s = 0 (y_0..y_3) and s = 1 (y_4..y_7), c = C y.
fn hermite_map() -> Matrix8 {
    // the conditions at s = 1 on c_4..c_7, once c_0..c_3 are fixed by those at s = 0
    let m = SMatrix::<f64, 4, 4>::from_fn(|j, i| falling(i + 4, j));
    let m_inv = m.try_inverse().expect("the septic Hermite conditions are independent");
    let mut c = Matrix8::zeros();
    for j in 0..=HERMITE {
        c[(j, j)] = 1.0 / falling(j, j);
    }
    // c_4..7 = M⁻¹ (y_4..7 − P c_0..3), P_ji = falling(i, j), i < 4
    for col in 0..N {
        let low = SVector::<f64, 4>::from_fn(|i, _| c[(i, col)]);
        let rhs = SVector::<f64, 4>::from_fn(|j, _| {
            let at_one = if col == 4 + j { 1.0 } else { 0.0 };
            at_one - (0..4).map(|i| falling(i, j) * low[i]).sum::<f64>()
        });
        let high = m_inv * rhs;
        for i in 0..4 {
            c[(4 + i, col)] = high[i];
        }
    }
    c
}

/// Q = Cᵀ G C: ∫₀¹ (p⁗(s))² ds = yᵀ Q y for the septic of Hermite data y.
fn snap_energy(c: &Matrix8) -> Matrix8 {
    let g =
        Matrix8::from_fn(|i, j| if i < 4 || j < 4 { 0.0 } else { falling(i, 4) * falling(j, 4) / (i + j - 7) as f64 });
    c.transpose() * g * c
}

impl SepticSpline {
    /// The spline through `positions` at `times` (at least two, strictly increasing, finite:
    /// the caller checks them).
    pub(crate) fn through(times: &[f64], positions: &[Vector3<f64>]) -> SepticSpline {
        let n = times.len() - 1;
        let durations: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        // interior knot k (1..n) has the unknowns u_k = (h ξ', h² ξ'', h³ ξ''') in the scale h_k
        let scale = |k: usize| 0.5 * (durations[k - 1] + durations[k]);
        let c = hermite_map();
        let q = snap_energy(&c);
        let interior = n - 1;
        // H's diagonal and sub-diagonal blocks, and g (rows: the three unknowns, columns: x, y, z)
        let mut diag = vec![Matrix3::zeros(); interior];
        let mut lower = vec![Matrix3::zeros(); interior];
        let mut g = vec![Matrix3::zeros(); interior];
        for (k, &duration) in durations.iter().enumerate() {
            // y = S z for z = (ξ_a, u_a, ξ_b, u_b): y_j = (T / h)^j u_j at an interior knot
            let weight = duration.powi(-7);
            let factor = |knot: usize, j: usize| (duration / scale(knot)).powi(j as i32);
            let ends = [k, k + 1];
            for (ea, &a) in ends.iter().enumerate() {
                if a == 0 || a == n {
                    continue;
                }
                for ja in 1..=HERMITE {
                    let row = 4 * ea + ja;
                    let fa = factor(a, ja) * weight;
                    // the known positions of both ends
                    for (eb, &b) in ends.iter().enumerate() {
                        let col = 4 * eb;
                        let coefficient = fa * q[(row, col)];
                        for axis in 0..3 {
                            g[a - 1][(ja - 1, axis)] += coefficient * positions[b][axis];
                        }
                    }
                    // the unknowns of both ends
                    for (eb, &b) in ends.iter().enumerate() {
                        if b == 0 || b == n {
                            continue;
                        }
                        for jb in 1..=HERMITE {
                            let entry = fa * factor(b, jb) * q[(row, 4 * eb + jb)];
                            if b == a {
                                diag[a - 1][(ja - 1, jb - 1)] += entry;
                            } else if b == a + 1 {
                                // H[b][a] = H[a][b]ᵀ: keep the block below the diagonal
                                lower[b - 1][(jb - 1, ja - 1)] += entry;
                            }
                        }
                    }
                }
            }
        }
        let u = solve_block_tridiagonal(&diag, &lower, &g);
        // each segment's coefficients from its Hermite data
        let derivative = |knot: usize, j: usize, axis: usize| -> f64 {
            if knot == 0 || knot == n { 0.0 } else { u[knot - 1][(j - 1, axis)] / scale(knot).powi(j as i32) }
        };
        let segments = (0..n)
            .map(|k| {
                let duration = durations[k];
                std::array::from_fn(|axis| {
                    let y = Vector8::from_fn(|row, _| {
                        let (knot, j) = (k + row / 4, row % 4);
                        if j == 0 { positions[knot][axis] } else { derivative(knot, j, axis) * duration.powi(j as i32) }
                    });
                    let coefficients = c * y;
                    let mut out: [f64; N] = coefficients.into();
                    // at s = 0 the position is the knot's, exactly
                    out[0] = positions[k][axis];
                    out
                })
            })
            .collect();
        SepticSpline { times: times.to_vec(), ends: [positions[0], positions[n]], segments }
    }

    /// ξ and its derivatives to order [`MAX_ORDER`] at t; before the first knot and after the
    /// last, the end position at rest.
    pub(crate) fn derivatives(&self, t: f64) -> Derivatives {
        let mut d: Derivatives = [Vector3::zeros(); MAX_ORDER + 1];
        let b = self.times.partition_point(|&tk| tk <= t);
        if b == 0 || b == self.times.len() {
            d[0] = self.ends[usize::from(b > 0)];
            return d;
        }
        let (ta, duration) = (self.times[b - 1], self.times[b] - self.times[b - 1]);
        let s = (t - ta) / duration;
        let segment = &self.segments[b - 1];
        let mut per_time = 1.0;
        for (order, dk) in d.iter_mut().enumerate() {
            for (axis, coefficients) in segment.iter().enumerate() {
                // Horner on Σ_{i ≥ order} falling(i, order) c_i s^(i − order)
                let mut value = 0.0;
                for i in (order..N).rev() {
                    value = value * s + falling(i, order) * coefficients[i];
                }
                dk[axis] = value * per_time;
            }
            per_time /= duration;
        }
        d
    }
}

/// Solves H u = −g for H symmetric positive definite and block tridiagonal: `diag[k]` its
/// diagonal blocks, `lower[k]` the block H[k][k − 1] (`lower[0]` unused), by the block Thomas
/// sweep with a Cholesky factor of each Schur complement.
fn solve_block_tridiagonal(diag: &[Matrix3<f64>], lower: &[Matrix3<f64>], g: &[Matrix3<f64>]) -> Vec<Matrix3<f64>> {
    let m = diag.len();
    let mut schur: Vec<nalgebra::Cholesky<f64, nalgebra::U3>> = Vec::with_capacity(m);
    let mut rhs: Vec<Matrix3<f64>> = Vec::with_capacity(m);
    for k in 0..m {
        let (mut d, mut r) = (diag[k], -g[k]);
        if k > 0 {
            // eliminate u_{k−1}: D_k − L_k S⁻¹ L_kᵀ, r_k − L_k S⁻¹ r_{k−1}
            let solved_t = schur[k - 1].solve(&lower[k].transpose());
            d -= lower[k] * solved_t;
            r -= solved_t.transpose() * rhs[k - 1];
        }
        schur.push(d.cholesky().expect("the snap energy is positive definite in the knots' derivatives"));
        rhs.push(r);
    }
    let mut u = vec![Matrix3::zeros(); m];
    for k in (0..m).rev() {
        let mut r = rhs[k];
        if k + 1 < m {
            r -= lower[k + 1].transpose() * u[k + 1];
        }
        u[k] = schur[k].solve(&r);
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// 2 to 8 knots from t = 0, segments 0.2 s to 10 s long, positions within ±50 m.
    fn knots() -> impl Strategy<Value = (Vec<f64>, Vec<Vector3<f64>>)> {
        proptest::collection::vec((0.2f64..10.0, proptest::array::uniform3(-50.0f64..50.0)), 2..9).prop_map(|v| {
            let mut t = 0.0;
            let mut times = Vec::new();
            let mut positions = Vec::new();
            for (k, (dt, p)) in v.into_iter().enumerate() {
                if k > 0 {
                    t += dt;
                }
                times.push(t);
                positions.push(Vector3::from(p));
            }
            (times, positions)
        })
    }

    /// The scale of the k-th derivative: the largest |Δξ| / T^k over the segments.
    fn unit(times: &[f64], positions: &[Vector3<f64>], k: usize) -> f64 {
        (0..times.len() - 1)
            .map(|i| (positions[i + 1] - positions[i]).norm().max(1.0) / (times[i + 1] - times[i]).powi(k as i32))
            .fold(0.0, f64::max)
    }

    #[test]
    fn two_knots_give_the_rest_to_rest_septic() {
        let (a, b) = (Vector3::new(1.0, -2.0, 3.0), Vector3::new(4.0, 2.0, -1.0));
        let spline = SepticSpline::through(&[0.0, 2.0], &[a, b]);
        for i in 0..=20 {
            let s = i as f64 / 20.0;
            let h = s.powi(4) * (35.0 - 84.0 * s + 70.0 * s * s - 20.0 * s.powi(3));
            let d = spline.derivatives(2.0 * s);
            let expected = if i == 20 { b } else { a + (b - a) * h };
            assert!((d[0] - expected).norm() < 1e-13, "s = {s}: {} vs {}", d[0], expected);
        }
    }

    proptest! {
        /// It passes through every knot (exactly at the knot's time, and from the left to 1e-12 of the
    /// size of the left segment's coefficients), and
        /// its derivatives of orders 1 to 6 have equal left and right limits at interior knots
        /// (to 1e-9 of their scale or of the terms summed): it is C⁶. At the end knots it is at rest to order 3.
        #[test]
        fn passes_through_the_knots_with_six_continuous_derivatives((times, positions) in knots()) {
            let spline = SepticSpline::through(&times, &positions);
            let n = times.len() - 1;
            for k in 0..=n {
                let at = spline.derivatives(times[k]);
                prop_assert_eq!(at[0], positions[k], "knot {}", k);
                if k > 0 {
                    let left = spline.segments[k - 1];
                    // the left segment's end, Σ c_i, to its rounding (1e-12 of Σ |c_i|)
                    let end = Vector3::from_fn(|axis, _| left[axis].iter().sum::<f64>());
                    let size: f64 = left.iter().flatten().map(|c| c.abs()).sum();
                    prop_assert!((end - positions[k]).norm() <= 1e-12 * size, "knot {}: {} vs {}", k, end, positions[k]);
                }
                if k == 0 || k == n {
                    // the segment's end values, at rest
                    let segment = if k == 0 { 0 } else { n - 1 };
                    let s_end: f64 = if k == 0 { 0.0 } else { 1.0 };
                    let c = &spline.segments[segment];
                    for order in 1..=3 {
                        for axis in 0..3 {
                            let v: f64 = (order..N).map(|i| falling(i, order) * c[axis][i] * s_end.powi((i - order) as i32)).sum();
                            let scale = unit(&times, &positions, order) * (times[segment + 1] - times[segment]).powi(order as i32);
                            prop_assert!(v.abs() <= 1e-9 * scale, "end knot {}, order {}: {}", k, order, v);
                        }
                    }
                    continue;
                }
                // one-sided limits from the polynomials of the two segments
                let (left, right) = (&spline.segments[k - 1], &spline.segments[k]);
                let (tl, tr) = (times[k] - times[k - 1], times[k + 1] - times[k]);
                for order in 1..=MAX_ORDER {
                    for axis in 0..3 {
                        let from_left: f64 = (order..N).map(|i| falling(i, order) * left[axis][i]).sum::<f64>() / tl.powi(order as i32);
                        let from_right = falling(order, order) * right[axis][order] / tr.powi(order as i32);
                        // 1e-9 of the derivatives' scale, or of the terms summed, whichever is
                        // larger: a short segment beside a long one makes the sum's terms far
                        // larger than the scale, and its rounding grows with them
                        let terms: f64 = (order..N).map(|i| falling(i, order) * left[axis][i].abs()).sum::<f64>() / tl.powi(order as i32)
                            + from_right.abs();
                        let scale = unit(&times, &positions, order).max(terms);
                        prop_assert!((from_left - from_right).abs() <= 1e-9 * scale,
                            "knot {}, order {}, axis {}: {} vs {} (scale {})", k, order, axis, from_left, from_right, scale);
                    }
                }
            }
        }

        /// Every derivative k = 1..6 is the central difference of the one below, inside a segment.
        #[test]
        fn derivatives_match_finite_differences((times, positions) in knots(), which in any::<proptest::sample::Index>(), s in 0.01f64..0.99) {
            let spline = SepticSpline::through(&times, &positions);
            let k = which.index(times.len() - 1);
            let duration = times[k + 1] - times[k];
            let t = times[k] + s * duration;
            let h = 1e-4 * duration;
            let (dp, dm, d) = (spline.derivatives(t + h), spline.derivatives(t - h), spline.derivatives(t));
            for order in 1..=MAX_ORDER {
                let fd = (dp[order - 1] - dm[order - 1]) / (2.0 * h);
                // truncation ~ h² |ξ^(order+2)| / 6 and rounding ~ ε |ξ^(order−1)| / h
                let scale = unit(&times, &positions, order) * 1e3;
                let tol = 1e-6 * scale + 1e-11 * unit(&times, &positions, order - 1) * (1.0 + t.abs()) / h;
                prop_assert!((fd - d[order]).norm() <= tol, "order {}: {} vs {} (tolerance {:e})", order, d[order], fd, tol);
            }
        }

        /// Among paths through the knots at rest at the ends it has the least snap energy: moving
        /// one interior knot's velocity away from the spline's raises it.
        #[test]
        fn no_nearby_path_has_less_snap((times, positions) in knots(), bump in -1.0f64..1.0) {
            prop_assume!(times.len() > 2);
            let spline = SepticSpline::through(&times, &positions);
            let energy = |segments: &[[[f64; N]; 3]]| -> f64 {
                let q = snap_energy(&Matrix8::identity());
                segments.iter().zip(times.windows(2)).map(|(seg, w)| {
                    seg.iter().map(|c| { let c = Vector8::from_column_slice(c); (c.transpose() * q * c)[0] }).sum::<f64>() / (w[1] - w[0]).powi(7)
                }).sum()
            };
            let base = energy(&spline.segments);
            // perturb the velocity at knot 1 in x: the two segments around it change
            let c = hermite_map();
            let mut moved = spline.segments.clone();
            for (seg, end) in [(0usize, 1usize), (1, 0)] {
                let duration = times[seg + 1] - times[seg];
                let mut y = Vector8::zeros();
                y[4 * end + 1] = bump * duration;
                let dc = c * y;
                for i in 0..N { moved[seg][0][i] += dc[i]; }
            }
            prop_assert!(energy(&moved) >= base * (1.0 - 1e-12), "{} < {}", energy(&moved), base);
        }
    }
}
