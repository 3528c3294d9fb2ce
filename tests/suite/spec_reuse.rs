//! Spec reuse: `include` brings templates and references from other files, `groups` writes many
//! agents at once; both give the same network as writing everything out, and errors in them
//! point at the file and line they come from.

use crate::util;

use std::path::PathBuf;

use cohort::error::SpecError;
use cohort::prelude::*;
use cohort::spec::{GroupLayout, Origin};

fn specs() -> PathBuf {
    util::root().join("specs")
}

/// The paper's spec with its templates replaced by `include` of `specs/parts/paper_vehicles.ron`,
/// as if written in `specs/`.
fn paper_with_include() -> LoadedSpec {
    let text = util::paper_text();
    let start = text.find("    templates: {").expect("the paper spec has templates");
    let end = text.find("    // The leader's reference").expect("the references follow the templates");
    let text = format!("{}    include: [\"parts/paper_vehicles.ron\"],\n\n{}", &text[..start], &text[end..]);
    parse_spec(text, specs().join("paper_included.ron")).unwrap_or_else(|e| panic!("{e}"))
}

fn error_of(text: &str, file: &str) -> SpecError {
    match parse_spec(text.to_string(), specs().join(file)).and_then(|l| Model::assemble(&l).map(|_| ())) {
        Ok(()) => panic!("the spec should be rejected"),
        Err(e) => e,
    }
}

#[test]
fn the_paper_with_its_vehicles_included_runs_to_the_same_numbers() {
    let included = paper_with_include();
    assert_eq!(included.included.len(), 1);
    assert_eq!(included.origin.get("templates/quadrotor"), Some(&Origin::Included(0)));
    let paper = util::parse(&util::paper_text());
    let (a, b) = (util::run(&paper), util::run(&included));
    assert_eq!(a.t.len(), b.t.len());
    assert_eq!((a.agents.len(), b.agents.len(), a.edges.len(), b.edges.len()), (5, 5, 13, 13));
    for (x, y) in a.agents.iter().zip(&b.agents) {
        assert_eq!(x.position, y.position, "{}: the same trajectory to the last bit", x.name);
        assert_eq!(x.euler, y.euler);
    }
    for (x, y) in a.edges.iter().zip(&b.edges) {
        assert_eq!(x.estimate, y.estimate);
    }
}

#[test]
fn a_group_writes_its_agents_in_a_grid_or_on_a_ring() {
    let text = util::paper_variant(&[(
        "        (name: \"uav2\", template: \"quadrotor\", initial: (position: (3.0, 2.0, 6.0))),\n",
        "",
    )])
    .replace(
        "    formation:",
        "    groups: [(prefix: \"uav\", first_index: 2, count: 1, template: \"quadrotor\", \
         initial: (position: (3.0, 2.0, 6.0)))],\n    formation:",
    );
    let loaded = util::parse(&text);
    let names: Vec<&str> = loaded.spec.agents.iter().map(|a| a.name.as_str()).collect();
    // groups come after the agents written out
    assert_eq!(names, ["uav1", "uav3", "uav4", "auv5", "uav2"]);
    assert_eq!(loaded.origin.get("agents/uav2"), Some(&Origin::Group("uav".into())));

    let grid = GroupLayout::Grid { step: [3.0, 0.0, 0.0], columns: 4, row_step: [0.0, -2.0, 0.5] };
    assert_eq!(grid.displacement(0, 11), [0.0, 0.0, 0.0]);
    assert_eq!(grid.displacement(3, 11), [9.0, 0.0, 0.0]);
    assert_eq!(grid.displacement(9, 11), [3.0, -4.0, 1.0]);
    let ring = GroupLayout::Ring { radius: 2.0, phase: 0.0, spacing: None };
    for k in 0..8 {
        let [x, y, z] = ring.displacement(k, 8);
        let angle = std::f64::consts::FRAC_PI_4 * k as f64;
        assert!((x - 2.0 * angle.cos()).abs() < 1e-15 && (y - 2.0 * angle.sin()).abs() < 1e-15 && z == 0.0);
    }
}

/// `specs/quadrotor_ring.ron`: twelve quadrotors (eleven from a group, the template from an
/// included file) converge onto a ring of radius 6 m turning at 0.2 rad/s around a figure
/// eight, under random switching graphs, every range estimated from bearings.
#[test]
fn the_rotating_ring_of_twelve_quadrotors_forms_around_its_reference() {
    let loaded = load_spec(specs().join("quadrotor_ring.ron")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.spec.agents.len(), 12);
    let trace = util::run(&loaded);
    let end = trace.t.len() - 1;
    let t = trace.t[end];
    assert!((t - 30.0).abs() < 1e-9);
    for k in (0..trace.t.len()).filter(|&k| trace.t[k] >= 10.0) {
        assert!(trace.max_formation_error(k) < 0.05, "at {}: {}", trace.t[k], trace.max_formation_error(k));
        assert!(trace.max_active_range_error(k) < 0.05, "at {}: {}", trace.t[k], trace.max_active_range_error(k));
    }
    // ξ_r(T) of the figure eight (a = b = 4, ω = 0.1, centre (0, 0, 10)), and slot k of the ring
    let theta = 0.1 * t;
    let reference = nalgebra::Vector3::new(4.0 * theta.sin(), 2.0 * (2.0 * theta).sin(), 10.0);
    for (k, a) in trace.agents.iter().enumerate() {
        let angle = 0.2 * t + std::f64::consts::TAU * k as f64 / 12.0;
        let slot = reference + 6.0 * nalgebra::Vector3::new(angle.cos(), angle.sin(), 0.0);
        let miss = (a.position[end] - slot).norm();
        assert!(miss < 0.01, "{} is {miss} m from its slot on the ring", a.name);
    }
    // every switch changes the graph, and the graph switched at least 8 times
    let switches = trace.graph.windows(2).filter(|w| w[0] != w[1]).count();
    // dwell times of 1.5 to 4 s over 30 s: at most 30/1.5 switches (measured: 10)
    assert!((8..=20).contains(&switches), "{switches} switches");
}

