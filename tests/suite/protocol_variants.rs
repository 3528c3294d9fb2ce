//! Remark 4: the generalized Slotine–Li construction with other first-order consensus laws
//! (finite-time, bounded) and another sliding law (sign), on Theorem 1's integrator chains and on
//! the vehicles' position loop (44). Each test checks a number the theory gives.

use crate::util;

use cohort::prelude::*;
use nalgebra::Vector3;

/// Five chains of order m in R³, a0 following a reference at rest at the origin, formation
/// offsets p_i = (i, 0, 0), every agent at rest at x_i(0) = p_i + (2 + i, 1 − i/2, 0.5 i).
fn chain_spec(m: usize, protocol: &str, plant_extra: &str, schedule: &str, step: f64, duration: f64) -> String {
    let agents: Vec<String> = (0..5)
        .map(|i| {
            let link = if i == 0 { ", reference: (name: \"r\")" } else { "" };
            let x = i as f64;
            format!(
                "(name: \"a{i}\", template: \"chain\", initial: (position: ({:?}, {:?}, {:?})){link})",
                x + 2.0 + x,
                1.0 - 0.5 * x,
                0.5 * x
            )
        })
        .collect();
    let offsets: Vec<String> = (0..5).map(|i| format!("\"a{i}\": ({:?}, 0.0, 0.0)", i as f64)).collect();
    format!(
        r#"(
    time: (step: {step:?}, duration: {duration:?}, sample_period: {step:?}),
    world: (gravity: (0.0, 0.0, 0.0)),
    templates: {{"chain": (
        plant: {{"IntegratorChain": (order: {m}, dim: 3{plant_extra})}},
        protocol: {{"GeneralizedSlotineLi": {protocol}}},
    )}},
    references: {{"r": {{"Constant": (position: (0.0, 0.0, 0.0))}}}},
    agents: [{}],
    formation: {{"Offsets": (offsets: {{{}}})}},
    topology: (schedule: {schedule}),
)"#,
        agents.join(",\n"),
        offsets.join(", ")
    )
}

/// a1 ← a0, a2 ← a1, a3 ← a0, a4 ← {a1, a3}: depths (I − W)⁻¹ 1 = (1, 2, 3, 2, 3).
const TREE: &str =
    r#"{"Fixed": (graph: (name: "tree", receives: {"a1": ["a0"], "a2": ["a1"], "a3": ["a0"], "a4": ["a1", "a3"]}))}"#;
const TREE_DEPTHS: [f64; 5] = [1.0, 2.0, 3.0, 2.0, 3.0];

/// Every follower hears a0.
const STAR: &str =
    r#"{"Fixed": (graph: (name: "star", receives: {"a1": ["a0"], "a2": ["a0"], "a3": ["a0"], "a4": ["a0"]}))}"#;

/// Per sample: each agent's local disagreement x_i − (1/Ξ_i) Σ_j a_ij (x_j + d_ij) (the paper's
/// formation error, ε of the consensus law for m = 1) and its chain input u_i.
#[derive(Default)]
struct Chains {
    t: Vec<f64>,
    error: Vec<Vec<Vector3<f64>>>,
    input: Vec<Vec<Vector3<f64>>>,
}

impl Recorder for Chains {
    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        let input = net.layouts().agent.find("chain_input").expect("chains have an input").offset;
        self.t.push(t);
        let n = net.agent_count();
        self.error.push((0..n).map(|i| net.formation_error(i, t).expect("a formation")).collect());
        self.input.push(
            (0..n)
                .map(|i| {
                    let b = net.agent_bus(i);
                    Vector3::new(b[input], b[input + 1], b[input + 2])
                })
                .collect(),
        );
        Ok(())
    }
}

impl Chains {
    fn at(&self, t: f64) -> usize {
        self.t.iter().position(|s| (s - t).abs() < 1e-9).unwrap_or_else(|| panic!("no sample at {t}"))
    }
    /// max over agents and components of |ε| at sample k.
    /// NaN if any component is NaN.
    fn worst(&self, k: usize) -> f64 {
        util::max_of(self.error[k].iter().flat_map(|e| [e.x.abs(), e.y.abs(), e.z.abs()]))
    }
    /// max over the samples of |u_ic| for agent i, NaN if any is NaN.
    fn peak_input(&self, i: usize) -> f64 {
        util::max_of(self.input.iter().flat_map(|u| [u[i].x.abs(), u[i].y.abs(), u[i].z.abs()]))
    }
}

