//! Runs in lanes against runs alone, side by side: `cargo bench --bench sweep_lanes [-- --runs N
//! --rounds K --duration S --count --lanes-only --alone-only]`.
//!
//! N perturbed paper runs (every initial position moved, as `specs/sweeps/bench_1000.ron` does)
//! are run four at a time: alone, then in lanes (AVX2 where the processor has it), then in lanes
//! compiled for the portable build (`use_avx2(false)`), group after group, round after round;
//! each timing is this thread's CPU time, so that a shared machine's other work does not count.
//! Two ratios are printed: the median of the rounds' ratios, and the ratio of each way's fastest
//! group of four over all rounds (load on a shared machine only adds time, so the fastest group
//! is the least disturbed one). Every run has a
//! summary recorder, as a sweep's runs do; assembly is not timed. The lanes' runs are checked
//! to end on the bits of the runs alone. With `--count`, one round of each, for callgrind.

use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use cohort::lane::use_avx2;
use cohort::model::Model;
use cohort::record::{Recorder, SummaryRecorder};
use cohort::simulate::{LaneSimulation, Simulation};
use cohort::spec::{LoadedSpec, load_spec};
use cohort_plugins as _;

mod support;
use support::{arg, thread_cpu_time};

/// Run k's model: every initial position moved by a fixed pseudo-random offset in (−0.5, 0.5) m.
fn perturbed(path: &Path, duration: Option<f64>, k: usize) -> Arc<Model> {
    let mut spec = load_spec(path).expect("the paper spec loads");
    if let Some(d) = duration {
        spec.spec.time.duration = d;
    }
    let mut state = 0x9e37_79b9_7f4a_7c15u64 ^ (k as u64).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for agent in &mut spec.spec.agents {
        for p in &mut agent.initial.position {
            *p += next();
        }
    }
    Arc::new(Model::assemble(&spec).expect("a perturbed paper spec assembles"))
}

/// The runs alone: CPU time, and each run's final state.
fn alone(models: &[Arc<Model>], loaded: &LoadedSpec) -> (Duration, Vec<Vec<u64>>) {
    let start = thread_cpu_time();
    let ends = models
        .iter()
        .map(|m| {
            let mut summary = SummaryRecorder::new("paper", loaded.spec.report.clone());
            let mut sim = Simulation::new(m.clone(), loaded.spec.time.clone());
            sim.run(&mut [&mut summary], |_| {}).expect("the run succeeds");
            sim.state().iter().map(|v| v.to_bits()).collect()
        })
        .collect();
    (thread_cpu_time() - start, ends)
}

/// The runs four at a time in lanes: CPU time, and each run's final state.
fn in_lanes(models: &[Arc<Model>], loaded: &LoadedSpec) -> (Duration, Vec<Vec<u64>>) {
    let start = thread_cpu_time();
    let mut ends = Vec::new();
    for group in models.chunks(4) {
        let mut sim = LaneSimulation::new(group.to_vec(), loaded.spec.time.clone()).expect("the runs share lanes");
        let mut summaries: Vec<SummaryRecorder> =
            group.iter().map(|_| SummaryRecorder::new("paper", loaded.spec.report.clone())).collect();
        let mut sets: Vec<[&mut dyn Recorder; 1]> = summaries.iter_mut().map(|s| [s as &mut dyn Recorder]).collect();
        let mut sets: Vec<&mut [&mut dyn Recorder]> = sets.iter_mut().map(|s| &mut s[..]).collect();
        for outcome in sim.run(&mut sets) {
            outcome.result.expect("the run succeeds");
        }
        ends.extend((0..group.len()).map(|k| sim.view(k).x().iter().map(|v| v.to_bits()).collect()));
    }
    (thread_cpu_time() - start, ends)
}

/// One round: each group of four runs alone, then in lanes (AVX2 where the processor has it),
/// then in lanes compiled for the portable build, group after group, so that the three timings
/// of a group are taken moments apart (on a shared machine the others' load changes over
/// seconds; timing all runs alone and then all in lanes would give each side another load).
/// The three timings of every group, in order.
fn interleaved(models: &[Arc<Model>], loaded: &LoadedSpec) -> Vec<[Duration; 3]> {
    models
        .chunks(4)
        .map(|group| {
            let (t1, ends1) = alone(group, loaded);
            use_avx2(true);
            let (t4, ends4) = in_lanes(group, loaded);
            use_avx2(false);
            let (tp, endsp) = in_lanes(group, loaded);
            use_avx2(true);
            assert!(ends4 == ends1 && endsp == ends1, "a run in lanes must end on the bits of the run alone");
            [t1, t4, tp]
        })
        .collect()
}

