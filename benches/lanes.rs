//! What a lane costs: cohort's elementary functions on `f64`, on `F64x4` in the portable build
//! (SSE2, two-wide) and compiled for AVX2 (four-wide), and the C library's beside them; and what
//! a tangent of a dual number costs.
//!
//! `cargo bench --bench lanes -- [--rounds R]`: every case once per round (round-robin), R rounds
//! (default 7), the medians in nanoseconds per value (per run, for a lane of four).
//!
//! `cargo bench --bench lanes -- --count` instead calls each scalar function 4096 times from a
//! function of its own, for an instruction count per call that does not depend on the load:
//! `valgrind --tool=callgrind target/release/deps/lanes-* --count`, then
//! `callgrind_annotate --inclusive=yes` and the `calls_*` lines divided by 4096.

use std::hint::black_box;
use std::time::Instant;

use cohort::lane::{Dual, F64x4, Real, has_avx2};

/// Values per pass and passes per measurement.
const VALUES: usize = 4096;
const PASSES: usize = 200;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Nanoseconds per value of `f` over `xs`.
fn time_scalar(xs: &[f64], f: impl Fn(f64) -> f64) -> f64 {
    let started = Instant::now();
    let mut acc = 0.0;
    for _ in 0..PASSES {
        for &x in black_box(xs) {
            acc += f(x);
        }
    }
    black_box(acc);
    started.elapsed().as_secs_f64() * 1e9 / (PASSES * xs.len()) as f64
}

