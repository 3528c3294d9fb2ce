//! The cost of derivatives: one run over dual numbers (four tangents) against the run in `f64`,
//! side by side: `cargo bench --bench sensitivity [-- --rounds K --duration S]`.
//!
//! For the paper scenario and Theorem 1's integrator chains, round after round: the `f64` run
//! (no recorder), then the dual run of the same model (`DualSimulation`, its four tangents
//! seeded on x(0), the metric's samples read), each timed in this thread's CPU time. Prints the
//! medians, the dual run's cost in `f64` runs and the cost per tangent,
//! (t_dual − t_f64) / (4 t_f64), against the two runs per parameter of central differences.

use std::path::Path;
use std::sync::Arc;

use cohort::model::Model;
use cohort::simulate::{DualSimulation, Simulation};
use cohort::spec::load_spec;
use cohort_plugins as _;

mod support;
use support::{arg, thread_cpu_time};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn bench(name: &str, spec: &Path, duration: Option<f64>, rounds: usize) {
    let mut loaded = load_spec(spec).expect("the spec loads");
    if let Some(d) = duration {
        loaded.spec.time.duration = d;
    }
    let model = Arc::new(Model::assemble(&loaded).expect("the spec assembles"));
    let time = loaded.spec.time.clone();
    // four tangents on the first four numbers of x(0)
    let seeds: Vec<(usize, [f64; 4])> = (0..4)
        .map(|k| {
            let mut t = [0.0; 4];
            t[k] = 1.0;
            (k, t)
        })
        .collect();
    let (mut plain, mut dual) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        let start = thread_cpu_time();
        let mut sim = Simulation::new(model.clone(), time.clone());
        sim.run(&mut [], |_| {}).expect("the run succeeds");
        plain.push((thread_cpu_time() - start).as_secs_f64());

        let start = thread_cpu_time();
        let mut sim = DualSimulation::new(model.clone(), time.clone(), &seeds).expect("the model runs in duals");
        let mut samples = 0u64;
        sim.run(|_, bodies| samples += bodies.len() as u64).expect("the dual run succeeds");
        dual.push((thread_cpu_time() - start).as_secs_f64());
        assert!(samples > 0);
    }
    let (p, d) = (median(plain), median(dual));
    let per_tangent = (d - p) / (4.0 * p);
    println!(
        "{name:<18} {:>5.1} s simulated   f64 run {:>8.1} ms   dual run (4 tangents) {:>8.1} ms = {:.2} runs   \
         per tangent {:.2} run (central differences: 2 runs)",
        time.duration,
        p * 1e3,
        d * 1e3,
        d / p,
        per_tangent
    );
}

fn main() {
    let rounds = arg("--rounds").map_or(5, |r| r as usize).max(1);
    let duration = arg("--duration");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    println!("sensitivity: {rounds} rounds, medians of this thread's CPU time");
    bench("paper_section5", &root.join("specs/paper_section5.ron"), duration.or(Some(4.0)), rounds);
    bench("integrator_chains", &root.join("specs/integrator_chains.ron"), duration, rounds);
}
