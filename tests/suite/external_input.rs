//! External inputs (issue 26's stepping): an agent-bus signal another program sets while the
//! run is stopped, held by the engine between settings (`External`, `Simulation::set_input`),
//! and the formation law with an offset added to its command (`CommandOffset`).

use crate::util;

use cohort::prelude::*;
use cohort::simulate::InputError;

/// Agent `a`: ẋ = u with u an external input (0.5 at t = 0); agent `b` follows it by the toy
/// consensus law. Steps of 10 ms.
fn pushed_integrator() -> LoadedSpec {
    util::parse(
        r#"(time: (step: 0.01, duration: 10.0, sample_period: 0.01), world: (gravity: (0.0, 0.0, 0.0)),
            agents: [
              (name: "a", plant: {"ToyIntegrator": (x0: 1.0)}, sensors: [{"External": (signal: "u", initial: [0.5])}]),
              (name: "b", plant: {"ToyIntegrator": (x0: 0.0)}, sensors: [{"ToyPosition": ()}],
               protocol: {"ToyConsensus": (damping: 0.0, feedforward: 1.0)}),
            ],
            topology: (schedule: {"Fixed": (graph: (name: "G", receives: {"b": ["a"]}))}))"#,
    )
}

fn simulation(loaded: &LoadedSpec) -> Simulation {
    let model = Model::assemble(loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    Simulation::new(model, loaded.spec.time.clone())
}

/// x_a is piecewise linear in the inputs set: x_a(t) = 1 + ∫ u, exact under RK4 (ẋ = u is
/// constant between settings), and the input is on the bus from the moment it is set.
#[test]
fn a_held_input_integrates_exactly() {
    let loaded = pushed_integrator();
    let mut sim = simulation(&loaded);
    let u_at = sim.view().layouts().agent.find("u").unwrap().offset;
    assert_eq!(sim.view().agent_bus(0)[u_at], 0.5, "the initial value is held from t = 0");
    sim.advance(1.0).unwrap();
    assert!((sim.state()[0] - 1.5).abs() < 1e-12, "{}", sim.state()[0]);
    sim.set_input("a", "u", &[2.0]).unwrap();
    assert_eq!(sim.view().agent_bus(0)[u_at], 2.0);
    sim.advance(3.0).unwrap();
    assert!((sim.state()[0] - 5.5).abs() < 1e-12, "{}", sim.state()[0]);
    sim.set_input("a", "u", &[-1.0]).unwrap();
    sim.advance(4.0).unwrap();
    assert!((sim.state()[0] - 4.5).abs() < 1e-12, "{}", sim.state()[0]);
    // a reset returns the input to its initial value
    sim.reset(None);
    assert_eq!(sim.view().agent_bus(0)[u_at], 0.5);
    sim.advance(1.0).unwrap();
    assert!((sim.state()[0] - 1.5).abs() < 1e-12, "{}", sim.state()[0]);
}

/// Stepping in chunks, a snapshot and its restore give the bits of one schedule of settings.
#[test]
fn inputs_are_part_of_the_run_state() {
    let loaded = pushed_integrator();
    let mut one = simulation(&loaded);
    one.advance(2.0).unwrap();
    one.set_input("a", "u", &[-0.75]).unwrap();
    one.advance(6.0).unwrap();

    let mut chunked = simulation(&loaded);
    for until in [0.5, 1.25, 2.0] {
        chunked.advance(until).unwrap();
    }
    chunked.set_input("a", "u", &[-0.75]).unwrap();
    let snapshot = chunked.snapshot();
    chunked.set_input("a", "u", &[9.0]).unwrap();
    chunked.advance(4.0).unwrap();
    chunked.restore(snapshot).unwrap();
    for until in [3.0, 6.0] {
        chunked.advance(until).unwrap();
    }
    assert_eq!(one.t(), chunked.t());
    assert_eq!(one.state(), chunked.state(), "the same bits");
    // b follows a with u_b = (x_a − x_b) + ẋ_a, so e = x_a − x_b obeys ė = −e whatever a's
    // input does: e(6) = e(0) e^(−6), e(0) = 1
    let (xa, xb) = (one.state()[0], one.state()[1]);
    assert!((xa - (1.0 + 0.5 * 2.0 - 0.75 * 4.0)).abs() < 1e-12, "{xa}");
    assert!(((xa - xb) - (-6.0f64).exp()).abs() < 1e-9, "x_a − x_b = {}", xa - xb);
}

/// Bad settings are typed errors that say what would be valid, and change nothing.
#[test]
fn a_bad_setting_says_what_is_valid() {
    let loaded = pushed_integrator();
    let mut sim = simulation(&loaded);
    let before = sim.snapshot();
    let e = sim.set_input("c", "u", &[1.0]).unwrap_err();
    assert_eq!(e.to_string(), "no agent is named `c`; the agents are `a`, `b`");
    let e = sim.set_input("b", "u", &[1.0]).unwrap_err();
    assert_eq!(e.to_string(), "agent `b` has no external input `u`; it has none (an `External` sensor declares one)");
    let e = sim.set_input("a", "v", &[1.0]).unwrap_err();
    assert_eq!(e.to_string(), "agent `a` has no external input `v`; it has `u`");
    let e = sim.set_input("a", "u", &[1.0, 2.0]).unwrap_err();
    assert!(matches!(e, InputError::WrongLength { expected: 1, got: 2, .. }), "{e}");
    let e = sim.set_input("a", "u", &[f64::NAN]).unwrap_err();
    assert!(matches!(e, InputError::NonFinite { .. }), "{e}");
    assert_eq!(sim.state(), before.x());
    let u_at = sim.view().layouts().agent.find("u").unwrap().offset;
    assert_eq!(sim.view().agent_bus(0)[u_at], 0.5);
}

/// An external input inside `Noisy` would get noise added to it at every sample: refused, with
/// the place and the remedy.
#[test]
fn an_external_input_inside_a_wrapper_is_refused() {
    let text = r#"(time: (step: 0.01, duration: 1.0, sample_period: 0.01), world: (gravity: (0.0, 0.0, 0.0)),
        agents: [(name: "a", plant: {"ToyIntegrator": (x0: 1.0)},
                  sensors: [{"Noisy": (sensor: {"External": (signal: "u", initial: [0.5])}, rate: 10.0)}])],
        topology: (schedule: {"Fixed": (graph: (name: "G", receives: {}))}))"#;
    let loaded = util::parse(text);
    let e = Model::assemble(&loaded).err().expect("refused").to_string();
    assert!(e.contains("agents `a`.sensors (Noisy): sensor (External): signal `u`"), "{e}");
    assert!(e.contains("cannot be built inside another part") && e.contains("(line 3, column 19)"), "{e}");
    assert!(e.contains("list it in `sensors` on its own"), "{e}");
}