#[test]
fn a_template_defined_twice_names_the_include_and_the_template() {
    let text = util::paper_text().replacen(
        "    templates: {",
        "    include: [\"parts/paper_vehicles.ron\"],\n    templates: {",
        1,
    );
    match error_of(&text, "twice.ron") {
        SpecError::Invalid { field, message, .. } => {
            assert!(field.contains("include[0]") && field.contains("parts/paper_vehicles.ron"), "{field}");
            assert!(message.contains("`auv`") || message.contains("`quadrotor`"), "{message}");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn a_missing_include_names_the_file_it_looked_for() {
    let text =
        util::paper_text().replacen("    templates: {", "    include: [\"parts/nowhere.ron\"],\n    templates: {", 1);
    match error_of(&text, "missing.ron") {
        SpecError::Invalid { field, message, location, .. } => {
            assert_eq!(field, "include[0]");
            assert!(message.contains(&specs().join("parts/nowhere.ron").display().to_string()), "{message}");
            let line = text[..text.find("parts/nowhere").unwrap()].matches('\n').count() + 1;
            assert_eq!(location.map(|l| l.line), Some(line));
        }
        e => panic!("{e}"),
    }
}

/// An error inside an included file is reported in that file, at its line: first a parse error,
/// then one found only when the network is assembled.
#[test]
fn errors_in_an_included_file_point_into_that_file() {
    let dir = std::env::temp_dir().join(format!("cohort-include-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let parts = std::fs::read_to_string(specs().join("parts/paper_vehicles.ron")).unwrap();
    let mut spec = util::paper_text();
    let start = spec.find("    templates: {").unwrap();
    let end = spec.find("    // The leader's reference").unwrap();
    spec.replace_range(start..end, "    include: [\"vehicles.ron\"],\n");
    let line = |text: &str, needle: &str| text[..text.find(needle).unwrap()].matches('\n').count() + 1;

    let typo = parts.replacen("mass: 1.0", "mass: \"one\"", 1);
    std::fs::write(dir.join("vehicles.ron"), &typo).unwrap();
    match parse_spec(spec.clone(), dir.join("main.ron")).map(|_| ()) {
        Err(SpecError::Parse { file, location, field, .. }) => {
            assert_eq!(file, dir.join("vehicles.ron"));
            assert_eq!(location.line, line(&typo, "mass: \"one\""));
            assert!(field.contains("quadrotor") && field.contains("mass"), "{field}");
        }
        other => panic!("{other:?}"),
    }

    let negative = parts.replacen("mass: 11.85", "mass: -11.85", 1);
    std::fs::write(dir.join("vehicles.ron"), &negative).unwrap();
    let loaded = parse_spec(spec, dir.join("main.ron")).unwrap_or_else(|e| panic!("{e}"));
    match Model::assemble(&loaded).err() {
        Some(SpecError::Invalid { file, location, field, message }) => {
            assert_eq!(file, dir.join("vehicles.ron"));
            assert!(field.contains("auv") && message.contains("mass"), "{field}: {message}");
            assert_eq!(location.map(|l| l.line), Some(line(&negative, "mass: -11.85")));
        }
        other => panic!("{other:?}"),
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_group_with_an_unknown_template_points_at_the_group() {
    let text = util::paper_text().replacen(
        "    formation:",
        "    groups: [\n        (prefix: \"extra\", count: 3, template: \"quadcopter\"),\n    ],\n    formation:",
        1,
    );
    match error_of(&text, "group.ron") {
        SpecError::Invalid { field, message, location, .. } => {
            assert!(field.contains("extra0"), "{field}");
            assert!(message.contains("quadcopter") && message.contains("quadrotor"), "{message}");
            let line = text[..text.find("(prefix: \"extra\"").unwrap()].matches('\n').count() + 1;
            assert_eq!(location.map(|l| l.line), Some(line));
        }
        e => panic!("{e}"),
    }
}

#[test]
fn a_group_name_that_clashes_with_an_agent_is_rejected() {
    let text = util::paper_text().replacen(
        "    formation:",
        "    groups: [(prefix: \"uav\", first_index: 4, count: 1, template: \"quadrotor\")],\n    formation:",
        1,
    );
    match error_of(&text, "clash.ron") {
        SpecError::Invalid { message, location, .. } => {
            assert!(message.contains("`uav4` is used twice"), "{message}");
            let line = text[..text.find("groups: [").unwrap()].matches('\n').count() + 1;
            assert_eq!(location.map(|l| l.line), Some(line));
        }
        e => panic!("{e}"),
    }
}

#[test]
fn a_group_too_large_to_build_is_an_error_at_its_count() {
    let text = util::paper_text().replacen(
        "    formation:",
        "    groups: [\n        (prefix: \"swarm\", count: 1000000000, template: \"quadrotor\"),\n    ],\n    formation:",
        1,
    );
    match error_of(&text, "huge.ron") {
        SpecError::Invalid { field, message, location, .. } => {
            assert_eq!(field, "groups[0].count");
            assert!(message.contains("1000000000") && message.contains("at most 10000"), "{message}");
            let at = text.find("count: 1000000000").unwrap();
            let line = text[..at].matches('\n').count() + 1;
            let column = at - text[..at].rfind('\n').unwrap();
            assert_eq!(location.map(|l| (l.line, l.column)), Some((line, column)));
        }
        e => panic!("{e}"),
    }
}
