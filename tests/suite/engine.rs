//! The engine's promises, on toy plugins with known solutions: RK4's order through the network,
//! the evaluation order and the one-step delay on cycles, switching times never stepped over,
//! agent observers, and wiring checked when a network is assembled.

use crate::util;

use cohort::prelude::*;
use util::toys::{self, PROBE};

fn graph(edges: &[(&str, &str, f64)]) -> String {
    let mut by: std::collections::BTreeMap<&str, Vec<String>> = Default::default();
    for (to, from, w) in edges {
        by.entry(to).or_default().push(format!("(\"{from}\", {w:?})"));
    }
    let body: Vec<String> = by.iter().map(|(to, v)| format!("\"{to}\": [{}]", v.join(", "))).collect();
    format!("(name: \"G\", receives: {{{}}})", body.join(", "))
}

fn fixed(edges: &[(&str, &str, f64)]) -> String {
    format!("{{\"Fixed\": (graph: {})}}", graph(edges))
}

/// Runs a toy spec and returns the final x of every agent.
fn final_x(text: &str) -> Vec<f64> {
    let loaded = util::parse(text);
    let net = Model::assemble(&loaded).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    sim.run(&mut [], |_| {}).unwrap();
    (0..sim.view().agent_count()).map(|i| sim.view().body(i).position.x).collect()
}

#[test]
fn the_engine_is_fourth_order_through_a_fresh_edge() {
    // a0: ẋ0 = −x0/2; a1 receives from a0: ẋ1 = (x0 − x1) + 0.8 ẋ0. With x0(0) = 1, x1(0) = 0:
    // x1(t) = 1.2 (e^{−t/2} − e^{−t}). The feed-forward of ẋ0 (input-derived) is current only if
    // a0 is evaluated before a1 at every stage.
    let exact = 1.2 * ((-2.0f64).exp() - (-4.0f64).exp());
    let error = |dt: f64| {
        let spec =
            toys::toy_spec(dt, 4.0, &[("a0", 1.0, 0.5, 0.0), ("a1", 0.0, 0.0, 0.8)], &fixed(&[("a1", "a0", 1.0)]), "");
        (final_x(&spec)[1] - exact).abs()
    };
    let (coarse, fine) = (error(0.2), error(0.1));
    let order = (coarse / fine).log2();
    assert!((order - 4.0).abs() < 0.3, "observed order {order} ({coarse:e}, {fine:e})");
    // and the errors are RK4's, not a run gone wrong whose errors happen to halve: measured
    // 1.09e-6 and 6.2e-8; bound 1.5x
    assert!(coarse < 1.5 * 1.09e-6 && fine < 1.5 * 6.2e-8, "errors {coarse:e} at 0.2 s, {fine:e} at 0.1 s");
}

