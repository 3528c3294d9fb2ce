//! Dual numbers: a value and its derivatives with respect to N parameters, carried through the
//! same code as the value (forward-mode differentiation).
//!
//! x = v + Σₖ dₖ εₖ with εⱼ εₖ = 0: the tangent dₖ = ∂x/∂pₖ follows every operation by the chain
//! rule, so a run over `Dual<f64, N>` gives each output with its exact derivatives with respect
//! to the parameters that were seeded ([`Dual::variable`]), to rounding. The value lane may
//! itself be [`super::F64x4`]: four runs, each with its N derivatives.
//!
//! Comparisons and selections look at values only: where a part branches (a clamp, a
//! saturation), the derivative is the one of the branch taken, as for any piecewise function.

use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use super::{Lane, Real};

/// A value with its derivatives with respect to N parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<L: Lane, const N: usize> {
    /// The value.
    pub value: L,
    /// ∂value/∂pₖ, k = 0 … N − 1.
    pub tangent: [L; N],
}

impl<L: Lane, const N: usize> Dual<L, N> {
    /// A number that depends on no parameter.
    #[inline]
    pub fn constant(value: L) -> Self {
        Dual { value, tangent: [L::zero(); N] }
    }

    /// Parameter k itself: ∂p/∂pₖ = 1, the others 0.
    #[inline]
    pub fn variable(value: L, k: usize) -> Self {
        let mut tangent = [L::zero(); N];
        tangent[k] = L::one();
        Dual { value, tangent }
    }

    /// The number whose value is `value` and whose tangent is `scale` times this one's: the
    /// chain rule for f(x) with f'(x) = `scale`.
    #[inline]
    fn chain(self, value: L, scale: L) -> Self {
        Dual { value, tangent: self.tangent.map(|d| d * scale) }
    }
}

impl<L: Lane, const N: usize> Add for Dual<L, N> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        let mut tangent = self.tangent;
        for (d, e) in tangent.iter_mut().zip(o.tangent) {
            *d += e;
        }
        Dual { value: self.value + o.value, tangent }
    }
}

impl<L: Lane, const N: usize> Sub for Dual<L, N> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        let mut tangent = self.tangent;
        for (d, e) in tangent.iter_mut().zip(o.tangent) {
            *d -= e;
        }
        Dual { value: self.value - o.value, tangent }
    }
}

impl<L: Lane, const N: usize> Mul for Dual<L, N> {
    type Output = Self;
    /// (uv)' = u v' + u' v.
    #[inline]
    fn mul(self, o: Self) -> Self {
        let mut tangent = self.tangent;
        for (d, e) in tangent.iter_mut().zip(o.tangent) {
            *d = self.value * e + *d * o.value;
        }
        Dual { value: self.value * o.value, tangent }
    }
}

impl<L: Lane, const N: usize> Div for Dual<L, N> {
    type Output = Self;
    /// (u/v)' = (u' − (u/v) v') / v.
    #[inline]
    fn div(self, o: Self) -> Self {
        let q = self.value / o.value;
        let mut tangent = self.tangent;
        for (d, e) in tangent.iter_mut().zip(o.tangent) {
            *d = (*d - q * e) / o.value;
        }
        Dual { value: q, tangent }
    }
}

impl<L: Lane, const N: usize> Neg for Dual<L, N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Dual { value: -self.value, tangent: self.tangent.map(|d| -d) }
    }
}

impl<L: Lane, const N: usize> Add<f64> for Dual<L, N> {
    type Output = Self;
    #[inline]
    fn add(self, c: f64) -> Self {
        Dual { value: self.value + c, tangent: self.tangent }
    }
}

impl<L: Lane, const N: usize> Sub<f64> for Dual<L, N> {
    type Output = Self;
    #[inline]
    fn sub(self, c: f64) -> Self {
        Dual { value: self.value - c, tangent: self.tangent }
    }
}

impl<L: Lane, const N: usize> Mul<f64> for Dual<L, N> {
    type Output = Self;
    #[inline]
    fn mul(self, c: f64) -> Self {
        Dual { value: self.value * c, tangent: self.tangent.map(|d| d * c) }
    }
}

impl<L: Lane, const N: usize> Div<f64> for Dual<L, N> {
    type Output = Self;
    #[inline]
    fn div(self, c: f64) -> Self {
        Dual { value: self.value / c, tangent: self.tangent.map(|d| d / c) }
    }
}

macro_rules! assign_ops {
    ($($assign:ident $method:ident $sym:tt),*) => {$(
        impl<L: Lane, const N: usize> $assign for Dual<L, N> {
            #[inline]
            fn $method(&mut self, o: Self) {
                *self = *self $sym o;
            }
        }
    )*};
}

assign_ops!(AddAssign add_assign +, SubAssign sub_assign -, MulAssign mul_assign *, DivAssign div_assign /);