fn main() {
    let runs = arg("--runs").unwrap_or(16.0) as usize;
    let count = std::env::args().any(|a| a == "--count");
    let rounds = if count { 1 } else { arg("--rounds").unwrap_or(5.0) as usize };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/paper_section5.ron");
    let mut loaded = load_spec(&path).expect("the paper spec loads");
    let duration = arg("--duration");
    if let Some(d) = duration {
        loaded.spec.time.duration = d;
    }
    let models: Vec<Arc<Model>> = (0..runs).map(|k| perturbed(&path, duration, k)).collect();
    let avx2 = cohort::lane::has_avx2();
    println!(
        "{runs} perturbed paper runs ({} s each), {rounds} rounds, CPU time of one thread; AVX2 {}",
        loaded.spec.time.duration,
        if avx2 { "used" } else { "not available" }
    );
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    if std::env::args().any(|a| a == "--lanes-only") {
        // for a profile of the lanes alone
        let (t4, _) = in_lanes(&models, &loaded);
        println!("lanes {:.0} ms", ms(t4));
        return;
    }
    if std::env::args().any(|a| a == "--alone-only") {
        // for a profile of the runs alone
        let (t1, _) = alone(&models, &loaded);
        println!("alone {:.0} ms", ms(t1));
        return;
    }
    let (mut avx2_ratios, mut portable_ratios, mut per_run) = (Vec::new(), Vec::new(), Vec::new());
    // each way's fastest group of four runs over all rounds: a shared machine's load only ever
    // adds time, so the fastest group is the one least disturbed (every run takes as many
    // steps: the perturbations move initial positions only)
    let mut fastest = [Duration::MAX; 3];
    for round in 0..rounds {
        let groups = interleaved(&models, &loaded);
        let [t1, t4, tp] = groups.iter().fold([Duration::ZERO; 3], |mut sum, g| {
            for (s, t) in sum.iter_mut().zip(g) {
                *s += *t;
            }
            sum
        });
        // a last group of fewer than four runs is left out: it takes less time
        for (g, _) in groups.iter().zip(models.chunks(4)).filter(|(_, runs)| runs.len() == 4) {
            for (f, t) in fastest.iter_mut().zip(g) {
                *f = (*f).min(*t);
            }
        }
        let (r4, rp) = (t1.as_secs_f64() / t4.as_secs_f64(), t1.as_secs_f64() / tp.as_secs_f64());
        println!(
            "round {round}: alone {:.0} ms, lanes {:.0} ms ({r4:.2}x), lanes portable {:.0} ms ({rp:.2}x)",
            ms(t1),
            ms(t4),
            ms(tp),
        );
        avx2_ratios.push(r4);
        portable_ratios.push(rp);
        per_run.push([t1, t4, tp].map(|t| ms(t) / runs as f64));
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (lo, hi) =
        (avx2_ratios.iter().copied().fold(f64::INFINITY, f64::min), avx2_ratios.iter().copied().fold(0.0, f64::max));
    let (r4, rp) = (median(&mut avx2_ratios), median(&mut portable_ratios));
    let column = |k: usize| median(&mut per_run.iter().map(|r| r[k]).collect());
    println!(
        "median of the rounds: lanes {r4:.2}x one run's throughput (rounds {lo:.2}-{hi:.2}x), lanes portable \
         {rp:.2}x; per run: alone {:.1} ms, lanes {:.1} ms, lanes portable {:.1} ms",
        column(0),
        column(1),
        column(2)
    );
    if fastest[0] < Duration::MAX {
        let ratio = |k: usize| fastest[0].as_secs_f64() / fastest[k].as_secs_f64();
        println!(
            "fastest groups of four: alone {:.1} ms, lanes {:.1} ms ({:.2}x), lanes portable {:.1} ms ({:.2}x)",
            ms(fastest[0]),
            ms(fastest[1]),
            ratio(1),
            ms(fastest[2]),
            ratio(2)
        );
    }
}