/// Nanoseconds per value (per lane) of `f` over `xs` taken four at a time.
#[inline(always)]
fn wide_loop(xs: &[F64x4], f: &impl Fn(F64x4) -> F64x4) -> F64x4 {
    let mut acc = F64x4::splat(0.0);
    for _ in 0..PASSES {
        for &x in black_box(xs) {
            acc += f(x);
        }
    }
    acc
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn wide_loop_avx2(xs: &[F64x4], f: &impl Fn(F64x4) -> F64x4) -> F64x4 {
    wide_loop(xs, f)
}

/// How a wide case is compiled.
#[derive(Clone, Copy, PartialEq)]
enum Build {
    /// The portable build throughout (SSE2).
    Portable,
    /// Compiled for AVX2 (the loop, and the kernels inlined into it).
    Avx2,
}

/// Nanoseconds per value (per run) of `f` over `xs`, built as `build` says.
fn time_wide(xs: &[F64x4], f: impl Fn(F64x4) -> F64x4, build: Build) -> f64 {
    if build == Build::Avx2 && !has_avx2() {
        return f64::NAN;
    }
    let started = Instant::now();
    #[cfg(target_arch = "x86_64")]
    let acc = if build == Build::Avx2 {
        // SAFETY: the processor runs AVX2 (checked above)
        unsafe { wide_loop_avx2(xs, &f) }
    } else {
        wide_loop(xs, &f)
    };
    #[cfg(not(target_arch = "x86_64"))]
    let acc = wide_loop(xs, &f);
    black_box(acc);
    let elapsed = started.elapsed();
    elapsed.as_secs_f64() * 1e9 / (PASSES * xs.len() * 4) as f64
}

/// A function of one parameter that uses every kernel (as a part's law would); inlined, so that
/// the AVX2 loop compiles it for AVX2.
#[inline(always)]
fn law<R: Real>(p: R) -> R {
    let (s, c) = p.sin_cos();
    (s * (p * -0.3).exp()).atan2(c + 2.0) + (p * 0.2).asin() + (p * 3.0).tanh()
}

macro_rules! counted {
    ($($name:ident: $f:expr),* $(,)?) => {
        $(
            #[inline(never)]
            fn $name(xs: &[f64]) -> f64 {
                let f = $f;
                let mut acc = 0.0;
                for &x in black_box(xs) {
                    acc += f(x);
                }
                acc
            }
        )*
        /// Each counted function once over `xs`.
        fn count_calls(xs: &[f64]) {
            $( black_box($name(xs)); )*
        }
    };
}

counted! {
    calls_sin_cos_c_library: |x: f64| { let (s, c) = x.sin_cos(); s + c },
    calls_sin_cos_cohort: |x: f64| { let (s, c) = Real::sin_cos(x); s + c },
    calls_atan2_c_library: |x: f64| x.atan2(1.3 - x),
    calls_atan2_cohort: |x: f64| Real::atan2(x, 1.3 - x),
    calls_tanh_c_library: |x: f64| x.tanh(),
    calls_tanh_cohort: |x: f64| Real::tanh(x),
    calls_exp_c_library: |x: f64| x.exp(),
    calls_exp_cohort: |x: f64| Real::exp(x),
    calls_asin_c_library: |x: f64| (x * 0.45).asin(),
    calls_asin_cohort: |x: f64| Real::asin(x * 0.45),
    calls_small_asin_c_library: |x: f64| (x * 0.05).asin(),
    calls_small_asin_cohort: |x: f64| Real::asin(x * 0.05),
    calls_nothing: |x: f64| x,
    calls_tanh_large_cohort: |x: f64| Real::tanh(x * 1000.0),
    calls_tanh_mid_cohort: |x: f64| Real::tanh(x * 4.0 + 8.0),
    calls_tanh_small_cohort: |x: f64| Real::tanh(x * 0.1),
}

/// sin x + cos x, inlined (see `law`).
#[inline(always)]
fn sum_sin_cos(x: F64x4) -> F64x4 {
    let (s, c) = x.sin_cos();
    s + c
}

// The wide cases pass closures (`|x| law(x)`), not the functions themselves: a function item
// passed as `impl Fn` was called through a shim left out of line, which kept it out of the AVX2
// loop.
#[allow(clippy::redundant_closure)]
fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let rounds: usize = args
        .iter()
        .position(|a| a == "--rounds")
        .and_then(|k| args.get(k + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(7);
    let avx2 = has_avx2();
    // arguments where the hot loop meets them: angles, sliding variables, arcsin arguments
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let xs: Vec<f64> = (0..VALUES)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 4.0
        })
        .collect();
    if args.iter().any(|a| a == "--count") {
        count_calls(&xs);
        return;
    }
    let quads: Vec<F64x4> = xs.chunks_exact(4).map(|c| F64x4([c[0], c[1], c[2], c[3]])).collect();
    let half = |x: f64| x * 0.45;

    type Case = (&'static str, Box<dyn Fn() -> [f64; 4]>);
    let cases: Vec<Case> = vec![
        ("sin_cos", {
            let (xs, quads) = (xs.clone(), quads.clone());
            Box::new(move || {
                [
                    time_scalar(&xs, |x| {
                        let (s, c) = x.sin_cos();
                        s + c
                    }),
                    time_scalar(&xs, |x| {
                        let (s, c) = Real::sin_cos(x);
                        s + c
                    }),
                    time_wide(&quads, |x| sum_sin_cos(x), Build::Portable),
                    time_wide(&quads, |x| sum_sin_cos(x), Build::Avx2),
                ]
            })
        }),
        ("atan2", {
            let (xs, quads) = (xs.clone(), quads.clone());
            Box::new(move || {
                [
                    time_scalar(&xs, |x| x.atan2(1.3 - x)),
                    time_scalar(&xs, |x| Real::atan2(x, 1.3 - x)),
                    time_wide(&quads, |x| x.atan2(F64x4::splat(1.3) - x), Build::Portable),
                    time_wide(&quads, |x| x.atan2(F64x4::splat(1.3) - x), Build::Avx2),
                ]
            })
        }),
        ("tanh", {
            let (xs, quads) = (xs.clone(), quads.clone());
            Box::new(move || {
                [
                    time_scalar(&xs, |x| x.tanh()),
                    time_scalar(&xs, Real::tanh),
                    time_wide(&quads, |x| x.tanh(), Build::Portable),
                    time_wide(&quads, |x| x.tanh(), Build::Avx2),
                ]
            })
        }),
        ("exp", {
            let (xs, quads) = (xs.clone(), quads.clone());
            Box::new(move || {
                [
                    time_scalar(&xs, |x| x.exp()),
                    time_scalar(&xs, Real::exp),
                    time_wide(&quads, |x| x.exp(), Build::Portable),
                    time_wide(&quads, |x| x.exp(), Build::Avx2),
                ]
            })
        }),
        ("asin", {
            let (xs, quads) = (xs.clone(), quads.clone());
            Box::new(move || {
                [
                    time_scalar(&xs, |x| half(x).asin()),
                    time_scalar(&xs, |x| Real::asin(half(x))),
                    time_wide(&quads, |x| (x * 0.45).asin(), Build::Portable),
                    time_wide(&quads, |x| (x * 0.45).asin(), Build::Avx2),
                ]
            })
        }),
        ("a law of all five", {
            let (xs, quads) = (xs.clone(), quads.clone());
            Box::new(move || {
                [
                    f64::NAN,
                    time_scalar(&xs, law),
                    time_wide(&quads, |x| law(x), Build::Portable),
                    time_wide(&quads, |x| law(x), Build::Avx2),
                ]
            })
        }),
    ];
    type DualCase = (&'static str, Box<dyn Fn() -> f64>);
    let duals: Vec<DualCase> = vec![
        (
            "f64",
            Box::new({
                let xs = xs.clone();
                move || time_scalar(&xs, law)
            }),
        ),
        (
            "Dual<f64, 1>",
            Box::new({
                let xs = xs.clone();
                move || {
                    time_scalar(&xs, |x| {
                        let d = law(Dual::<f64, 1>::variable(x, 0));
                        d.value + d.tangent[0]
                    })
                }
            }),
        ),
        (
            "Dual<f64, 4>",
            Box::new({
                let xs = xs.clone();
                move || {
                    time_scalar(&xs, |x| {
                        let d = law(Dual::<f64, 4>::variable(x, 0));
                        d.value + d.tangent.iter().sum::<f64>()
                    })
                }
            }),
        ),
    ];

    let mut times = vec![[Vec::new(), Vec::new(), Vec::new(), Vec::new()]; cases.len()];
    let mut dual_times = vec![Vec::new(); duals.len()];
    for _ in 0..rounds {
        for (case, slot) in cases.iter().zip(&mut times) {
            for (t, v) in (case.1)().into_iter().zip(slot.iter_mut()) {
                v.push(t);
            }
        }
        for (case, slot) in duals.iter().zip(&mut dual_times) {
            slot.push((case.1)());
        }
    }
    println!("ns per value, medians of {rounds} rounds (AVX2 {}):", if avx2 { "present" } else { "absent" });
    println!("  {:<18} {:>7} {:>7} {:>16} {:>16}", "function", "C lib", "f64", "F64x4 portable", "F64x4 AVX2");
    for (case, slot) in cases.iter().zip(times) {
        let m: Vec<f64> = slot.into_iter().map(median).collect();
        let cell = |t: f64| format!("{t:.2} ({:.2}x)", m[1] / t);
        println!("  {:<18} {:>7.2} {:>7.2} {:>16} {:>16}", case.0, m[0], m[1], cell(m[2]), cell(m[3]));
    }
    println!("  (x: the gain over f64 per value, four values per F64x4)");
    println!("the law of all five with derivatives (ns per value):");
    let base = median(dual_times[0].clone());
    for (case, slot) in duals.iter().zip(dual_times) {
        let m = median(slot);
        println!("  {:<14} {:>8.2}   {:.2}x the value alone", case.0, m, m / base);
    }
}
