//! The engine's speed: the paper run, quadrotor swarms from 10 to 10^5 agents, threads.
//!
//! `cargo bench --bench engine -- [paper] [swarm] [threads] [swarm_10k] [assembly] [--runs K]
//! [--duration S] [--agents N] [--on THREADS] [--cpu]`. Cases are run round-robin so that
//! a slow moment of a shared machine hits all of them; each line gives the median.
//!
//! `cargo bench --bench engine -- integrators [--runs K]` (only when named): work against
//! accuracy of RK4 and Dormand–Prince on the paper run (`docs/performance.md`).
//!
//! `cargo bench --bench engine -- estimators [--runs K] [--duration S]` (only when named): the
//! paper run with a 30 Hz camera under each range estimator, side by side, and what each costs
//! per edge and step beyond the paper's observer (`docs/estimators.md`).

#[path = "util/swarm_spec.rs"]
mod swarm_spec;

use std::path::Path;
use std::time::{Duration, Instant};

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use cohort::prelude::*;
use cohort_plugins as _;

mod support;
use support::thread_cpu_time;

/// Counts the bytes held on the heap, to measure what a network costs per agent.
struct Counting;

static HELD: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator and only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        HELD.fetch_add(layout.size(), Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        HELD.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        HELD.fetch_add(new_size, Ordering::Relaxed);
        HELD.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocated() -> usize {
    HELD.load(Ordering::Relaxed)
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

/// Time of one run without recorders (assembly excluded, x(0) included): wall time, or this
/// thread's CPU time with `--cpu`.
fn simulate(loaded: &LoadedSpec) -> (Duration, RunStats) {
    simulate_on(loaded, 1)
}

/// [`simulate`] on `threads` threads.
fn simulate_on(loaded: &LoadedSpec, threads: usize) -> (Duration, RunStats) {
    let net = Model::assemble(loaded).expect("the spec assembles");
    let cpu = std::env::args().any(|a| a == "--cpu");
    let (wall, busy) = (Instant::now(), thread_cpu_time());
    let threads = cohort::run::Threads::Exactly(threads);
    let mut sim = Simulation::with_threads(net, loaded.spec.time.clone(), threads).expect("threads start");
    let stats = sim.run(&mut [], |_| {}).expect("the run succeeds");
    (if cpu { thread_cpu_time() - busy } else { wall.elapsed() }, stats)
}

fn paper(runs: usize, duration: Option<f64>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/paper_section5.ron");
    let mut loaded = load_spec(&path).expect("the paper spec loads");
    if let Some(d) = duration {
        loaded.spec.time.duration = d;
    }
    let times: Vec<Duration> = (0..runs).map(|_| simulate(&loaded).0).collect();
    let m = median(times);
    println!("paper_section5 (20 s, 1 ms RK4, 5 vehicles, 13 observers): {:.1} ms median of {runs}", ms(m));
}

fn swarm(runs: usize, sizes: &[usize], threads: usize) {
    println!("quadrotor swarms, 2 random switching trees, no recording, {threads} thread(s):");
    println!("{:>8} {:>10} {:>14} {:>16}", "agents", "steps", "ns/agent-step", "agent-steps/s");
    for &n in sizes {
        // about 2e7 agent-steps per run, at least 20 steps
        let steps = (2e7 / n as f64).clamp(20.0, 2000.0);
        let duration = (steps * 0.001).max(0.02);
        let text = swarm_spec::swarm_spec(n, duration, 2);
        let loaded = parse_spec(text, Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/swarm.ron"))
            .expect("the swarm spec parses");
        let mut times = Vec::new();
        let mut steps_taken = 0;
        for _ in 0..runs {
            let (t, stats) = simulate_on(&loaded, threads);
            times.push(t);
            steps_taken = stats.steps;
        }
        let m = median(times);
        let per = m.as_secs_f64() / (steps_taken as f64 * n as f64);
        println!("{n:>8} {steps_taken:>10} {:>14.0} {:>16.3e}", per * 1e9, 1.0 / per);
    }
}

/// How long a cache line written by one thread takes to reach another, in ns: two threads hand
/// a counter back and forth. On a virtual machine this moves with where the host puts the
/// virtual cores (from about 50 ns when they share a cache to over 200 ns when they do not),
/// and a network on two threads gains or loses with it, so `threads` prints it with each row.
fn handoff_ns() -> f64 {
    use std::sync::atomic::AtomicU64;
    const ROUNDS: u64 = 200_000;
    let flag = AtomicU64::new(0);
    // spins, then gives the core away (on a single core the other thread needs it)
    let wait_for = |value: u64| {
        let mut spins = 0u32;
        while flag.load(Ordering::Acquire) != value {
            spins += 1;
            if spins < 1 << 12 {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
    };
    let started = Instant::now();
    std::thread::scope(|s| {
        s.spawn(|| {
            for k in 0..ROUNDS {
                wait_for(2 * k + 1);
                flag.store(2 * k + 2, Ordering::Release);
            }
        });
        for k in 0..ROUNDS {
            flag.store(2 * k + 1, Ordering::Release);
            wait_for(2 * k + 2);
        }
    });
    started.elapsed().as_secs_f64() * 1e9 / (2 * ROUNDS) as f64
}

/// One large network on one and on two threads, side by side, with the cores' hand-off time
/// measured before and after each pair of runs.
fn threads(runs: usize, sizes: &[usize]) {
    println!("quadrotor swarms on 1 and 2 threads (medians of {runs}, interleaved):");
    println!("{:>8} {:>12} {:>12} {:>8} {:>16}", "agents", "1 thread", "2 threads", "speedup", "hand-off (ns)");
    for &n in sizes {
        // about 2e6 agent-steps per run, at least 50 steps
        let steps = (2e6 / n as f64).clamp(50.0, 2000.0);
        let text = swarm_spec::swarm_spec(n, steps * 0.001, 2);
        let loaded = parse_spec(text, Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/swarm.ron"))
            .expect("the swarm spec parses");
        let (mut one, mut two, mut handoff) = (Vec::new(), Vec::new(), vec![handoff_ns()]);
        for _ in 0..runs {
            one.push(simulate_on(&loaded, 1).0);
            two.push(simulate_on(&loaded, 2).0);
            handoff.push(handoff_ns());
        }
        let (a, b) = (median(one), median(two));
        let (low, high) = handoff.iter().fold((f64::MAX, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
        println!(
            "{n:>8} {:>10.1}ms {:>10.1}ms {:>8.2} {:>16}",
            ms(a),
            ms(b),
            a.as_secs_f64() / b.as_secs_f64(),
            format!("{low:.0}-{high:.0}")
        );
    }
}

/// `specs/swarm_10k.ron` (10^4 quadrotors and AUVs, range-limited graphs of 1-3 neighbours, an
/// observer per edge) for `duration` seconds on 1 and 2 threads, interleaved.
fn swarm_10k(runs: usize, duration: f64) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/swarm_10k.ron");
    let mut loaded = load_spec(&path).expect("specs/swarm_10k.ron loads");
    loaded.spec.time.duration = duration;
    let (mut one, mut two) = (Vec::new(), Vec::new());
    let mut steps = 0;
    for _ in 0..runs {
        let (t, stats) = simulate_on(&loaded, 1);
        one.push(t);
        steps = stats.steps;
        two.push(simulate_on(&loaded, 2).0);
    }
    let (a, b) = (median(one), median(two));
    let agent_steps = steps as f64 * 1e4;
    println!("swarm_10k ({duration} s, {steps} steps, medians of {runs}, interleaved):");
    println!(
        "  1 thread {:.2} s ({:.3e} agent-steps/s), 2 threads {:.2} s ({:.3e} agent-steps/s), speedup {:.2}",
        a.as_secs_f64(),
        agent_steps / a.as_secs_f64(),
        b.as_secs_f64(),
        agent_steps / b.as_secs_f64(),
        a.as_secs_f64() / b.as_secs_f64()
    );
}

/// Parsing and assembling generated swarms (the spec text is made outside the timing).
fn assembly(sizes: &[usize]) {
    use swarm_spec::SwarmSchedule::*;
    println!("assembly of quadrotor swarms:");
    println!("{:>8} {:>16} {:>10} {:>12} {:>14}", "agents", "schedule", "parse (s)", "assemble (s)", "bytes/agent");
    for (n, schedule) in
        sizes.iter().flat_map(|&n| [RandomSwitching, Periodic, Scripted, Fixed, RangeLimited].map(|s| (n, s)))
    {
        let text = swarm_spec::swarm_spec_with(n, 1.0, &swarm_spec::swarm_schedule(n, schedule));
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/swarm.ron");
        let started = Instant::now();
        let loaded = parse_spec(text, path).expect("the swarm spec parses");
        let parsed = started.elapsed();
        let before = allocated();
        let started = Instant::now();
        let net = Model::assemble(&loaded).expect("the swarm assembles");
        let assembled = started.elapsed();
        let sim = Simulation::new(net, loaded.spec.time.clone());
        let bytes = allocated().saturating_sub(before) as f64 / n as f64;
        drop(sim);
        println!(
            "{n:>8} {:>16} {:>10.3} {:>12.3} {bytes:>14.0}",
            format!("{schedule:?}"),
            parsed.as_secs_f64(),
            assembled.as_secs_f64()
        );
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let runs =
        args.iter().position(|a| a == "--runs").and_then(|k| args.get(k + 1)).and_then(|v| v.parse().ok()).unwrap_or(5);
    let duration =
        args.iter().position(|a| a == "--duration").and_then(|k| args.get(k + 1)).and_then(|v| v.parse().ok());
    // `--agents N`: only that size in `swarm` and `threads`
    let agents: Option<usize> =
        args.iter().position(|a| a == "--agents").and_then(|k| args.get(k + 1)).and_then(|v| v.parse().ok());
    // `--on K`: the `swarm` case on K threads
    let on = args.iter().position(|a| a == "--on").and_then(|k| args.get(k + 1)).and_then(|v| v.parse().ok());
    let sizes = |all: &[usize]| agents.map_or_else(|| all.to_vec(), |n| vec![n]);
    let cases = ["paper", "swarm", "threads", "swarm_10k", "assembly", "integrators", "estimators"];
    let want = |name: &str| !args.iter().any(|a| cases.contains(&a.as_str())) || args.iter().any(|a| a == name);
    // `integrators` and `estimators` run only when named
    let named = ["integrators", "estimators"];
    let want = |name: &str| want(name) && (!named.contains(&name) || args.iter().any(|a| a == name));
    if want("paper") {
        paper(runs, duration);
    }
    if want("swarm") {
        swarm(runs.min(3), &sizes(&[10, 100, 1000, 10_000, 100_000]), on.unwrap_or(1));
    }
    if want("threads") {
        threads(runs.min(5), &sizes(&[1000, 10_000]));
    }
    if want("swarm_10k") {
        swarm_10k(runs.min(3), duration.unwrap_or(0.2));
    }
    if want("assembly") {
        assembly(&[10_000, 100_000]);
    }
    if want("integrators") {
        integrators(runs.min(3));
    }
    if want("estimators") {
        estimators(runs, duration.unwrap_or(2.0));
    }
}

/// The paper run with bearings from a 30 Hz camera of 0.5° noise under each estimator, run
/// round-robin; each line gives the median run time and the cost per edge and step beyond the
/// paper's observer's.
fn estimators(runs: usize, duration: f64) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/paper_section5.ron");
    let paper = std::fs::read_to_string(&path).expect("the paper spec");
    let observer =
        r#"observer: {"RangeObserver": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)}"#;
    let camera = r#"edge_sensors: [{"Noisy": (sensor: {"Bearing": ()}, rate: 30.0, noise: [(signal: "bearing", model: Direction(std_deg: 0.5))])}]"#;
    let late_camera = r#"edge_sensors: [{"Noisy": (sensor: {"Bearing": ()}, rate: 30.0, latency_frames: 2, noise: [(signal: "bearing", model: Direction(std_deg: 0.5))])}]"#;
    let cases = [
        ("RangeObserver (16)-(20)", camera, observer),
        (
            "BearingPredictor + (16)-(20)",
            camera,
            r#"observer: {"BearingPredictor": (observer: {"RangeObserver": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)})}"#,
        ),
        (
            "PseudoLinearKalman",
            camera,
            r#"observer: {"PseudoLinearKalman": (bearing_std: 0.008727, initial_range_std: 3.0, process_noise: 0.01)}"#,
        ),
        (
            "SphericalKalman",
            camera,
            r#"observer: {"SphericalKalman": (bearing_std: 0.008727, initial_range_std: 3.0, velocity_noise: 1e-5)}"#,
        ),
        (
            "SphericalKalman, 2 late",
            late_camera,
            r#"observer: {"SphericalKalman": (bearing_std: 0.008727, initial_range_std: 3.0, velocity_noise: 1e-5, frame_buffer: 2)}"#,
        ),
    ];
    let specs: Vec<LoadedSpec> = cases
        .iter()
        .map(|(_, c, o)| {
            let text = paper.replace(r#"edge_sensors: [{"Bearing": ()}]"#, c).replace(observer, o);
            let mut loaded = parse_spec(text, &path).expect("the variant parses");
            loaded.spec.time.duration = duration;
            loaded
        })
        .collect();
    let model = Model::assemble(&specs[0]).expect("the variant assembles");
    let observed = model.edges().iter().filter(|e| e.has_observer && !e.from_reference).count();
    let mut times = vec![Vec::new(); specs.len()];
    let mut edge_steps = 0.0;
    for _ in 0..runs {
        for (k, loaded) in specs.iter().enumerate() {
            let (t, stats) = simulate(loaded);
            times[k].push(t);
            edge_steps = (observed as u64 * stats.steps) as f64;
        }
    }
    let medians: Vec<Duration> = times.into_iter().map(median).collect();
    println!(
        "the paper run, {duration} s, 30 Hz camera with 0.5°, {observed} observed edges (median of {runs}, round-robin):"
    );
    for ((name, _, _), m) in cases.iter().zip(&medians) {
        let extra = (m.as_secs_f64() - medians[0].as_secs_f64()) * 1e9 / edge_steps;
        println!("  {name:<30} {:>8.1} ms   {extra:>+8.1} ns per edge and step beyond the paper's observer", ms(*m));
    }
}

/// Every agent's position at every sample.
#[derive(Default)]
struct Positions(Vec<f64>);

impl Recorder for Positions {
    fn sample(&mut self, _t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        for i in 0..net.agent_count() {
            self.0.extend(net.body(i).position.iter());
        }
        Ok(())
    }
}

/// The paper run with `integrator` (an `integrator:` field, or none) at `step`: its positions
/// at the samples, what it did and its median wall time over `runs` runs (`None` if it
/// diverged).
fn paper_with(integrator: &str, step: f64, runs: usize) -> Option<(Positions, RunStats, Duration)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/paper_section5.ron");
    let text = std::fs::read_to_string(&path).expect("the paper spec is readable");
    let from = "time: (step: 0.001, duration: 20.0, sample_period: 0.01),";
    assert!(text.contains(from));
    let time = format!("time: (step: {step}, duration: 20.0, sample_period: 0.01{integrator}),");
    let loaded = parse_spec(text.replace(from, &time), path).expect("the variant parses");
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let net = Model::assemble(&loaded).expect("the spec assembles");
        let mut sim = Simulation::new(net, loaded.spec.time.clone());
        let mut positions = Positions::default();
        let started = Instant::now();
        let stats = sim.run(&mut [&mut positions], |_| {}).ok()?;
        times.push(started.elapsed());
        last = Some((positions, stats));
    }
    last.map(|(p, s)| (p, s, median(times)))
}

/// Work against accuracy on the paper run: RK4 at 4 … 0.25 ms and Dormand–Prince at
/// rtol = atol = 1e-4 … 1e-10, each against RK4 at 0.05 ms.
fn integrators(runs: usize) {
    let (reference, _, _) = paper_with("", 0.00005, 1).expect("the reference run succeeds");
    let error = |p: &Positions| {
        assert_eq!(p.0.len(), reference.0.len());
        p.0.chunks_exact(3)
            .zip(reference.0.chunks_exact(3))
            .map(|(a, b)| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt())
            .fold(0.0, f64::max)
    };
    println!("paper_section5, 20 s: largest position error over the 2001 samples against RK4 at 0.05 ms");
    println!("(wall times: medians of {runs}, recording every agent's position)");
    println!(
        "{:<28} {:>12} {:>10} {:>10} {:>12} {:>10}",
        "integrator", "max error m", "steps", "rejected", "evaluations", "wall ms"
    );
    let mut cases: Vec<(String, String, f64)> = [0.004, 0.002, 0.001, 0.0005, 0.00025]
        .iter()
        .map(|&h| (format!("RK4 h = {} ms", h * 1e3), String::new(), h))
        .collect();
    for tol in [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10] {
        cases.push((
            format!("DP rtol = atol = {tol:e}"),
            format!(", integrator: DormandPrince(rtol: {tol:e}, atol: {tol:e})"),
            0.001,
        ));
    }
    for (name, integrator, step) in cases {
        match paper_with(&integrator, step, runs) {
            Some((p, stats, wall)) => println!(
                "{name:<28} {:>12.3e} {:>10} {:>10} {:>12} {:>10.1}",
                error(&p),
                stats.steps,
                stats.rejected_steps,
                stats.evaluations,
                ms(wall)
            ),
            None => println!("{name:<28} {:>12}", "diverged"),
        }
    }
}