/// With a zero offset the paper's run is unchanged to the bit; an offset set at t = 0 moves the
/// command the inner loop receives by exactly δ; and the law's integrated reference z_1 takes a
/// constant δ up, so the formation still forms (as the paper's run: within 1 cm at 20 s).
#[test]
fn command_offset_adds_exactly_the_offset_and_the_law_absorbs_a_constant_one() {
    let paper = util::parse(&util::paper_text());
    let mut plain = simulation(&paper);
    let offsets = util::parse(&util::paper_with_command_offsets());
    let mut zero = simulation(&offsets);
    plain.advance(2.0).unwrap();
    zero.advance(2.0).unwrap();
    let (plain_x, zero_x) = (plain.state(), zero.state());
    assert_eq!(plain_x.len(), zero_x.len());
    assert!(plain_x.iter().zip(zero_x).all(|(a, b)| a == b), "a zero offset changes no bit");

    let mut pushed = simulation(&offsets);
    let nu_at = pushed.view().layouts().agent.find("virtual_acceleration").unwrap().offset;
    let uav2 = pushed.model().agent_names().iter().position(|n| n == "uav2").unwrap();
    let nu = |sim: &Simulation| {
        let bus = sim.view().agent_bus(uav2);
        [bus[nu_at], bus[nu_at + 1], bus[nu_at + 2]]
    };
    let before = nu(&pushed);
    let delta = [0.5, -0.25, 0.0];
    pushed.set_input("uav2", "command_offset", &delta).unwrap();
    let after = nu(&pushed);
    for k in 0..3 {
        assert!(
            (after[k] - before[k] - delta[k]).abs() < 1e-15,
            "ν moved by {} for δ = {}",
            after[k] - before[k],
            delta[k]
        );
    }
    let mut trace = util::Trace::default();
    pushed.run(&mut [&mut trace], |_| {}).expect("the run completes");
    trace.assert_complete(20.0);
    let end = trace.at(20.0);
    let error = trace.agent("uav2").formation_error[end];
    assert!(error < 0.01, "uav2 is {error} m off at 20 s");
}
