//! Theorem 1: the generalized Slotine–Li law (40)–(41) on m-th order integrator chains.

use crate::util;

use cohort::prelude::*;

/// The agents a0..a5 (a0 follows the reference), three directed trees rooted at a0 that switch
/// every 2 s, chains of order m in R^3 at the formation offsets p_i = (i, 0, 0).
fn chain_spec(m: usize, alpha: &[f64], k: &[f64], reference: &str, extra_topology: &str, graphs: &str) -> String {
    let agents: Vec<String> = (0..6)
        .map(|i| {
            let link = if i == 0 { ", reference: (name: \"r\")" } else { "" };
            format!(
                "(name: \"a{i}\", template: \"chain\", initial: (position: ({:?}, {:?}, {:?}), velocity: (0.5, -0.5, 0.0)){link})",
                2.0 * i as f64 - 3.0,
                (i % 3) as f64 + 1.0,
                0.5 * (i as f64)
            )
        })
        .collect();
    let offsets: Vec<String> = (0..6).map(|i| format!("\"a{i}\": ({:?}, 0.0, 0.0)", i as f64)).collect();
    format!(
        r#"(
    time: (step: 0.005, duration: 25.0, sample_period: 0.05),
    world: (gravity: (0.0, 0.0, 0.0)),
    templates: {{"chain": (
        plant: {{"IntegratorChain": (order: {m}, dim: 3)}},
        protocol: {{"GeneralizedSlotineLi": (alpha: {alpha:?}, k: {k:?})}},
    )}},
    references: {{"r": {reference}}},
    agents: [{}],
    formation: {{"Offsets": (offsets: {{{}}})}},
    topology: ({extra_topology} schedule: {graphs}),
)"#,
        agents.join(",\n"),
        offsets.join(", ")
    )
}

/// Three directed spanning trees rooted at a0, switching every 2 s.
const SWITCHING: &str = r#"{"Periodic": (period: 2.0, graphs: [
    (name: "T1", receives: {"a1": ["a0"], "a2": ["a1"], "a3": ["a2"], "a4": ["a3"], "a5": ["a4"]}),
    (name: "T2", receives: {"a1": ["a0"], "a2": ["a0"], "a3": ["a1"], "a4": ["a1", "a2"], "a5": ["a2"]}),
    (name: "T3", receives: {"a1": ["a2"], "a2": ["a0"], "a3": ["a0"], "a4": ["a3"], "a5": [("a3", 2.0), "a0"]}),
])}"#;

const CIRCLE: &str = r#"{"Circle": (center: (0.0, 0.0, 1.0), radius: 2.0, angular_rate: 0.5)}"#;

/// The largest tracking error at t = 0 of [`chain_spec`] behind [`CIRCLE`]: a0's, x_0(0) − x_r(0) =
/// (−3, 1, 0) − (2, 0, 1) m (the followers start within 2.3 m of their slots on T1).
const INITIAL: f64 = 5.196152422706632; // √27

/// The largest tracking error max_i |x_i − x_r − p_i| at each sample.
fn tracking_errors(trace: &util::Trace) -> Vec<f64> {
    (0..trace.t.len()).map(|k| trace.max_formation_error(k)).collect()
}

/// The least-squares slope of ln e(t) over [t0, t1], and its R².
fn fitted_rate(trace: &util::Trace, e: &[f64], t0: f64, t1: f64) -> (f64, f64) {
    let pts: Vec<(f64, f64)> =
        trace.t.iter().zip(e).filter(|(t, _)| **t >= t0 && **t <= t1).map(|(t, e)| (*t, e.ln())).collect();
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let syy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    let slope = sxy / sxx;
    (-slope, sxy * sxy / (sxx * syy))
}

/// The gains of (λ + 2)^{m−1} for α and (λ + 3)^{m−1} for k: the α and k dynamics are faster
/// than the consensus of q, whose modes decay as e^{−t} (Lemma 1 on q with gain 1).
fn gains(m: usize) -> (Vec<f64>, Vec<f64>) {
    // the coefficients of (λ + r)^d, lowest power first, without the leading 1
    let poly = |r: f64, d: usize| -> Vec<f64> {
        let mut c = vec![1.0];
        for _ in 0..d {
            let mut next = vec![0.0; c.len() + 1];
            for (i, ci) in c.iter().enumerate() {
                next[i] += r * ci;
                next[i + 1] += ci;
            }
            c = next;
        }
        c.pop();
        c
    };
    (poly(2.0, m - 1), poly(3.0, m - 1))
}