impl<L: Lane, const N: usize> num_traits::Zero for Dual<L, N> {
    #[inline]
    fn zero() -> Self {
        Self::constant(L::zero())
    }
    #[inline]
    fn is_zero(&self) -> bool {
        self.value.is_zero() && self.tangent.iter().all(|d| d.is_zero())
    }
}

impl<L: Lane, const N: usize> num_traits::One for Dual<L, N> {
    #[inline]
    fn one() -> Self {
        Self::constant(L::one())
    }
}

impl<L: Lane, const N: usize> Real for Dual<L, N> {
    type Mask = L::Mask;
    type Keys = L::Keys;
    const LANES: usize = L::LANES;

    #[inline]
    fn splat(x: f64) -> Self {
        Self::constant(L::splat(x))
    }
    #[inline]
    fn lane(self, k: usize) -> f64 {
        self.value.lane(k)
    }
    #[inline]
    fn variable(value: f64, k: usize) -> Self {
        if k < N { Self::variable(L::splat(value), k) } else { Self::splat(value) }
    }
    #[inline]
    fn from_lanes(f: impl FnMut(usize) -> f64) -> Self {
        Self::constant(L::from_lanes(f))
    }
    #[inline]
    fn lt(self, o: Self) -> L::Mask {
        self.value.lt(o.value)
    }
    #[inline]
    fn le(self, o: Self) -> L::Mask {
        self.value.le(o.value)
    }
    #[inline]
    fn gt(self, o: Self) -> L::Mask {
        self.value.gt(o.value)
    }
    #[inline]
    fn ge(self, o: Self) -> L::Mask {
        self.value.ge(o.value)
    }
    #[inline]
    fn is_nan(self) -> L::Mask {
        self.value.is_nan()
    }
    #[inline]
    fn select(mask: L::Mask, a: Self, b: Self) -> Self {
        let mut tangent = a.tangent;
        for (d, e) in tangent.iter_mut().zip(b.tangent) {
            *d = L::select(mask, *d, e);
        }
        Dual { value: L::select(mask, a.value, b.value), tangent }
    }
    /// |x|' = x' sign(x) (+x' at 0).
    #[inline]
    fn abs(self) -> Self {
        let negative = self.value.lt(L::zero());
        Dual { value: self.value.abs(), tangent: self.tangent.map(|d| L::select(negative, -d, d)) }
    }
    /// (√x)' = x' / (2√x).
    #[inline]
    fn sqrt(self) -> Self {
        let root = self.value.sqrt();
        self.chain(root, L::splat(0.5) / root)
    }
    #[inline]
    fn min(self, o: Self) -> Self {
        Self::select(self.value.lt(o.value) | o.value.is_nan(), self, o)
    }
    #[inline]
    fn max(self, o: Self) -> Self {
        Self::select(self.value.gt(o.value) | o.value.is_nan(), self, o)
    }
    #[inline(always)]
    fn wide<T>(f: impl FnOnce() -> T) -> T {
        L::wide(f)
    }
    /// ⌊x⌋: flat between the integers.
    #[inline]
    fn floor(self) -> Self {
        Self::constant(self.value.floor())
    }
    /// xᵖ, d/dx = p xᵖ⁻¹.
    #[inline]
    fn powf(self, p: f64) -> Self {
        self.chain(self.value.powf(p), self.value.powf(p - 1.0) * p)
    }
    /// |x| sign(s): the tangent turns with the sign.
    #[inline]
    fn copysign(self, sign: Self) -> Self {
        let one = L::one();
        let turn = one.copysign(sign.value) * one.copysign(self.value);
        self.chain(self.value.copysign(sign.value), turn)
    }
    /// (sin x)' = x' cos x, (cos x)' = −x' sin x.
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.value.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    /// atan2(y, x)' = (x y' − y x') / (x² + y²).
    #[inline]
    fn atan2(self, x: Self) -> Self {
        let y = self;
        let r2 = x.value * x.value + y.value * y.value;
        let mut tangent = y.tangent;
        for (d, e) in tangent.iter_mut().zip(x.tangent) {
            *d = (x.value * *d - y.value * e) / r2;
        }
        Dual { value: y.value.atan2(x.value), tangent }
    }
    /// (tanh x)' = x' (1 − tanh² x).
    #[inline]
    fn tanh(self) -> Self {
        let t = self.value.tanh();
        self.chain(t, L::one() - t * t)
    }
    /// (eˣ)' = x' eˣ.
    #[inline]
    fn exp(self) -> Self {
        let e = self.value.exp();
        self.chain(e, e)
    }
    /// (arcsin x)' = x' / √(1 − x²).
    #[inline]
    fn asin(self) -> Self {
        let v = self.value;
        let cos = ((L::one() - v) * (L::one() + v)).sqrt();
        self.chain(v.asin(), L::one() / cos)
    }
}