#[test]
fn an_edge_that_closes_a_cycle_delivers_the_message_of_the_previous_step() {
    // a0 ⇄ a1 with u_i = (x_j − x_i) + ½ u_j: an algebraic loop. The engine evaluates a0 first;
    // a1 sees a0's current u, a0 sees the u that a1 published at the first stage of the previous
    // step. Reproduce exactly that scheme by hand.
    let dt = 0.01;
    let spec = toys::toy_spec(
        dt,
        1.0,
        &[("a0", 1.0, 0.0, 0.5), ("a1", 0.0, 0.0, 0.5)],
        &fixed(&[("a0", "a1", 1.0), ("a1", "a0", 1.0)]),
        "",
    );
    let loaded = util::parse(&spec);
    let net = Model::assemble(&loaded).unwrap();
    let topo = &net.topologies()[0];
    assert!(topo.has_cycle());
    assert_eq!(topo.order(), &[0, 1]);
    let engine = final_x(&spec);

    let f = |x: [f64; 2], held_u1: f64| {
        let u0 = (x[1] - x[0]) + 0.5 * held_u1;
        let u1 = (x[0] - x[1]) + 0.5 * u0;
        ([u0, u1], u1)
    };
    // the initialisation pass at t = 0 sees no message on the delayed edge yet
    let mut x = [1.0, 0.0];
    let mut held = f(x, 0.0).1;
    for _ in 0..100 {
        let (k1, u1_first_stage) = f(x, held);
        let (k2, _) = f([x[0] + 0.5 * dt * k1[0], x[1] + 0.5 * dt * k1[1]], held);
        let (k3, _) = f([x[0] + 0.5 * dt * k2[0], x[1] + 0.5 * dt * k2[1]], held);
        let (k4, _) = f([x[0] + dt * k3[0], x[1] + dt * k3[1]], held);
        for i in 0..2 {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        held = u1_first_stage;
    }
    assert!((engine[0] - x[0]).abs() < 1e-12 && (engine[1] - x[1]).abs() < 1e-12, "{engine:?} vs {x:?}");

    // the delay is one step: as dt → 0 the run tends to the loop's exact solution,
    // x1 − x0 = −e^{−4t/3} (u0 = ⅔ (x1 − x0)), with an error proportional to dt
    let gap = |dt: f64| {
        let s = toys::toy_spec(
            dt,
            1.0,
            &[("a0", 1.0, 0.0, 0.5), ("a1", 0.0, 0.0, 0.5)],
            &fixed(&[("a0", "a1", 1.0), ("a1", "a0", 1.0)]),
            "",
        );
        let x = final_x(&s);
        ((x[1] - x[0]) + (-4.0f64 / 3.0).exp()).abs()
    };
    let ratio = gap(0.02) / gap(0.01);
    assert!((ratio - 2.0).abs() < 0.2, "first order in dt: ratio {ratio}");
}

#[test]
fn no_step_straddles_a_switching_time() {
    // switches every 0.37 s with a 0.1 s step: steps must be shortened to land on each switch,
    // and every evaluation inside [s_k, s_{k+1}] sees that interval's graph.
    let period = 0.37;
    let schedule = format!(
        "{{\"Periodic\": (period: {period}, graphs: [{}, {}])}}",
        graph(&[("a1", "a0", 1.0)]),
        graph(&[("a1", "a0", 2.0)])
    );
    let spec = toys::toy_spec(0.1, 2.0, &[("a0", 1.0, 0.0, 0.0), ("a1", 0.0, 0.0, 0.0)], &schedule, "");
    PROBE.with(|p| p.borrow_mut().clear());
    final_x(&spec);
    let records: Vec<(f64, f64)> = PROBE.with(|p| p.borrow().iter().copied().filter(|(_, w)| *w > 0.0).collect());
    let switches: Vec<f64> = (1..6).map(|k| k as f64 * period).collect();
    for (t, w) in &records {
        let at_switch = switches.iter().any(|s| (s - t).abs() < 1e-9);
        let k = (t / period + 1e-9).floor() as usize;
        let expected = if k.is_multiple_of(2) { 1.0 } else { 2.0 };
        assert!(at_switch || *w == expected, "at t = {t} the protocol saw weight {w}, expected {expected}");
    }
    for s in &switches {
        let seen: Vec<f64> = records.iter().filter(|(t, _)| (t - s).abs() < 1e-9).map(|r| r.1).collect();
        assert!(seen.contains(&1.0) && seen.contains(&2.0), "the step ends on {s} and the next starts there: {seen:?}");
    }
}

#[test]
fn an_agent_observer_integrates_its_own_state() {
    // x = 2 at rest, ż = (x − z)/0.5, z(0) = 0: z(t) = 2 (1 − e^{−2t})
    let spec = toys::toy_spec(
        0.01,
        1.0,
        &[("a0", 2.0, 0.0, 0.0)],
        &fixed(&[]),
        ", agent_observer: {\"ToyLowPass\": (time_constant: 0.5)}",
    );
    let loaded = util::parse(&spec);
    let net = Model::assemble(&loaded).unwrap();
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    sim.run(&mut [], |_| {}).unwrap();
    let entry = sim.view().layouts().agent.find("x_filtered").unwrap().clone();
    // the last evaluation was at t = 1
    let z = sim.view().agent_bus(0)[entry.offset];
    assert!((z - 2.0 * (1.0 - (-2.0f64).exp())).abs() < 1e-9, "{z}");
}

fn assemble_error(text: &str) -> String {
    match Model::assemble(&util::parse(text)) {
        Ok(_) => panic!("the spec should be rejected"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_signal_that_nothing_writes_is_rejected_with_its_name() {
    let spec = toys::toy_spec(0.1, 1.0, &[("a0", 1.0, 0.0, 0.0)], &fixed(&[]), "")
        .replace("sensors: [{\"ToyPosition\": ()}], ", "");
    let err = assemble_error(&spec);
    assert!(
        err.contains("agents `a0`.protocol") && err.contains("`x`") && err.contains("no part of the agent writes it"),
        "{err}"
    );
}

#[test]
fn a_message_signal_a_neighbour_does_not_publish_is_rejected() {
    let spec =
        toys::toy_spec(0.1, 1.0, &[("a0", 1.0, 0.0, 0.0), ("a1", 0.0, 0.0, 0.0)], &fixed(&[("a1", "a0", 1.0)]), "")
            .replacen("(x0: 1.0)", "(x0: 1.0, quiet: true)", 1);
    let err = assemble_error(&spec);
    assert!(err.contains("`x_dot`") && err.contains("`a0` does not publish it") && err.contains("`x`"), "{err}");
}

#[test]
fn two_writers_of_one_signal_are_rejected() {
    let spec = toys::toy_spec(0.1, 1.0, &[("a0", 1.0, 0.0, 0.0)], &fixed(&[]), "")
        .replace("[{\"ToyPosition\": ()}]", "[{\"ToyPosition\": ()}, {\"ToyPosition\": ()}]");
    let err = assemble_error(&spec);
    assert!(err.contains("`x`") && err.contains("written by 2 parts"), "{err}");
}
