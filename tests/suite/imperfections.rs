//! `specs/paper_section5_real.ron`: the paper's scenario with every imperfection of issue 9 at
//! once (bearings at 30 Hz with 0.5° of noise, a noisy biased gyro at 500 Hz, 20 ms delays,
//! 10 % packet loss, thrust ≤ 1.5 × weight). Each of these alone already breaks the range
//! observers (tests/suite/noise.rs, tests/suite/links.rs); together the formation never forms and the AUV's
//! observers, running on edges outside the graph, diverge until its state is not a number at
//! 10.60 s. The run says so, keeps what it recorded, and its summary counts the losses and the
//! saturation.

use crate::util;

use cohort::prelude::*;

#[test]
fn the_paper_scenario_in_a_real_world_does_not_form_and_says_why() {
    let text = std::fs::read_to_string(util::root().join("specs/paper_section5_real.ron")).unwrap();
    let loaded = util::parse(&text);
    let net = Model::assemble(&loaded).unwrap();
    assert!(net.has_links());
    let mut sim = Simulation::new(net, loaded.spec.time.clone());
    let mut summary = SummaryRecorder::new("real", loaded.spec.report.clone());
    let err = sim.run(&mut [&mut summary], |_| {}).unwrap_err();
    let RunError::NonFinite { t, what, .. } = &err else { panic!("{err}") };
    assert!((10.0..11.0).contains(t), "{err}");
    assert!(what.contains("auv5"), "{err}");
    let s = summary.summary().expect("the summary of what was recorded");
    // the formation is metres off when the run stops
    assert_eq!(s.agents.len(), 5);
    let worst = util::max_of(s.agents.iter().map(|a| a.final_formation_error.expect("a formation error")));
    // (measured: 37.0 m at the last sample, 10.60 s; bound ±10 %)
    assert!(worst > 5.0 && (worst - 37.0).abs() < 0.1 * 37.0, "{worst}");
    // 10 % of the packets are lost (within 6 standard errors √(p(1−p)/n) over 1.4·10^5 packets),
    // and the mean age is d + h p/(1−p) = 20 ms + 1 ms · 0.1/0.9 = 20.11 ms (a loss adds a step)
    let links = s.links.as_ref().expect("links are reported");
    let share = links.lost as f64 / links.sent as f64;
    assert!((share - 0.1).abs() < 0.005, "{share}");
    assert!((links.mean_age - 0.0201).abs() < 5e-4 && links.max_age < 0.03, "{links:?}");
    // every quadrotor hits its thrust limit: uav1 as long as in the ideal world (0.105 s, at the
    // start), the others for longer than there (0.205 to 0.305 s: tests/suite/saturation.rs), again
    // until the end; measured 0.105, 0.735, 0.800 and 0.525 s, bound ±0.02 s (two samples)
    for (q, measured) in [("uav1", 0.105), ("uav2", 0.735), ("uav3", 0.8), ("uav4", 0.525)] {
        let f = s.flags.iter().find(|f| f.agent == q && f.flag == "actuator_saturated").expect("saturated");
        assert!(f.time_raised >= 0.1, "{f:?}");
        assert!((f.time_raised - measured).abs() < 0.02, "{f:?}");
    }
}
