//! A spec writer's path (issue 27): what `cohort check` says before a run, and errors that
//! point at the field. The network is the one a new user wrote from the guides: three
//! quadrotors, two AUVs (thrust on body x) and a hull with thrust on body y, following
//! stop-at-each-knot `Waypoints` in a two-layer `Grid`, under `RangeLimited` graphs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use super::util;

/// The user's spec (`specs/waypoints_spline.ron` on the route that stops at each knot, as the user
/// wrote it); `schedule`, the hull's plant tail and its sensor's `rate` replaceable.
fn hetero6(schedule: &str, hull_plant_tail: &str, rate: &str) -> String {
    util::user_team_variant(&[
        ("path: Spline", "path: Stop"),
        (RANGE_LIMITED, schedule),
        (HULL, hull_plant_tail),
        ("rate: 100.0", &format!("rate: {rate}")),
    ])
}

const RANGE_LIMITED: &str = r#"{"RangeLimited": (connect_range: 8.0, disconnect_range: 9.0)}"#;
const HULL: &str = "thrust_axis: Y, model: RigidBody,";

/// Writes `text` to a fresh file and runs `cohort check` on it.
fn check(name: &str, text: &str) -> (Output, PathBuf) {
    let dir = std::env::temp_dir().join(format!("cohort-spec-writer-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.ron"));
    std::fs::write(&file, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cohort")).arg("check").arg(&file).output().expect("cohort runs");
    (out, file)
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Under `RangeLimited` the agents start 5–10 m apart with a connect range of 8 m: `check`
/// lists the graph the run starts on, edge by edge, not the schedule's empty placeholder. The
/// pairs within 8 m (no edge enters the leader q1): q2 hears q1, q3, a1, a2, h1; q3 hears q2,
/// a2, h1; a1 hears q1, q2, a2; a2 hears q1, q2, q3, a1, h1; h1 hears q2, q3, a2: 19 edges.
#[test]
fn check_prints_the_graph_a_range_limited_run_starts_on() {
    let (out, _) = check("t0-graph", &hetero6(RANGE_LIMITED, HULL, "100.0"));
    let text = stdout(&out);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(text.contains("at t = 0, from the initial positions (later graphs depend on the run):"), "{text}");
    assert!(text.contains("  19 edges: q2←q1, q2←q3, q2←a1, q2←a2, q2←h1, q3←q2, q3←a2, q3←h1,"), "{text}");
    assert!(text.contains("a spanning tree from the leaders"), "{text}");
    assert!(!text.contains("NO spanning tree"), "{text}");
    assert!(!text.contains("in range: no edge"), "{text}");
}

/// Each agent's slot in the grid and its formation error at t = 0, over its neighbours then.
/// q1 follows the reference at (0, 0, 10) from (−1, 1, 8): e = (−1, 1, −2), |e| = √6 = 2.449 m.
/// q2 at (4, 1, 8) hears q1, q3, a1, a2, h1, whose ξ_j + p_2 − p_j average (4.6, 0.2, 8):
/// e = (−0.6, 0.8, 0), |e| = 1 m.
#[test]
fn check_prints_every_slot_and_initial_formation_error() {
    let (out, _) = check("slots", &hetero6(RANGE_LIMITED, HULL, "100.0"));
    let text = stdout(&out);
    assert!(out.status.success(), "{}", stderr(&out));
    for needle in [
        "slot (0, 0, 0) m, formation error 2.449 m at t = 0",
        "slot (4, 0, 0) m, formation error 1.000 m at t = 0",
        "slot (8, 0, -5) m, formation error",
    ] {
        assert!(text.contains(needle), "`{needle}` in:\n{text}");
    }
}

/// A world that declares a wind no plant names, beside the water the AUVs name: `check` warns
/// that the wind (and the air of the paper's quadrotors, which have no drag) changes nothing,
/// and says nothing of the water, which the AUVs feel through their drag.
#[test]
fn check_warns_of_a_medium_no_vehicle_feels() {
    let media = r#"world: (gravity: (0.0, 0.0, -9.81), media: {"air": (), "water": (mean: (0.2, 0.0, 0.0)), "wind": (mean: (3.0, 0.0, 0.0))}),"#;
    let text = util::user_team_variant(&[("world: (gravity: (0.0, 0.0, -9.81)),", media)]);
    let (out, _) = check("media", &text);
    let text = stdout(&out);
    assert!(out.status.success(), "warnings do not fail a check: {}", stderr(&out));
    let warned =
        |medium: &str| text.contains(&format!("warning: `world.media` declares `{medium}`, which no vehicle feels"));
    assert!(warned("wind") && warned("air"), "{text}");
    assert!(!warned("water"), "{text}");
    assert!(text.contains(r#"remedy: give the plants that move through it `medium: "wind"`"#), "{text}");
}

/// The waypoints start and end at rest, and stop at every knot: there an AUV (thrust on body
/// x, 2.05 N heavier than its buoyancy) must point its thrust straight up, a pitch of −90°,
/// where the run dies. `check` warns of it for a1 and a2, with the time and the remedies, and
/// of the body-y hull, whose roll's arcsin argument reaches 1; never of a quadrotor.
#[test]
fn check_warns_that_a_stopping_reference_asks_an_auv_to_hover() {
    let (out, _) = check("hover", &hetero6(RANGE_LIMITED, HULL, "100.0"));
    let text = stdout(&out);
    assert!(out.status.success(), "warnings do not fail a check: {}", stderr(&out));
    let warning =
        |agent: &str| text.lines().find(|l| l.contains(&format!("warning: `{agent}` at t = "))).map(str::to_string);
    for auv in ["a1", "a2"] {
        let line = warning(auv).unwrap_or_else(|| panic!("a warning for {auv} in:\n{text}"));
        assert!(line.contains("at t = 0 s") && line.contains("to hover at rest"), "{line}");
        assert!(line.contains("thrust along body x") && line.contains("pitch of -90.0°"), "{line}");
    }
    let hull = warning("h1").expect("a warning for the hull");
    assert!(hull.contains("arcsin argument at 1.000"), "{hull}");
    for quadrotor in ["q1", "q2", "q3"] {
        assert!(warning(quadrotor).is_none(), "{quadrotor} is warned:\n{text}");
    }
    assert!(text.contains("remedy:") && text.contains("max_tilt") && text.contains("reversible_thrust"), "{text}");
}

/// The paper's scenario asks nothing impossible: its AUV cruises the circle at 1 m/s.
#[test]
fn check_does_not_warn_on_the_paper_scenario() {
    let out = Command::new(env!("CARGO_BIN_EXE_cohort"))
        .args(["check", "specs/paper_section5.ron"])
        .current_dir(util::root())
        .output()
        .unwrap();
    let text = stdout(&out);
    assert!(out.status.success());
    assert!(!text.contains("warning"), "{text}");
    assert!(text.contains("at t = 0: G1"), "{text}");
}

/// The line and column an error message gives, `(line L, column C)`.
fn line_column(message: &str) -> (usize, usize) {
    // the report wraps at 80 columns, where a long temporary path may cut `(line L, column C)`
    let message: String =
        message.lines().map(|l| l.trim_start().trim_start_matches('│').trim()).collect::<Vec<_>>().join(" ");
    let at = message.rfind("(line ").expect("a location");
    let rest = &message[at + 6..];
    let line: usize = rest.split(',').next().unwrap().trim().parse().unwrap();
    let column: usize =
        rest.split("column ").nth(1).unwrap().trim_end_matches(')').split(')').next().unwrap().parse().unwrap();
    (line, column)
}

/// Where `needle` starts in `text`: line and column (1-based, in characters).
fn position_of(text: &str, needle: &str) -> (usize, usize) {
    for (k, line) in text.lines().enumerate() {
        if let Some(at) = line.find(needle) {
            return (k + 1, line[..at].chars().count() + 1);
        }
    }
    panic!("`{needle}` not in the text")
}

/// A negative sensor rate is reported at `rate`, not at the start of `edge_sensors`.
#[test]
fn a_negative_rate_is_located_at_the_rate() {
    let (out, file) = check("rate", &hetero6(RANGE_LIMITED, HULL, "-5.0"));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("field `rate` must be a number of samples per second in (0, 10^6], got -5"), "{err}");
    let text = std::fs::read_to_string(&file).unwrap();
    assert_eq!(line_column(&err), position_of(&text, "rate: -5.0"), "{err}");
}

/// A missing `thrust_axis` says what it may be.
#[test]
fn a_missing_thrust_axis_lists_its_choices() {
    let (out, _) = check("axis", &hetero6(RANGE_LIMITED, "model: RigidBody,", "100.0"));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("missing field named `thrust_axis`"), "{err}");
    assert!(err.contains("`thrust_axis` is X | Y | Z: The body axis of the thrust."), "{err}");
}

/// `Fixed` takes `graph`, and its errors say so.
#[test]
fn a_fixed_schedules_error_names_its_graph_field() {
    let fixed = r#"{"Fixed": (graph: (name: "G", receives: {"q2": ["q9"]}))}"#;
    let (out, file) = check("fixed", &hetero6(fixed, HULL, "100.0"));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("field `graph (G).receives.q2[q9]` names `q9`, which is not an agent"), "{err}");
    let text = std::fs::read_to_string(&file).unwrap();
    assert_eq!(line_column(&err), position_of(&text, "\"q9\""), "{err}");
}

/// The noise models are in the generated reference and in `list-plugins`, with their fields.
#[test]
fn the_noise_models_are_in_the_spec_reference() {
    let reference =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/spec-reference.md")).unwrap();
    assert!(reference.contains("#### SignalNoise"), "SignalNoise documented");
    assert!(reference.contains("#### NoiseModel"), "NoiseModel documented");
    assert!(reference.contains("- `Gaussian(std: …, bias: …, drift: …)`"), "Gaussian's fields");
    assert!(reference.contains("- `Direction(std_deg: …, bias_deg: …, drift_deg: …)`"), "Direction's fields");
    let out = Command::new(env!("CARGO_BIN_EXE_cohort")).arg("list-plugins").output().unwrap();
    let text = stdout(&out);
    assert!(
        text.contains("type NoiseModel: Gaussian(std, bias, drift) | Direction(std_deg, bias_deg, drift_deg)"),
        "{text}"
    );
}

/// The paper's network with uav3 hearing the leader and the AUV: (45) pulls its yaw toward the
/// AUV's, which (28) resolves from the AUV's course (it swings to −8.7 rad in the first 2 s, then
/// turns with the circle at 1 rad/s).
fn quadrotor_hearing_the_auv(same_angle: bool) -> String {
    let option = if same_angle { ", angle_neighbors: SameAngle" } else { "" };
    util::paper_variant(&[
        (
            "(alpha_1: 2.0, k_1: 3.0, alpha_2: 3.0, k_2: 3.0)",
            &format!("(alpha_1: 2.0, k_1: 3.0, alpha_2: 3.0, k_2: 3.0{option})"),
        ),
        (
            "(alpha_1: 1.0, k_1: 2.0, alpha_2: 1.0, k_2: 2.0)",
            &format!("(alpha_1: 1.0, k_1: 2.0, alpha_2: 1.0, k_2: 2.0{option})"),
        ),
        ("duration: 20.0", "duration: 10.0"),
        (
            r#"(name: "G1", receives: {"uav2": ["uav1"], "uav3": ["uav2"], "uav4": ["uav3"], "auv5": ["uav4"]}),"#,
            r#"(name: "G", receives: {"uav2": ["uav1"], "auv5": ["uav1"], "uav3": ["uav1", "auv5"], "uav4": ["uav3"]}),"#,
        ),
        (r#"(name: "G2", receives: {"uav2": ["uav3"], "uav3": ["uav1"], "uav4": ["uav1"], "auv5": ["uav2"]}),"#, ""),
        (r#"(name: "G3", receives: {"uav2": ["uav1"], "uav3": ["uav4"], "uav4": ["uav2"], "auv5": ["uav3"]}),"#, ""),
        (r#"(name: "G4", receives: {"uav2": ["uav4"], "uav3": ["uav1"], "uav4": ["uav1"], "auv5": ["uav1"]}),"#, ""),
    ])
}

/// `check` warns that uav3 (and only uav3: uav4 hears a quadrotor) takes on a yaw nobody
/// controls; with `angle_neighbors: SameAngle` on the laws it does not, and the runs show why.
/// Under the paper's (45) uav3's yaw swings past 3 rad and ends more than 0.3 rad from the
/// leader's; under `SameAngle` it follows the leader alone (the leader's yaw rises to its
/// reference, 1 rad, and uav3's never exceeds it; at 10 s they agree to 1e-6 rad, and so does
/// uav4, which hears uav3).
#[test]
fn yaw_consensus_with_an_auv_is_warned_of_and_same_angle_keeps_it_out() {
    let paper = quadrotor_hearing_the_auv(false);
    let (out, _) = check("yaw-all", &paper);
    let text = stdout(&out);
    assert!(out.status.success(), "{}", stderr(&out));
    let warned: Vec<&str> = text.lines().filter(|l| l.contains("brings its yaw to consensus")).collect();
    assert_eq!(warned.len(), 1, "{text}");
    assert!(warned[0].contains("`uav3`") && warned[0].contains("may hear `auv5`"), "{}", warned[0]);
    assert!(text.contains("angle_neighbors: SameAngle"), "{text}");

    let same = quadrotor_hearing_the_auv(true);
    let (out, _) = check("yaw-same", &same);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stdout(&out).contains("brings its yaw to consensus"), "{}", stdout(&out));

    let end = |trace: &util::Trace, agent: &str| trace.agent(agent).euler.last().unwrap().z;
    let largest_yaw =
        |trace: &util::Trace, agent: &str| trace.agent(agent).euler.iter().map(|e| e.z.abs()).fold(0.0, util::nan_max);
    let all = util::run_text(&paper);
    assert!(largest_yaw(&all, "auv5") > 8.0, "the AUV's yaw winds: {}", largest_yaw(&all, "auv5"));
    assert!(largest_yaw(&all, "uav3") > 3.0, "uav3's follows: {}", largest_yaw(&all, "uav3"));
    assert!((end(&all, "uav3") - end(&all, "uav1")).abs() > 0.3, "uav3 disagrees with the leader");
    let kept = util::run_text(&same);
    let leader = end(&kept, "uav1");
    assert!((leader - 1.0).abs() < 1e-3, "the leader's yaw reaches its reference: {leader}");
    assert!(
        largest_yaw(&kept, "uav3") <= leader + 1e-6,
        "uav3 never passes the leader: {}",
        largest_yaw(&kept, "uav3")
    );
    for follower in ["uav3", "uav4"] {
        let yaw = end(&kept, follower);
        assert!((yaw - leader).abs() < 1e-6, "{follower}'s yaw under SameAngle: {yaw} against {leader}");
    }
}
