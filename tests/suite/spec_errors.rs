//! Bad specs get clear errors: where (file, line, column, field) and what would be valid; the
//! program exits with code 2 and never panics on a spec.

use crate::util;

use std::process::Command;

use cohort::error::SpecError;
use cohort::prelude::*;

/// The 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let at = text.find(needle).unwrap_or_else(|| panic!("`{needle}` is in the text"));
    text[..at].matches('\n').count() + 1
}

fn error_of(text: &str) -> SpecError {
    match parse_spec(text.to_string(), "broken.ron").and_then(|l| Model::assemble(&l).map(|_| ())) {
        Ok(()) => panic!("the spec should be rejected"),
        Err(e) => e,
    }
}

fn broken(from: &str, to: &str) -> String {
    let text = util::paper_text();
    assert!(text.contains(from), "the paper spec has `{from}`");
    text.replacen(from, to, 1)
}

#[test]
fn an_unknown_plugin_names_its_place_and_the_valid_names() {
    let text = broken("{\"SpatialVehicle\": (", "{\"SpatialVehicel\": (");
    let line = line_of(&text, "SpatialVehicel");
    match error_of(&text) {
        SpecError::Parse { location, message, field, .. } => {
            assert_eq!(location.line, line);
            assert!(message.contains("`SpatialVehicel`") && message.contains("`SpatialVehicle`"), "{message}");
            assert!(field.contains("templates") && field.contains("plant"), "{field}");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn a_missing_field_is_named() {
    let text = broken("                mass: 1.0,\n", "");
    match error_of(&text) {
        SpecError::Parse { message, field, location, .. } => {
            assert!(message.contains("`mass`"), "{message}");
            assert!(field.contains("SpatialVehicle"), "{field}");
            assert!(location.line > 1);
        }
        e => panic!("{e}"),
    }
}

#[test]
fn a_wrong_type_is_located_at_the_value() {
    let text = broken("mass: 1.0", "mass: \"heavy\"");
    let line = line_of(&text, "\"heavy\"");
    match error_of(&text) {
        SpecError::Parse { message, field, location, .. } => {
            assert_eq!(location.line, line);
            assert!(field.ends_with("mass"), "{field}");
            assert!(message.to_lowercase().contains("float"), "{message}");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn a_negative_mass_names_the_field_and_its_line() {
    let text = broken("mass: 11.85", "mass: -11.85");
    let line = line_of(&text, "mass: -11.85");
    match error_of(&text) {
        SpecError::Invalid { field, message, location, .. } => {
            assert!(field.contains("templates `auv`.plant (SpatialVehicle)"), "{field}");
            assert!(
                message.contains("`mass`") && message.contains("positive") && message.contains("-11.85"),
                "{message}"
            );
            assert_eq!(location.map(|l| l.line), Some(line));
        }
        e => panic!("{e}"),
    }
}

#[test]
fn a_non_positive_step_names_the_field() {
    let e = error_of(&broken("step: 0.001", "step: 0.0"));
    assert!(e.to_string().contains("time.step") && e.to_string().contains("positive"), "{e}");
    let e = error_of(&broken("step: 0.001", "step: -1e-3"));
    assert!(e.to_string().contains("time.step"), "{e}");
}

#[test]
fn a_neighbour_that_names_no_agent_lists_the_agents() {
    let text = broken("\"uav2\": [\"uav3\"]", "\"uav2\": [\"uav7\"]");
    let e = error_of(&text);
    let s = e.to_string();
    assert!(s.contains("graphs[1] (G2)") && s.contains("`uav7`"), "{s}");
    assert!(s.contains("`uav1`, `uav2`, `uav3`, `uav4`, `auv5`"), "{s}");
    if let SpecError::Invalid { location, .. } = e {
        assert_eq!(location.map(|l| l.line), Some(line_of(&text, "uav7")));
    }
}

#[test]
fn a_graph_without_a_spanning_tree_from_the_leader_is_rejected() {
    let e = error_of(&broken("\"auv5\": [\"uav3\"]", "\"auv5\": []")).to_string();
    assert!(
        e.contains("graph `G3`") && e.contains("spanning tree") && e.contains("`uav1`") && e.contains("`auv5`"),
        "{e}"
    );
    // the explicit flag runs it anyway, and the summary reports the interval
    let text = broken("\"auv5\": [\"uav3\"]", "\"auv5\": []")
        .replace("inactive_edges: Run,", "inactive_edges: Run, allow_unreachable: true,");
    assert!(Model::assemble(&util::parse(&text)).is_ok());
}

#[test]
fn an_unknown_template_or_reference_lists_the_valid_ones() {
    let e = error_of(&broken("template: \"auv\"", "template: \"auvv\"")).to_string();
    assert!(e.contains("`auvv`") && e.contains("`auv`, `quadrotor`"), "{e}");
    let e = error_of(&broken("(name: \"circle\"", "(name: \"circel\"")).to_string();
    assert!(e.contains("`circel`") && e.contains("`circle`"), "{e}");
}

fn cohort(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cohort")).args(args).output().expect("the cohort binary runs")
}

#[test]
fn the_program_exits_with_2_and_shows_the_place() {
    let dir = std::env::temp_dir().join(format!("cohort-spec-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        ("unknown_plugin.ron", broken("{\"SpatialVehicle\": (", "{\"SpatialVehicel\": ("), "SpatialVehicel"),
        ("negative_mass.ron", broken("mass: 1.0", "mass: -1.0"), "must be a positive number"),
        ("zero_step.ron", broken("step: 0.001", "step: 0.0"), "time.step"),
        ("bad_neighbour.ron", broken("\"uav2\": [\"uav3\"]", "\"uav2\": [\"uav7\"]"), "uav7"),
        ("syntax.ron", broken("agents: [", "agents: [[["), "broken"),
    ];
    for (name, text, needle) in cases {
        let path = dir.join(name);
        std::fs::write(&path, &text).unwrap();
        let out = cohort(&["run", path.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        assert!(stderr.contains(name), "{name}: the file is named: {stderr}");
        if needle != "broken" {
            assert!(stderr.contains(needle), "{name}: {stderr}");
        }
    }
    let out = cohort(&["run", dir.join("missing.ron").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}
#[test]
fn a_bad_value_in_a_template_names_the_template_and_every_agent_using_it() {
    let text = broken("alpha_1: 2.0", "alpha_1: -2.0");
    let line = line_of(&text, "alpha_1: -2.0");
    match error_of(&text) {
        SpecError::Invalid { field, message, location, .. } => {
            assert_eq!(
                field,
                "templates `quadrotor`.protocol (SlotineLiFormation) (used by agents `uav1`, `uav2`, `uav3`, `uav4`)"
            );
            assert_eq!(message, "field `alpha_1` must be a positive number, got -2");
            assert_eq!(location.map(|l| l.line), Some(line));
        }
        e => panic!("{e}"),
    }
}

#[test]
fn a_wiring_error_in_a_template_names_the_template_its_agents_and_the_plugins_that_would_provide_it() {
    // the quadrotor template without its body-velocity sensor
    let text = broken(r#"{"BodyVelocity": ()}]"#, "]");
    let line = line_of(&text, r#"inner_loop: {"AttitudeCascade""#);
    match error_of(&text) {
        SpecError::Invalid { field, message, location, .. } => {
            assert_eq!(
                field,
                "templates `quadrotor`.inner_loop (AttitudeCascade) (used by agents `uav1`, `uav2`, `uav3`, `uav4`)"
            );
            assert_eq!(
                message,
                "reads `body_velocity` on the agent bus, but no part of the agent writes it; add a sensor or part that provides it; known plugins that write it: `BodyVelocity` (sensors)"
            );
            assert_eq!(location.map(|l| l.line), Some(line));
        }
        e => panic!("{e}"),
    }
}

#[test]
fn a_missing_message_names_the_sender_and_the_plugins_that_publish_it() {
    // uav2 keeps its own protocol (not the template's) and receives from an integrator chain
    let text = broken(
        r#"(name: "uav2", template: "quadrotor", initial: (position: (3.0, 2.0, 6.0))),"#,
        r#"(name: "uav2", template: "quadrotor", initial: (position: (3.0, 2.0, 6.0))),
        (name: "chain", plant: {"IntegratorChain": (order: 2, dim: 3)}, initial: (position: (3.0, 0.0, 6.0))),"#,
    )
    .replace(r#""uav2": ["uav1"]"#, r#""uav2": ["uav1", "chain"], "chain": ["uav1"]"#)
    .replace(r#""uav2": (5.0, 0.0, 0.0),"#, r#""uav2": (5.0, 0.0, 0.0), "chain": (5.0, 0.0, 0.0),"#);
    match error_of(&text) {
        SpecError::Invalid { field, message, .. } => {
            assert!(field.starts_with("templates `quadrotor`."), "{field}");
            assert!(field.contains("`uav2`"), "{field}");
            assert!(
                message.contains("but agent `chain` does not publish it (it publishes `chain_state`, `chain_top`)"),
                "{message}"
            );
            assert!(
                message.contains("known plugins that publish it:") && message.contains("`SpatialVehicle` (plant)"),
                "{message}"
            );
        }
        e => panic!("{e}"),
    }
}
