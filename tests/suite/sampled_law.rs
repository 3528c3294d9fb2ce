//! Sampled laws (issue 26's Python laws stand on them): a law computed outside the engine at
//! t_k = k·T, its outputs external inputs held on [t_k, t_(k+1)) (`SampledLaw`).

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::util;

use cohort::prelude::*;
use cohort::run::RunView;
use cohort::simulate::{HeldInputs, SampledLaw};

/// Two integrators ẋ_i = u_i with u_i external inputs (0 at t = 0), positions on the bus as `x`.
fn two_integrators(step: f64) -> LoadedSpec {
    util::parse(&format!(
        r#"(time: (step: {step}, duration: 2.0, sample_period: 0.1), world: (gravity: (0.0, 0.0, 0.0)),
            agents: [
              (name: "a", plant: {{"ToyIntegrator": (x0: 1.0)}},
               sensors: [{{"External": (signal: "u", initial: [0.0])}}, {{"ToyPosition": ()}}]),
              (name: "b", plant: {{"ToyIntegrator": (x0: -1.0)}},
               sensors: [{{"External": (signal: "u", initial: [0.0])}}, {{"ToyPosition": ()}}]),
            ],
            topology: (schedule: {{"Fixed": (graph: (name: "G", receives: {{"a": ["b"], "b": ["a"]}}))}}))"#
    ))
}

/// Sampled consensus: u_a = g (x_b − x_a), u_b = g (x_a − x_b) from the positions at t_k.
struct SampledConsensus {
    gain: f64,
    period: f64,
    calls: Arc<AtomicUsize>,
}

impl SampledLaw for SampledConsensus {
    fn name(&self) -> &str {
        "consensus"
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn update(&mut self, _t: f64, run: &RunView<'_>, inputs: &mut HeldInputs) -> Result<(), String> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        let x_at = run.layouts().agent.find("x").ok_or("no `x`")?.offset;
        let x = [run.agent_bus(0)[x_at], run.agent_bus(1)[x_at]];
        for (i, j) in [(0, 1), (1, 0)] {
            let u = run.model().external_inputs(i).find(|e| e.name == "u").ok_or("no `u`")?;
            inputs.set(i, &u, &[self.gain * (x[j] - x[i])])?;
        }
        Ok(())
    }
}

fn simulation(step: f64, period: f64, calls: &Arc<AtomicUsize>) -> Simulation {
    let loaded = two_integrators(step);
    let model = Model::assemble(&loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    let mut sim = Simulation::new(model, loaded.spec.time.clone());
    sim.add_sampled_law(Box::new(SampledConsensus { gain: 2.0, period, calls: calls.clone() })).unwrap();
    sim
}

/// Between its times the law's inputs are constant, so RK4 integrates ẋ = u exactly, and the
/// disagreement d = x_a − x_b of the sampled law obeys d_(k+1) = (1 − 2gT) d_k; the mean is
/// kept. This holds with a period that is not a multiple of the step (the run lands on t_k).
#[test]
fn a_sampled_law_is_held_between_its_times_exactly() {
    for (step, period) in [(0.01, 0.1), (0.01, 0.035), (0.004, 0.05)] {
        let calls = Arc::new(AtomicUsize::new(0));
        let mut sim = simulation(step, period, &calls);
        let mut trace = util::Trace::default();
        sim.run(&mut [&mut trace], |_| {}).expect("the run completes");
        trace.assert_complete(2.0);
        let (xa, xb) = (sim.state()[0], sim.state()[1]);
        // t_k < 2 s: the laws' times before the end (the final time starts no interval)
        let times = (0..).take_while(|&k| (k as f64) * period < 2.0 - 1e-9).count();
        let t_last = (times - 1) as f64 * period;
        let d_last = 2.0 * (1.0 - 2.0 * 2.0 * period).powi(times as i32 - 1);
        let d_end = d_last * (1.0 - 2.0 * 2.0 * (2.0 - t_last));
        assert!(((xa - xb) - d_end).abs() < 1e-12, "T = {period}: d(2) = {}, expected {d_end}", xa - xb);
        assert!((xa + xb).abs() < 1e-12, "the mean is kept: {}", xa + xb);
        assert_eq!(calls.load(Ordering::Relaxed), times, "T = {period}: one call per t_k < 2 s");
        // at t_k the buses (what recorders sample there) hold u(t_k), the value just set
        let mut fresh = simulation(step, period, &calls);
        let u_at = fresh.view().layouts().agent.find("u").unwrap().offset;
        assert_eq!(fresh.view().agent_bus(0)[u_at], 0.0, "before the first call: the initial value");
        fresh.advance(0.0).unwrap();
        assert_eq!(fresh.view().agent_bus(0)[u_at], 2.0 * (-1.0 - 1.0), "u_a(0) = g (x_b(0) − x_a(0))");
    }
}

/// Stopping at and between the law's times, and a snapshot restored at one, change no bit and
/// call the law once per time.
#[test]
fn stepping_a_sampled_law_in_chunks_gives_the_bits_of_one_run() {
    let calls = Arc::new(AtomicUsize::new(0));
    let mut one = simulation(0.01, 0.05, &calls);
    one.advance(1.5).unwrap();
    let once = calls.swap(0, Ordering::Relaxed);
    assert_eq!(once, 31, "t_k = 0, 0.05, …, 1.5: a stop on t_k calls the law there (the buses show u(t_k))");

    let mut chunked = simulation(0.01, 0.05, &calls);
    for until in [0.05, 0.05, 0.37, 0.5] {
        chunked.advance(until).unwrap();
    }
    let snapshot = chunked.snapshot();
    chunked.advance(1.0).unwrap();
    chunked.restore(snapshot).unwrap();
    let before = calls.load(Ordering::Relaxed);
    for until in [1.0, 1.5] {
        chunked.advance(until).unwrap();
    }
    assert_eq!(one.state(), chunked.state(), "the same bits");
    assert_eq!(
        calls.load(Ordering::Relaxed) - before,
        20,
        "t_k = 0.55 … 1.5 once each: the snapshot at 0.5 was taken after the call there"
    );
}

/// A law that sets a wrong value stops the run with its name, time and reason.
#[test]
fn a_failing_law_stops_the_run_with_its_name_and_time() {
    struct Bad;
    impl SampledLaw for Bad {
        fn name(&self) -> &str {
            "bad"
        }
        fn period(&self) -> f64 {
            0.5
        }
        fn update(&mut self, t: f64, run: &RunView<'_>, inputs: &mut HeldInputs) -> Result<(), String> {
            let u = run.model().external_inputs(0).next().expect("an input");
            inputs.set(0, &u, &[if t < 1.0 { 0.0 } else { f64::NAN }])
        }
    }
    let loaded = two_integrators(0.01);
    let mut sim = Simulation::new(Model::assemble(&loaded).unwrap(), loaded.spec.time.clone());
    let e = sim.add_sampled_law(Box::new(SampledConsensus { gain: 1.0, period: 0.0, calls: Default::default() }));
    assert!(e.unwrap_err().to_string().contains("give it a positive period"));
    sim.add_sampled_law(Box::new(Bad)).unwrap();
    let mut trace = util::Trace::default();
    let e = sim.run(&mut [&mut trace], |_| {}).unwrap_err();
    assert_eq!(
        e.to_string(),
        "at t = 1 s, the sampled law `bad` failed: `u` takes finite numbers, got NaN; the run stopped (everything recorded until then was kept)"
    );
    assert_eq!(sim.t(), 1.0);
}
