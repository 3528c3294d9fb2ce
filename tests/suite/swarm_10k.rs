//! `specs/swarm_10k.ron` at a tenth of its size: the same two layers with 5 rows of 100 instead
//! of 50, so that the deepest chain (along the first row) is as long, for 6 s.
//!
//! With `feedforward: Commanded` a hop passes a pulse on unchanged, so the depth of the grid, not
//! its size, sets what happens: this grid gives the full swarm's largest formation errors at
//! every sample to two digits (docs/performance.md, target 6). The test checks that the spec as
//! shipped holds, and that each of its two departures from the paper's laws is what holds it:
//! without `feedforward: Commanded` a quadrotor flips within 2 s, and without `hear: Earlier` an
//! AUV's actuation runs away within 2 s.

use cohort::prelude::*;

use crate::util;

/// The spec's text at a tenth of its size, for 6 s, with `edits` (from, to) applied.
fn tenth(edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(util::root().join("specs/swarm_10k.ron")).unwrap();
    let scale = [
        ("first_index: 101, count: 4900,", "first_index: 101, count: 400,"),
        ("count: 5000, template: \"swarm_auv\"", "count: 500, template: \"swarm_auv\""),
        ("per_layer: 5000", "per_layer: 500"),
        ("duration: 10.0", "duration: 6.0"),
    ];
    for (from, to) in scale.iter().chain(edits) {
        assert!(text.contains(from), "the spec holds `{from}`");
        text = text.replace(from, to);
    }
    text
}

/// What the end of a run looks like.
struct Outcome {
    /// Whether the run reached its end (else why it stopped, and when), and the time of its last
    /// sample, s.
    completed: bool,
    stopped: Option<String>,
    t_reached: f64,
    last_sample: f64,
    /// The largest formation error of the quadrotors and of the AUVs at the last sample, m.
    quadrotor_error: f64,
    auv_error: f64,
    /// The largest |pitch| and |roll| of any AUV at any sample, rad.
    auv_pitch: f64,
    auv_roll: f64,
}

fn run(text: &str) -> Outcome {
    let loaded = util::parse(text);
    let network = Model::assemble(&loaded).unwrap_or_else(|e| panic!("the spec assembles: {e}"));
    let mut sim = Simulation::new(network, loaded.spec.time.clone());
    let mut trace = util::Trace::default();
    let stopped = sim.run(&mut [&mut trace], |_| {}).err();
    if let Some(e) = &stopped {
        println!("  stopped: {e}");
    }
    let last = trace.t.len() - 1;
    let (quadrotors, auvs): (Vec<_>, Vec<_>) = trace.agents.iter().partition(|a| a.name.starts_with('q'));
    assert!(!quadrotors.is_empty() && !auvs.is_empty());
    // NaN-propagating maxima: a NaN formation error or angle must not pass for a small one
    let error = |agents: &[&util::AgentTrace]| util::max_of(agents.iter().map(|a| a.formation_error[last]));
    let peak = |k: usize| util::max_of(auvs.iter().flat_map(|a| a.euler.iter().map(move |e| e[k].abs())));
    Outcome {
        completed: stopped.is_none(),
        stopped: stopped.map(|e| e.to_string()),
        t_reached: sim.last_run().t_final,
        last_sample: trace.t[last],
        quadrotor_error: error(&quadrotors),
        auv_error: error(&auvs),
        auv_pitch: peak(1),
        auv_roll: peak(0),
    }
}

#[test]
fn the_swarm_holds_with_commanded_feedforward_on_acyclic_graphs_and_not_without() {
    let shipped = run(&tenth(&[]));
    assert!(shipped.completed && shipped.last_sample == 6.0, "the shipped swarm runs its 6 s");
    // measured: 3.0e-3 m, 1.2e-2 m, 0.84 rad
    assert!(shipped.quadrotor_error < 5e-3, "quadrotors {:.2e} m from their slots", shipped.quadrotor_error);
    assert!(shipped.auv_error < 2e-2, "AUVs {:.2e} m from their slots", shipped.auv_error);
    assert!(shipped.auv_pitch < 1.0, "an AUV pitched to {:.3} rad", shipped.auv_pitch);
    assert!(shipped.auv_roll < 1e-2, "an AUV rolled to {:.3} rad", shipped.auv_roll);

    // the paper's ξ̈_j: the first row's pulse grows hop by hop until a vehicle flips (at 1 s)
    let measured = run(&tenth(&[("feedforward: Commanded", "feedforward: Measured")]));
    assert!(
        !measured.completed && measured.last_sample < 2.0,
        "with the measured feedforward the swarm still ran to {} s",
        measured.last_sample
    );
    // and it stops because a vehicle flips, at 1 s (measured; bound ±0.1 s), not for another reason
    let why = measured.stopped.as_deref().unwrap_or_default();
    assert!(why.contains("pitch") && why.contains("singularity"), "{why}");
    assert!((measured.t_reached - 1.0).abs() < 0.1, "stopped at {} s: {why}", measured.t_reached);

    // cycles: the one-step delays around them let the AUVs' accelerations run away (at 0.68 s)
    let cyclic = run(&tenth(&[(", hear: Earlier", "")]));
    assert!(
        !cyclic.completed && cyclic.last_sample < 2.0,
        "on graphs with cycles the swarm still ran to {} s",
        cyclic.last_sample
    );
    // the AUVs' actuation is what became NaN first, at 0.676 s (measured; bound ±0.05 s)
    let why = cyclic.stopped.as_deref().unwrap_or_default();
    assert!(why.contains("became NaN") && why.contains("`actuation`"), "{why}");
    assert!((cyclic.t_reached - 0.676).abs() < 0.05, "stopped at {} s: {why}", cyclic.t_reached);
}
