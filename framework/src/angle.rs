//! Angles.

use crate::lane::{Mask, Real};
use std::f64::consts::PI;

/// Wraps an angle to (−π, π].
#[inline]
pub fn wrap<R: Real>(a: R) -> R {
    let (pi, two_pi) = (R::splat(PI), 2.0 * PI);
    let inside = a.gt(-pi) & a.le(pi);
    if inside.all() {
        return a; // the common case, without the floor (a library call on baseline x86-64)
    }
    // 2π ⌊·⌋ is ⌊·⌋ 2π: a product of two doubles is the same bits in either order
    let w = a - ((a + PI) / two_pi).floor() * two_pi;
    // floor puts a = π at −π; the interval is closed at +π
    R::select(inside, a, R::select(w.le(-pi), w + two_pi, w))
}

/// The angle equal to `a` modulo 2π that is nearest to `near` (to follow a continuous branch).
#[inline]
pub fn unwrap_near<R: Real>(a: R, near: R) -> R {
    near + wrap(a - near)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_the_half_open_interval() {
        assert_eq!(wrap(PI), PI);
        assert!((wrap(-PI) - PI).abs() < 1e-15);
        assert!((wrap(3.0 * PI + 0.5) - (-PI + 0.5)).abs() < 1e-12);
        assert!((wrap(-0.25) + 0.25).abs() < 1e-15);
        assert!((unwrap_near(0.1, 6.2) - (0.1 + 2.0 * PI)).abs() < 1e-12);
    }
}
