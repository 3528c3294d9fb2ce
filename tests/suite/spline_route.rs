//! `specs/waypoints_spline.ron`: issue 27's network (quadrotors, AUVs with thrust along body x and
//! a hull with thrust along body y) on a route of waypoints. An AUV cannot hover: holding its
//! depth against its net weight takes a thrust straight up, a pitch of ±90°, where its
//! roll-pitch-yaw angles are singular. On the route that stops at each knot (`path: Stop`) the
//! AUV a1 reaches that pitch at 1.89 s; on the spline through the knots (`path: Spline`) it never
//! does, and the run lasts until the route slows to rest at its end (after 17 s), where the hull
//! reaches it.

use crate::util;

use cohort::prelude::*;

/// The run's stop: (time, what stopped it), and the largest |pitch| of each vehicle until then.
fn stop_of(text: &str) -> (f64, String, Vec<(String, f64)>) {
    let path = util::root().join("specs/waypoints_spline.ron");
    let loaded = parse_spec(text.to_string(), path).unwrap_or_else(|e| panic!("{e}"));
    let model = Model::assemble(&loaded).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(model, loaded.spec.time.clone());
    let mut trace = util::Trace::default();
    let err = sim.run(&mut [&mut trace], |_| {}).expect_err("the run stops at a pitch singularity");
    let pitch =
        trace.agents.iter().map(|a| (a.name.clone(), util::max_of(a.euler.iter().map(|e| e.y.abs())))).collect();
    (sim.last_run().t_final, err.to_string(), pitch)
}

#[test]
fn the_spline_route_keeps_the_auv_off_the_singularity_where_the_stop_route_does_not() {
    let spline = std::fs::read_to_string(util::root().join("specs/waypoints_spline.ron")).unwrap();
    let stop = spline.replace("path: Spline", "path: Stop");
    assert_ne!(stop, spline);
    let (t_stop, why_stop, _) = stop_of(&stop);
    assert!((t_stop - 1.89).abs() < 0.011, "{t_stop}: {why_stop}");
    assert!(why_stop.contains("pitch of `a1`"), "{why_stop}");
    let (t_spline, why_spline, pitch) = stop_of(&spline);
    // the hull h1 reaches its singularity while the route slows to rest towards its last knot:
    // measured at 17.70 s, and at 17.47 s when `exp` and `asin` were the C library's. This
    // network is sensitive to its last bits there (those two runs part by 1e-11 m at 1 s, 1e-5 m
    // at 8 s and 0.3 m at 16 s), so the time is asserted within the slowing down, not to the
    // step. The AUVs' pitch peaks at 1.499 (a1) and 1.512 rad (a2), below π/2 = 1.571, in both.
    assert!((17.0..18.0).contains(&t_spline), "{t_spline}: {why_spline}");
    assert!(why_spline.contains("pitch of `h1`"), "{why_spline}");
    for (name, measured) in [("a1", 1.499), ("a2", 1.512)] {
        let (_, p) = pitch.iter().find(|(n, _)| n == name).unwrap();
        assert!((p - measured).abs() < 0.005 && *p < std::f64::consts::FRAC_PI_2 - 0.05, "{name}: {p}");
    }
}
