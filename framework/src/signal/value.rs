//! Values on a bus: how a typed value is laid out as `f64` numbers ([`SignalValue`]), and over
//! any scalar of a run ([`LaneValue`]).

use nalgebra::{ArrayStorage, Matrix3, SVector};

use crate::lane::Real;

/// A value that travels on a bus as a fixed number of `f64`.
pub trait SignalValue: Sized + 'static {
    /// How many `f64` the value takes.
    const DIM: usize;
    /// A short name of the type, for error messages ("vector", "f64", ...).
    const TYPE_NAME: &'static str;
    /// Reads the value from exactly `DIM` numbers.
    fn read(src: &[f64]) -> Self;
    /// Writes the value into exactly `DIM` numbers.
    fn write(&self, dst: &mut [f64]);
}

/// A [`SignalValue`] that also travels over any scalar of a run ([`Real`]): `f64`, vectors,
/// matrices and arrays, whose [`LaneValue::Of`] over `R` is the same shape of `R`
/// (`Vector3<f64>` is `Vector3<R>`). Parts written once over `R` read and write such signals
/// with [`Signal::load`](super::Signal::load) and [`Signal::store`](super::Signal::store).
pub trait LaneValue: SignalValue {
    /// The value over the scalar `R` (`Self` for `f64`).
    type Of<R: Real>: Copy;
    /// Reads the value over `R` from exactly `DIM` numbers.
    fn load<R: Real>(src: &[R]) -> Self::Of<R>;
    /// Writes the value over `R` into exactly `DIM` numbers.
    fn store<R: Real>(value: &Self::Of<R>, dst: &mut [R]);
}

/// The first `N` numbers of `src` as an array: one bounds check, then a plain copy of the values
/// (nalgebra's slice constructors build through an iterator, which over lanes left a store and
/// a reload at another width on the stack for every number).
#[inline(always)]
fn array_of<R, const N: usize>(src: &[R]) -> &[R; N] {
    src[..N].try_into().expect("a slice of N numbers")
}

impl SignalValue for f64 {
    const DIM: usize = 1;
    const TYPE_NAME: &'static str = "f64";
    #[inline]
    fn read(src: &[f64]) -> Self {
        src[0]
    }
    #[inline]
    fn write(&self, dst: &mut [f64]) {
        dst[0] = *self;
    }
}

impl LaneValue for f64 {
    type Of<R: Real> = R;
    #[inline]
    fn load<R: Real>(src: &[R]) -> R {
        src[0]
    }
    #[inline]
    fn store<R: Real>(value: &R, dst: &mut [R]) {
        dst[0] = *value;
    }
}

impl SignalValue for Matrix3<f64> {
    const DIM: usize = 9;
    const TYPE_NAME: &'static str = "Matrix3";
    #[inline]
    fn read(src: &[f64]) -> Self {
        Matrix3::from_column_slice(&src[..9])
    }
    #[inline]
    fn write(&self, dst: &mut [f64]) {
        dst[..9].copy_from_slice(self.as_slice());
    }
}

impl LaneValue for Matrix3<f64> {
    type Of<R: Real> = Matrix3<R>;
    #[inline]
    fn load<R: Real>(src: &[R]) -> Matrix3<R> {
        let s: &[R; 9] = array_of(src);
        Matrix3::from_array_storage(ArrayStorage([[s[0], s[1], s[2]], [s[3], s[4], s[5]], [s[6], s[7], s[8]]]))
    }
    #[inline]
    fn store<R: Real>(value: &Matrix3<R>, dst: &mut [R]) {
        dst[..9].copy_from_slice(value.as_slice());
    }
}

impl<const N: usize> SignalValue for [f64; N] {
    const DIM: usize = N;
    const TYPE_NAME: &'static str = "array";
    #[inline]
    fn read(src: &[f64]) -> Self {
        let mut out = [0.0; N];
        out.copy_from_slice(&src[..N]);
        out
    }
    #[inline]
    fn write(&self, dst: &mut [f64]) {
        dst[..N].copy_from_slice(self);
    }
}

impl<const N: usize> LaneValue for [f64; N] {
    type Of<R: Real> = [R; N];
    #[inline]
    fn load<R: Real>(src: &[R]) -> [R; N] {
        *array_of(src)
    }
    #[inline]
    fn store<R: Real>(value: &[R; N], dst: &mut [R]) {
        dst[..N].copy_from_slice(value);
    }
}

/// Column vectors, `Vector3<f64>` among them.
impl<const N: usize> SignalValue for SVector<f64, N> {
    const DIM: usize = N;
    const TYPE_NAME: &'static str = "vector";
    #[inline]
    fn read(src: &[f64]) -> Self {
        SVector::<f64, N>::from_column_slice(&src[..N])
    }
    #[inline]
    fn write(&self, dst: &mut [f64]) {
        dst[..N].copy_from_slice(self.as_slice());
    }
}

impl<const N: usize> LaneValue for SVector<f64, N> {
    type Of<R: Real> = SVector<R, N>;
    #[inline]
    fn load<R: Real>(src: &[R]) -> SVector<R, N> {
        SVector::from_array_storage(ArrayStorage([*array_of(src)]))
    }
    #[inline]
    fn store<R: Real>(value: &SVector<R, N>, dst: &mut [R]) {
        dst[..N].copy_from_slice(value.as_slice());
    }
}
