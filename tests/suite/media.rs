//! Media (`world.media`): a current in the water the paper's AUV swims in, a wind in the air its
//! quadrotors fly in. A still medium changes no bit of a run; a current acts on the AUV through
//! its drag D_ν and moves it off its slot; gusts repeat from their seed.

use crate::util;

const WORLD: &str = "world: (gravity: (0.0, 0.0, -9.81))";

/// The paper's scenario in a world with these media.
fn paper_in(media: &str) -> String {
    util::paper_variant(&[(WORLD, &format!("world: (gravity: (0.0, 0.0, -9.81), media: {{{media}}})"))])
}

/// The largest formation error of `agent` over the samples from `from` s on, and at the end.
fn formation_error(trace: &util::Trace, agent: &str, from: f64) -> (f64, f64) {
    let a = trace.agent(agent);
    let k = trace.at(from);
    (util::max_of(a.formation_error[k..].iter().copied()), *a.formation_error.last().unwrap())
}

#[test]
fn still_media_change_no_bit_of_the_paper_run() {
    assert!(util::paper_text().contains(WORLD));
    let (a, b) = (util::run_text(&util::paper_text()), util::run_text(&paper_in(r#""air": (), "water": ()"#)));
    assert_eq!(a.t, b.t);
    for (x, y) in a.agents.iter().zip(&b.agents) {
        assert_eq!(x.position, y.position, "{}", x.name);
        assert_eq!(x.euler, y.euler, "{}", x.name);
    }
    for (x, y) in a.edges.iter().zip(&b.edges) {
        assert_eq!(x.estimate, y.estimate);
    }
}

/// A current of 0.2 m/s along x in the water: the AUV's laws know nothing of it, and the paper's
/// protocol has no integral action, so the drag D_ν (v − Rᵀ w) is a disturbance its position
/// chain leaves a steady error against; the quadrotors in still air form as before.
#[test]
fn a_current_moves_the_auv_off_its_slot_and_leaves_the_quadrotors_alone() {
    let still = util::run_text(&util::paper_text());
    let current = util::run_text(&paper_in(r#""air": (), "water": (mean: (0.2, 0.0, 0.0))"#));
    current.assert_complete(20.0);
    for name in ["uav1", "uav2", "uav3", "uav4", "auv5"] {
        let (a, b) = (formation_error(&still, name, 10.0), formation_error(&current, name, 10.0));
        println!("{name}: still max {:.6} end {:.6}; current max {:.6} end {:.6}", a.0, a.1, b.0, b.1);
    }
    // measured: the AUV ends 0.05 mm off its slot in still water and 2.84 mm off in the current
    // (the largest error after 10 s: 4.08 mm, at a switch, and 6.55 mm); bounds ±10 %
    let (worst, end) = formation_error(&current, "auv5", 10.0);
    let (still_worst, still_end) = formation_error(&still, "auv5", 10.0);
    assert!(still_end < 1e-4 && (still_worst - 4.08e-3).abs() < 4e-4, "{still_end} {still_worst}");
    assert!((end - 2.84e-3).abs() < 2.8e-4 && (worst - 6.55e-3).abs() < 6.5e-4, "{end} {worst}");
    // the quadrotors receive nothing from the AUV: their runs are the same to the bit
    for name in ["uav1", "uav2", "uav3", "uav4"] {
        assert_eq!(still.agent(name).position, current.agent(name).position, "{name}");
    }
}

/// Gusts in the water: one seed, one run, to the bit; another seed, another run.
#[test]
fn gusts_repeat_from_their_seed() {
    let gusty = |seed: u64| {
        let media = format!(
            r#""air": (), "water": (mean: (0.1, 0.0, 0.0), gusts: (intensity: 0.1, length_scale: 5.0, seed: {seed}))"#
        );
        let text = paper_in(&media).replace("duration: 20.0", "duration: 6.0");
        util::run_text(&text)
    };
    let (a, b, c) = (gusty(3), gusty(3), gusty(4));
    let auv = |t: &util::Trace| t.agent("auv5").position.clone();
    assert_eq!(auv(&a), auv(&b));
    let apart = auv(&a).iter().zip(auv(&c)).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max);
    println!("seeds 3 and 4: the AUV's paths {apart:.6} m apart at most");
    assert!(apart > 1e-3, "{apart}");
    // the quadrotors, in still air, do not feel the water's gusts
    assert_eq!(a.agent("uav1").position, c.agent("uav1").position);
}