fn run(text: &str) -> Chains {
    let loaded = util::parse(text);
    let network = Model::assemble(&loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    let mut sim = Simulation::new(network, loaded.spec.time.clone());
    let mut chains = Chains::default();
    sim.run(&mut [&mut chains], |_| {}).unwrap_or_else(|e| panic!("the run completes: {e}"));
    let duration = loaded.spec.time.duration;
    assert!(chains.t.last().is_some_and(|t| (t - duration).abs() < 1e-9), "the run reached {duration} s");
    chains
}

/// The finite-time law's settling bound max_{i,c} |ε_ic(t_k)|^{1−β} / (κ(1−β)) from sample k.
fn settling_bound(chains: &Chains, k: usize, gain: f64, beta: f64) -> f64 {
    chains.worst(k).powf(1.0 - beta) / (gain * (1.0 - beta))
}

const FINITE_TIME: &str = "FiniteTime(gain: 1.0, exponent: 0.5)";

#[test]
fn the_finite_time_law_reaches_consensus_at_its_settling_bound_on_a_fixed_graph() {
    // m = 1: q = x, so each agent's ε obeys ε̇ = −sig(ε)^{1/2} and reaches zero at 2 √|ε(0)|
    let text = chain_spec(1, &format!("(alpha: [], consensus: {FINITE_TIME})"), "", TREE, 0.001, 8.0);
    let chains = run(&text);
    let bound = settling_bound(&chains, 0, 1.0, 0.5);
    assert!((3.0..6.0).contains(&bound), "bound {bound}");
    let at = |t: f64| chains.worst(chains.at((t / 0.001f64).round() * 0.001));
    // the worst component is still far from zero at 80 % of the bound: (κ(1−β)(T − t))² = (0.1 T)²
    // (measured 0.12010 against 0.12000; bound ±1 %)
    assert!(at(0.8 * bound) > 0.5 * (0.1 * bound).powi(2), "{}", at(0.8 * bound));
    assert!((at(0.8 * bound) / (0.1 * bound).powi(2) - 1.0).abs() < 0.01, "{}", at(0.8 * bound));
    // and is zero (to the integrator's limit cycle, ~(κh)²) just after it, for good
    assert!(at(bound + 0.05) < 1e-4, "{}", at(bound + 0.05));
    let k = chains.at((bound / 0.001f64).ceil() * 0.001 + 0.05);
    let after = util::max_of((k..chains.t.len()).map(|k| chains.worst(k)));
    assert!(after < 1e-4, "after the bound: {after}");
    // the linear law with the same slope is still 0.45 % away then: e^{−T}·|ε(0)|
    let linear = run(&chain_spec(1, "(alpha: [1.0])", "", TREE, 0.001, 8.0));
    assert!(linear.worst(k) > 1e-3, "linear {}", linear.worst(k));
    // exactly e^{−t}·max|ε(0)| (measured to 3e-14 m; bound 1e-6 relative)
    let theory = chains.worst(0) * (-linear.t[k]).exp();
    assert!(
        (linear.worst(k) / theory - 1.0).abs() < 1e-6,
        "linear {} against e^(-t)|ε(0)| = {theory}",
        linear.worst(k)
    );
}

#[test]
fn the_finite_time_law_settles_after_a_switch_and_stays_through_later_switches() {
    // star until 0.5 s, then the tree until 10 s, then the star, then the tree again
    let schedule = r#"{"Scripted": (graphs: [(name: "star", receives: {"a1": ["a0"], "a2": ["a0"], "a3": ["a0"], "a4": ["a0"]}),
            (name: "tree", receives: {"a1": ["a0"], "a2": ["a1"], "a3": ["a0"], "a4": ["a1", "a3"]})],
            sequence: [(0.0, "star"), (0.5, "tree"), (10.0, "star"), (11.0, "tree")])}"#;
    let text = chain_spec(1, &format!("(alpha: [], consensus: {FINITE_TIME})"), "", schedule, 0.001, 13.0);
    let chains = run(&text);
    // the sample at 0.5 s is taken after the switch: ε of the tree
    let k = chains.at(0.5);
    let bound = 0.5 + settling_bound(&chains, k, 1.0, 0.5);
    let at = |t: f64| chains.worst(chains.at((t / 0.001f64).round() * 0.001));
    // measured: 3.464 s
    assert!(bound < 9.0 && (bound - 3.464).abs() < 0.01, "bound {bound}");
    assert!(at(0.5 + 0.8 * (bound - 0.5)) > 1e-3);
    // from 0.5 s on the tree: (κ(1−β)(T − t))² = (0.1 (T − 0.5))² at 80 % of the interval (measured
    // 0.08794 against 0.08786; bound ±1 %)
    let theory = (0.1 * (bound - 0.5)).powi(2);
    assert!(
        (at(0.5 + 0.8 * (bound - 0.5)) / theory - 1.0).abs() < 0.01,
        "{} against {theory}",
        at(0.5 + 0.8 * (bound - 0.5))
    );
    assert!(at(bound + 0.05) < 1e-4, "{}", at(bound + 0.05));
    // consensus reached, a switch keeps every ε at zero
    let late = util::max_of((chains.at(10.0)..chains.t.len()).map(|k| chains.worst(k)));
    assert!(late < 1e-4, "after the switches at 10 s and 11 s: {late}");
}