#[test]
fn consensus_tracking_is_exponential_under_switching_for_orders_2_3_4() {
    for m in [2, 3, 4] {
        let (alpha, k) = gains(m);
        let trace = util::run_text(&chain_spec(m, &alpha, &k, CIRCLE, "", SWITCHING));
        let e = tracking_errors(&trace);
        assert!((e[0] - INITIAL).abs() < 1e-12, "m = {m}: initial error {}", e[0]);
        let end = *e.last().unwrap();
        assert!(end < 1e-4 * e[0], "m = {m}: error {end} at 25 s from {}", e[0]);
        // the slowest mode is the first-order consensus (43) of q, whose errors decay as e^{−t}
        // (Lemma 1 with gain 1) whatever the switching; the α and k modes (e^{−2t}, e^{−3t})
        // are gone by t = 10 s
        let (rate, r2) = fitted_rate(&trace, &e, 10.0, 25.0);
        eprintln!("m = {m}: fitted rate {rate:.3}, R² = {r2:.4}, final error {end:.2e}");
        assert!((rate - 1.0).abs() < 0.05, "m = {m}: fitted rate {rate}");
        assert!(r2 > 0.98, "m = {m}: ln e(t) is a straight line (R² = {r2})");
    }
}

#[test]
fn order_one_is_lemma_1_with_its_exact_solution() {
    // one follower behind a constant reference: ẋ = −α (x − x_r − p), so x − x_r − p = e^{−α t} (x(0) − x_r − p)
    let spec = chain_spec(1, &[0.7], &[], r#"{"Constant": (position: (1.0, 2.0, 3.0))}"#, "", SWITCHING);
    let trace = util::run_text(&spec);
    let a0 = trace.agent("a0");
    let x0 = nalgebra::Vector3::new(-3.0, 1.0, 0.0);
    let target = nalgebra::Vector3::new(1.0, 2.0, 3.0);
    for (k, t) in trace.t.iter().enumerate() {
        let exact = target + (x0 - target) * (-0.7 * t).exp();
        assert!((a0.position[k] - exact).norm() < 1e-9, "at {t}: {} vs {exact}", a0.position[k]);
    }
}

#[test]
fn order_six_converges_too() {
    let (alpha, k) = gains(6);
    let trace = util::run_text(&chain_spec(6, &alpha, &k, CIRCLE, "", SWITCHING));
    let e = tracking_errors(&trace);
    assert!((e[0] - INITIAL).abs() < 1e-12, "initial error {}", e[0]);
    assert!(*e.last().unwrap() < 1e-3 * e[0], "{}", e.last().unwrap());
}

#[test]
fn with_a_fixed_graph_and_alpha_zero_the_law_is_slotine_li_35() {
    // (37) with α = 0 integrates ż = (1/Ξ) Σ a [ẍ_j − (ẋ_i − ẋ_j)], the derivative of (35)'s
    // z = (1/Ξ) Σ a [ẋ_j − (x_i − x_j)]. Started where both z agree (ẋ_i(0) = z_35,i(0)), the
    // closed loops coincide. Chain a0 ← r, a1 ← a0, a2 ← a1 behind a constant reference.
    let (k1, dt): (f64, f64) = (2.0, 0.005);
    let x_init = [-3.0, -1.0, 1.0];
    let r = 1.0;
    // ẋ_i(0) = ẋ_j(0) − (x_i(0) − x_j(0)), reference at rest at x = 1
    let mut v_init = [0.0; 3];
    v_init[0] = -(x_init[0] - r);
    v_init[1] = v_init[0] - (x_init[1] - x_init[0]);
    v_init[2] = v_init[1] - (x_init[2] - x_init[1]);
    let agents: Vec<String> = (0..3)
        .map(|i| {
            let link = if i == 0 { ", reference: (name: \"r\")" } else { "" };
            format!("(name: \"a{i}\", template: \"chain\", initial: (state: [{:?}, {:?}]){link})", x_init[i], v_init[i])
        })
        .collect();
    let spec = format!(
        r#"(time: (step: {dt:?}, duration: 8.0, sample_period: 0.1), world: (gravity: (0.0, 0.0, 0.0)),
        templates: {{"chain": (plant: {{"IntegratorChain": (order: 2, dim: 1)}},
            protocol: {{"GeneralizedSlotineLi": (alpha: [0.0], k: [{k1:?}], unchecked_gains: true)}})}},
        references: {{"r": {{"Constant": (position: ({r:?}, 0.0, 0.0))}}}},
        agents: [{}],
        topology: (schedule: {{"Fixed": (graph: (name: "chain", receives: {{"a1": ["a0"], "a2": ["a1"]}}))}}))"#,
        agents.join(", ")
    );
    let trace = util::run_text(&spec);

    // (35) by hand: z_i algebraic, u_i = ż_i − k (ẋ_i − z_i), evaluated leader first.
    let f = |s: &[f64; 6]| -> [f64; 6] {
        let (x, v) = ([s[0], s[1], s[2]], [s[3], s[4], s[5]]);
        let (mut u, mut d) = ([0.0; 3], [0.0; 6]);
        for i in 0..3 {
            let (xj, vj, aj) = if i == 0 { (r, 0.0, 0.0) } else { (x[i - 1], v[i - 1], u[i - 1]) };
            let z = vj - (x[i] - xj);
            let z_dot = aj - (v[i] - vj);
            u[i] = z_dot - k1 * (v[i] - z);
            d[i] = v[i];
            d[3 + i] = u[i];
        }
        d
    };
    let mut s = [x_init[0], x_init[1], x_init[2], v_init[0], v_init[1], v_init[2]];
    let steps = (8.0 / dt).round() as usize;
    let add = |s: &[f64; 6], k: &[f64; 6], h: f64| -> [f64; 6] { std::array::from_fn(|i| s[i] + h * k[i]) };
    for _ in 0..steps {
        let k1_ = f(&s);
        let k2_ = f(&add(&s, &k1_, 0.5 * dt));
        let k3_ = f(&add(&s, &k2_, 0.5 * dt));
        let k4_ = f(&add(&s, &k3_, dt));
        s = std::array::from_fn(|i| s[i] + dt / 6.0 * (k1_[i] + 2.0 * (k2_[i] + k3_[i]) + k4_[i]));
    }
    let end = trace.t.len() - 1;
    assert_eq!(trace.agents.len(), 3);
    for (i, (agent, exact)) in trace.agents.iter().zip(s).enumerate() {
        let x = agent.position[end].x;
        assert!((x - exact).abs() < 1e-9, "a{i}: {x} vs {exact}");
    }
    assert!((s[2] - r).abs() < 0.05, "and it does converge");
}

