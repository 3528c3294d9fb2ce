//! Vectors and matrices of a [`Real`]: what nalgebra gives only for its own real fields (norms),
//! and choosing between two values lane by lane.
//!
//! nalgebra's `Vector3<R>` and `Matrix3<R>` take sums, products, `dot`, `cross` and `transpose`
//! for any `R: Real`; its norms ask for its `RealField`, which a lane is not. [`norm`] and
//! [`norm_squared`] are the same operations in the same order as nalgebra's for `f64`, so that a
//! part written over `R` gives, for `f64`, the bits it gave before.

use nalgebra::{Matrix3, SVector, Vector3};

use super::{Mask, Real};

/// |v|², as nalgebra sums it: v₀² + v₁² + v₂².
#[inline(always)]
pub fn norm_squared<R: Real>(v: &Vector3<R>) -> R {
    v.dot(v)
}

/// |v|.
#[inline(always)]
pub fn norm<R: Real>(v: &Vector3<R>) -> R {
    norm_squared(v).sqrt()
}

/// The zero vector, built from its three numbers. nalgebra's `Vector3::zeros()` (and its slice
/// constructors) build through an iterator, which over lanes leaves each number stored and read
/// back at another width on the stack, a stall of the processor's store forwarding every time;
/// in the wide code of a part, write `zeros3()`.
#[inline(always)]
pub fn zeros3<R: Real>() -> Vector3<R> {
    Vector3::new(R::zero(), R::zero(), R::zero())
}

/// The identity matrix, built from its nine numbers (as [`zeros3`], instead of nalgebra's
/// `Matrix3::identity()`).
#[inline(always)]
pub fn identity3<R: Real>() -> Matrix3<R> {
    let (o, l) = (R::zero(), R::one());
    Matrix3::new(l, o, o, o, l, o, o, o, l)
}

/// A vector of `f64` as the same numbers in every lane (a part's parameters).
#[inline(always)]
pub fn splat_vector<R: Real, const N: usize>(v: &SVector<f64, N>) -> SVector<R, N> {
    v.map(R::splat)
}

/// A value that can be chosen lane by lane between two of its kind.
pub trait Blend<R: Real>: Sized {
    /// `a` in the lanes where `mask` holds, `b` in the others.
    fn blend(mask: R::Mask, a: Self, b: Self) -> Self;
}

impl<R: Real> Blend<R> for R {
    #[inline(always)]
    fn blend(mask: R::Mask, a: R, b: R) -> R {
        R::select(mask, a, b)
    }
}

impl<R: Real, const N: usize> Blend<R> for SVector<R, N> {
    #[inline(always)]
    fn blend(mask: R::Mask, a: Self, b: Self) -> Self {
        a.zip_map(&b, |a, b| R::select(mask, a, b))
    }
}

impl<R: Real> Blend<R> for Matrix3<R> {
    #[inline(always)]
    fn blend(mask: R::Mask, a: Self, b: Self) -> Self {
        a.zip_map(&b, |a, b| R::select(mask, a, b))
    }
}

impl<R: Real, A: Blend<R>, B: Blend<R>> Blend<R> for (A, B) {
    #[inline(always)]
    fn blend(mask: R::Mask, a: Self, b: Self) -> Self {
        (A::blend(mask, a.0, b.0), B::blend(mask, a.1, b.1))
    }
}

/// `then()` where `mask` holds and `otherwise()` elsewhere, computing a side only if some lane
/// takes it ([`Real::choose`] for vectors, matrices and pairs): for `f64`, an ordinary branch.
#[inline(always)]
pub fn choose<R: Real, T: Blend<R>>(mask: R::Mask, then: impl FnOnce() -> T, otherwise: impl FnOnce() -> T) -> T {
    if mask.all() {
        then()
    } else if !mask.any() {
        otherwise()
    } else {
        T::blend(mask, then(), otherwise())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lane::F64x4;

    #[test]
    fn the_norm_is_nalgebras_for_f64_and_each_lanes_own() {
        let vs = [Vector3::new(3.0, -4.0, 12.0), Vector3::new(1e-3, 2.5, -7.25), Vector3::new(0.1, 0.2, 0.3)];
        for v in &vs {
            assert_eq!(norm(v).to_bits(), v.norm().to_bits());
            assert_eq!(norm_squared(v).to_bits(), v.norm_squared().to_bits());
        }
        let lanes = Vector3::new(
            F64x4::new([3.0, 1e-3, 0.1, 0.0]),
            F64x4::new([-4.0, 2.5, 0.2, 0.0]),
            F64x4::new([12.0, -7.25, 0.3, 0.0]),
        );
        let n = norm(&lanes);
        for (k, v) in vs.iter().enumerate() {
            assert_eq!(n.0[k].to_bits(), v.norm().to_bits());
        }
        assert_eq!(n.0[3], 0.0);
    }

    #[test]
    fn choose_takes_each_lanes_side() {
        let x = F64x4::new([1.0, -1.0, 2.0, -2.0]);
        let v = choose(x.gt(F64x4::splat(0.0)), || Vector3::repeat(x), || Vector3::repeat(-x));
        assert_eq!(v.x.0, [1.0, 1.0, 2.0, 2.0]);
        let s: f64 = choose(true, || 1.0, || unreachable!("a scalar branches"));
        assert_eq!(s, 1.0);
    }
}