#[test]
fn with_the_finite_time_law_q_settles_in_finite_time_and_x_follows_at_rate_alpha() {
    // m = 2, α_1 = 1: ε_q = ε̇ + α_1 ε reaches zero by its bound (ε_q(0) = α_1 ε(0): all at rest),
    // after which ε(t) = ε(T) e^{−α_1 (t − T)} exactly
    let h = 0.001;
    let text = chain_spec(2, &format!("(alpha: [1.0], k: [4.0], consensus: {FINITE_TIME})"), "", TREE, h, 12.0);
    let chains = run(&text);
    let bound = settling_bound(&chains, 0, 1.0, 0.5);
    let q_error = |k: usize| {
        util::max_of((0..5).flat_map(|i| {
            let q = (chains.error[k + 1][i] - chains.error[k - 1][i]) / (2.0 * h) + chains.error[k][i];
            [q.x.abs(), q.y.abs(), q.z.abs()]
        }))
    };
    let kb = chains.at((bound / h).ceil() * h + 0.1);
    // ε_q obeys the finite-time law from ε_q(0) = ε(0): (0.1 T)² at 80 % of the bound (measured
    // 0.12010 against 0.12000; bound ±1 %)
    let q_early = q_error(chains.at((0.8 * bound / h).round() * h));
    assert!(q_early > 1e-3);
    assert!((q_early / (0.1 * bound).powi(2) - 1.0).abs() < 0.01, "q at 80 % of the bound: {q_early}");
    assert!(q_error(kb) < 1e-4, "q after the bound: {}", q_error(kb));
    let (k1, k2) = (kb, chains.at((bound / h).ceil() * h + 3.1));
    let (e1, e2) = (chains.worst(k1), chains.worst(k2));
    let rate = (e1 / e2).ln() / (chains.t[k2] - chains.t[k1]);
    assert!((rate - 1.0).abs() < 1e-3, "x approaches at rate {rate}, α_1 = 1");
}

#[test]
fn the_bounded_laws_input_never_exceeds_its_bound_times_the_depth() {
    // m = 1, a reference at rest: u_i = (1/Ξ_i) Σ_j a_ij u_j − ψ(ε_i), |ψ| < U, so
    // |u_i| < U ((I − W)⁻¹ 1)_i, the agent's depth in the tree
    let bound = 0.5;
    let text =
        chain_spec(1, &format!("(alpha: [], consensus: Bounded(gain: 2.0, bound: {bound}))"), "", TREE, 0.001, 30.0);
    let chains = run(&text);
    for (i, depth) in TREE_DEPTHS.iter().enumerate() {
        let peak = chains.peak_input(i);
        assert!(peak <= depth * bound + 1e-12, "a{i}: peak |u| {peak} above {}", depth * bound);
        // every agent starts far out on the same side, so the bound is nearly reached
        assert!(peak > 0.95 * depth * bound, "a{i}: peak |u| {peak}, bound {}", depth * bound);
    }
    // it still converges (exponentially at rate κ = 2 once inside the linear region)
    assert!(chains.worst(chains.t.len() - 1) < 1e-6, "{}", chains.worst(chains.t.len() - 1));
    // the linear law of the same slope asks for far more at t = 0: κ |ε(0)| depth
    let linear = run(&chain_spec(1, "(alpha: [2.0])", "", TREE, 0.001, 2.0));
    assert!(linear.peak_input(0) > 5.0 * bound, "linear peak {}", linear.peak_input(0));
    // a0's is at t = 0: κ |ε_0(0)| = 2 · |(2, 1, 0)|_∞ = 4
    assert!((linear.peak_input(0) - 4.0).abs() < 1e-9, "linear peak {}", linear.peak_input(0));
    // with every agent hearing a0 or the reference, the bound is U itself for a0 and 2U else
    let star = run(&chain_spec(
        1,
        &format!("(alpha: [], consensus: Bounded(gain: 2.0, bound: {bound}))"),
        "",
        STAR,
        0.001,
        5.0,
    ));
    assert!(star.peak_input(0) <= bound + 1e-12);
    assert!((1..5).all(|i| star.peak_input(i) <= 2.0 * bound + 1e-12));
}