fn reject(spec: &str) -> String {
    match Model::assemble(&util::parse(spec)) {
        Ok(_) => panic!("the spec should be rejected"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn gains_that_are_not_hurwitz_are_rejected() {
    let e = reject(&chain_spec(3, &[1.0, -1.0], &[9.0, 6.0], CIRCLE, "", SWITCHING));
    assert!(e.contains("`alpha`") && e.contains("Hurwitz"), "{e}");
    let e = reject(&chain_spec(3, &[4.0, 4.0], &[6.0, 1.0, 1.0], CIRCLE, "", SWITCHING));
    assert!(e.contains("`k`") && e.contains("needs m − 1 = 2"), "{e}");
    // λ³ + λ² + λ + 6 has roots with Re λ > 0 though every coefficient is positive
    let e = reject(&chain_spec(4, &[6.0, 1.0, 1.0], &[27.0, 27.0, 9.0], CIRCLE, "", SWITCHING));
    assert!(e.contains("not Hurwitz"), "{e}");
}

#[test]
fn an_interval_without_a_spanning_tree_is_rejected_or_reported() {
    // T2 loses the edge into a5: Assumption 1 fails on [2, 4), [8, 10), ...
    let broken = SWITCHING.replace(r#""a5": ["a2"]"#, r#""a5": []"#);
    let (alpha, k) = gains(2);
    let e = reject(&chain_spec(2, &alpha, &k, CIRCLE, "", &broken));
    assert!(e.contains("graph `T2`") && e.contains("`a5`") && e.contains("Assumption 1"), "{e}");

    let loaded = util::parse(&chain_spec(2, &alpha, &k, CIRCLE, "allow_unreachable: true,", &broken));
    let net = Model::assemble(&loaded).unwrap();
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    let mut summary = SummaryRecorder::new("unreachable", loaded.spec.report.clone());
    sim.run(&mut [&mut summary], |_| {}).unwrap();
    let s = summary.into_summary().unwrap();
    let from: Vec<f64> = s.unreachable.iter().map(|u| u.from).collect();
    assert_eq!(from, vec![2.0, 8.0, 14.0, 20.0]);
    assert!(s.unreachable.iter().all(|u| u.graph == "T2" && u.agents == ["a5"]));
}

/// `specs/integrator_chains.ron`: six third-order chains behind a helix, scripted switching
/// among three trees; after the faster α and k modes are gone the error decays as e^{−t}.
#[test]
fn the_shipped_chain_spec_converges_at_the_rate_of_the_q_consensus() {
    let loaded = load_spec(util::root().join("specs/integrator_chains.ron")).unwrap_or_else(|e| panic!("{e}"));
    let trace = util::run(&loaded);
    let e = tracking_errors(&trace);
    // c0 starts at (−2, 1, 0) m, the helix at (3, 0, 2) m
    assert!((e[0] - 30f64.sqrt()).abs() < 1e-12, "initial error {}", e[0]);
    assert!(*e.last().unwrap() < 1e-6 * e[0], "{} from {}", e.last().unwrap(), e[0]);
    let (rate, r2) = fitted_rate(&trace, &e, 9.5, 16.0);
    assert!((rate - 1.0).abs() < 0.1 && r2 > 0.98, "fitted rate {rate}, R² = {r2}");
}
