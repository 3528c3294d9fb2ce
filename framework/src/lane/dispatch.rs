//! Which packed instructions this processor runs, asked once.
//!
//! The build is portable (baseline x86-64: SSE2), so code over [`super::F64x4`] compiles to pairs
//! of two-wide instructions. Code that wants four-wide AVX instructions is compiled a second time
//! inside a function marked `#[target_feature(enable = "avx2")]`, into which everything it calls
//! on lanes inlines (the kernels of [`crate::math`] are `#[inline(always)]` for that), and is
//! called where [`has_avx2`] says so; the two give the same bits (neither fuses a multiplication
//! and an addition). The choice is made once per large piece of work: a kernel called out of
//! line from portable code costs more in the call than AVX2 saves (`cargo bench --bench lanes`).
//! `COHORT_NO_AVX2=1` in the environment, or [`use_avx2`]`(false)`, keeps to the portable code
//! (to compare, or to check a machine without AVX2 on one with it).

use std::sync::atomic::{AtomicU8, Ordering};

/// 0: not asked yet; 1: no; 2: yes.
static AVX2: AtomicU8 = AtomicU8::new(0);

/// Whether cohort's wide code takes AVX2 on this processor: it runs it, and neither
/// `COHORT_NO_AVX2` nor [`use_avx2`] said no (false off x86-64).
#[inline]
pub fn has_avx2() -> bool {
    match AVX2.load(Ordering::Relaxed) {
        0 => {
            let on = detected() && std::env::var_os("COHORT_NO_AVX2").is_none_or(|v| v.is_empty() || v == "0");
            AVX2.store(if on { 2 } else { 1 }, Ordering::Relaxed);
            on
        }
        state => state == 2,
    }
}

/// Takes AVX2 where the processor runs it (`true`), or keeps to the portable code (`false`).
/// Either way every lane is the same bits; only the speed differs.
pub fn use_avx2(on: bool) {
    AVX2.store(if on && detected() { 2 } else { 1 }, Ordering::Relaxed);
}

/// Runs `f` compiled for AVX2 where [`has_avx2`] says so (`f` inlines into a function with the
/// feature, and what it calls on lanes into it), and as it is otherwise.
#[inline(always)]
pub fn vectorized<T>(f: impl FnOnce() -> T) -> T {
    #[cfg(target_arch = "x86_64")]
    {
        if has_avx2() {
            // SAFETY: the processor runs AVX2 (asked above).
            return unsafe { with_avx2(f) };
        }
    }
    f()
}

/// `f()`, compiled with AVX2.
///
/// # Safety
/// The processor must run AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn with_avx2<T>(f: impl FnOnce() -> T) -> T {
    f()
}

/// Whether the processor runs AVX2.
fn detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