/// The amplitude of each agent's steady formation error under δ = a sin ωt with the linear law
/// (40) for m = 2: ṡ = −k s + δ, ε̇_q = −ε_q + ṡ, ε̇ + α ε = ε_q, so
/// |ε| = a ω / (√(ω² + k²) √(1 + ω²) √(α² + ω²)).
fn linear_disturbance_amplitude(a: f64, omega: f64, k: f64, alpha: f64) -> f64 {
    a * omega / ((omega * omega + k * k).sqrt() * (1.0 + omega * omega).sqrt() * (alpha * alpha + omega * omega).sqrt())
}

#[test]
fn the_sign_sliding_law_rejects_a_matched_disturbance_that_the_linear_law_does_not() {
    let disturbance = ", disturbance: Some(Sinusoid(amplitude: [1.0, 0.0, 0.0], angular_rate: 2.0))";
    let h = 0.0005;
    let steady = |chains: &Chains| {
        // the last two periods (π s)
        let from = chains.at(((20.0 - std::f64::consts::PI) / h).round() * h);
        util::max_of((from..chains.t.len()).flat_map(|k| chains.error[k].iter().map(|e| e.x.abs())))
    };
    let linear = run(&chain_spec(2, "(alpha: [1.0], k: [3.0])", disturbance, STAR, h, 20.0));
    let expected = linear_disturbance_amplitude(1.0, 2.0, 3.0, 1.0);
    let got = steady(&linear);
    assert!((got / expected - 1.0).abs() < 0.02, "linear law: steady amplitude {got}, theory {expected}");
    // K = 2 > sup |δ| = 1: σ = s reaches zero in finite time and stays (to the step's chattering)
    let sliding =
        run(&chain_spec(2, "(alpha: [1.0], k: [2.0], sliding: Sign(Discontinuous))", disturbance, STAR, h, 20.0));
    let rejected = steady(&sliding);
    assert!(rejected < 2e-3 && rejected < expected / 50.0, "sliding law: steady error {rejected}");
    // and without a disturbance the two laws agree on the ideal run's convergence
    let ideal = run(&chain_spec(2, "(alpha: [1.0], k: [2.0], sliding: Sign(Discontinuous))", "", STAR, h, 20.0));
    assert!(steady(&ideal) < 1e-3);
}

#[test]
fn the_sign_law_of_a_third_order_chain_uses_the_first_gains_for_its_surface() {
    // m = 3: σ = ṡ + k_1 s, K = k_2; a constant δ, rejected by both (the integrated z absorbs a
    // constant), but a sinusoid only by the sliding law
    let disturbance = ", disturbance: Some(Sinusoid(amplitude: [0.5, 0.0, 0.0], angular_rate: 1.5))";
    let spec = |k: &str, sliding: &str| {
        chain_spec(3, &format!("(alpha: [1.0, 2.0], k: {k}{sliding})"), disturbance, STAR, 0.0005, 25.0)
    };
    let linear = run(&spec("[6.0, 5.0]", ""));
    let sliding = run(&spec("[3.0, 2.0]", ", sliding: Sign(Discontinuous)"));
    let last = |c: &Chains| util::max_of((c.at(20.0)..c.t.len()).map(|k| c.worst(k)));
    assert!(last(&linear) > 5e-3, "linear {}", last(&linear));
    // measured: 2.29e-2 m for the linear law (bound ±10 %), 1.9e-5 m for the sliding law (bound 2x)
    assert!((last(&linear) - 2.29e-2).abs() < 0.1 * 2.29e-2, "linear {}", last(&linear));
    assert!(last(&sliding) < 4e-5, "sliding {}", last(&sliding));
    assert!(last(&sliding) < last(&linear) / 20.0, "sliding {} linear {}", last(&sliding), last(&linear));
}

#[test]
fn bad_variant_parameters_are_refused_with_their_field() {
    let reject = |protocol: &str, m: usize| {
        let loaded = util::parse(&chain_spec(m, protocol, "", STAR, 0.01, 1.0));
        match Model::assemble(&loaded) {
            Ok(_) => panic!("{protocol} should be refused"),
            Err(e) => e.to_string(),
        }
    };
    let e = reject("(alpha: [], consensus: FiniteTime(gain: 1.0, exponent: 1.5))", 1);
    assert!(e.contains("consensus.exponent") && e.contains("between 0 and 1"), "{e}");
    let e = reject("(alpha: [1.0], consensus: Bounded(gain: 1.0, bound: 0.5))", 1);
    assert!(e.contains("alpha") && e.contains("nonlinear consensus law"), "{e}");
    let e = reject("(alpha: [1.0], sliding: Sign(Discontinuous))", 1);
    assert!(e.contains("sliding") && e.contains("order 1"), "{e}");
    let e = reject("(alpha: [1.0, 1.0], k: [-1.0, 2.0], sliding: Sign(Discontinuous))", 3);
    assert!(e.contains("sliding surface must be Hurwitz"), "{e}");
    let e = reject("(alpha: [1.0], k: [0.0], sliding: Sign(Tanh(10.0)))", 2);
    assert!(e.contains("switching gain"), "{e}");
}

/// The paper's quadrotor and AUV templates with a consensus and a sliding law in (44).
fn paper_with(consensus: &str, sliding: &str) -> String {
    let q = "protocol: {\"SlotineLiFormation\": (alpha_1: 2.0, k_1: 3.0, alpha_2: 3.0, k_2: 3.0)}";
    let a = "protocol: {\"SlotineLiFormation\": (alpha_1: 1.0, k_1: 2.0, alpha_2: 1.0, k_2: 2.0)}";
    let with = |p: &str| p.replace(")}", &format!(", consensus: {consensus}, sliding: {sliding})}}"));
    util::paper_variant(&[(q, &with(q)), (a, &with(a))])
}

#[test]
fn every_law_forms_the_paper_formation() {
    // the position loop (44) of every vehicle with each of Remark 4's laws forms the paper's
    // pyramid; the linear law's floor (3.5e-4 m, the cascade's lag on the circle) is the bounded
    // law's too (linear near zero), the sliding law lowers it 5 times and the finite-time law,
    // steep near zero, 45 times (specs/sweeps/consensus_laws.ron; docs/remarks.md)
    for (consensus, sliding, floor, settle) in [
        ("Linear", "Linear", 4e-4, 8.96),
        ("FiniteTime(gain: 1.0, exponent: 0.5)", "Linear", 1e-5, 7.52),
        ("Bounded(gain: 1.0, bound: 3.0)", "Linear", 4e-4, 8.21),
        ("Linear", "Sign(Tanh(5.0))", 1e-4, 8.91),
    ] {
        let trace = util::run_text(&paper_with(consensus, sliding));
        let last = trace.t.len() - 1;
        let err = trace.max_formation_error(last);
        let settled = (0..trace.t.len()).rev().find(|&k| trace.max_formation_error(k) >= 0.01).map(|k| trace.t[k + 1]);
        println!("{consensus} / {sliding}: final formation error {err:.2e} m, below 1 cm after {settled:?} s");
        assert!(err < floor, "{consensus} / {sliding}: final formation error {err}");
        assert!(settled.is_some_and(|t| (t - settle).abs() < 0.02), "{consensus} / {sliding}: settled at {settled:?}");
    }
}

#[test]
fn a_bounded_correction_too_small_for_the_auv_takes_it_to_its_pitch_singularity() {
    // with U = 1 m/s² the neighbours' vertical feed-forward dominates the AUV's (Case 1, thrust
    // on body x) demand, and the attitude resolution asks for a pitch beyond 90°
    let text = paper_with("Bounded(gain: 1.0, bound: 1.0)", "Linear");
    let loaded = util::parse(&text);
    let mut sim = Simulation::new(Model::assemble(&loaded).expect("assembles"), loaded.spec.time.clone());
    let mut trace = util::Trace::default();
    let err = sim.run(&mut [&mut trace], |_| {}).expect_err("stops at the singularity").to_string();
    assert!(err.contains("pitch of `auv5`") && err.contains("singularity"), "{err}");
    // measured: at 0.76 s
    assert!((sim.last_run().t_final - 0.76).abs() < 0.02, "stopped at {}", sim.last_run().t_final);
}

#[test]
fn a_nonlinear_position_law_refuses_the_exact_desired_rate() {
    let text = paper_with("FiniteTime(gain: 1.0, exponent: 0.5)", "Linear")
        .replace("desired_rate: DirtyDerivative(time_constant: 0.01)", "desired_rate: Exact");
    let err = Model::assemble(&util::parse(&text)).err().expect("refused").to_string();
    assert!(err.contains("consensus") && err.contains("DirtyDerivative"), "{err}");
}
