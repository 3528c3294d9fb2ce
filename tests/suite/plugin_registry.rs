//! The registry describes every plugin typetag knows, and the spec reference is generated
//! from it (so it cannot drift from the code).

use crate::util;

use std::collections::BTreeSet;
use std::process::Command;

use cohort::prelude::*;
use cohort::registry::{Kind, plugins};
use serde::de::DeserializeOwned;

/// The names typetag accepts for a kind: ask it for an unknown one and read the list it offers.
fn typetag_names<T: DeserializeOwned>() -> BTreeSet<String> {
    let err = match ron::from_str::<T>(r#"{"NoSuchPlugin": ()}"#) {
        Ok(_) => panic!("an unknown plugin deserialized"),
        Err(e) => e.to_string(),
    };
    let expected = err.split(", expected").nth(1).unwrap_or_else(|| panic!("typetag lists its names: {err}"));
    expected.split('`').skip(1).step_by(2).map(String::from).collect()
}

/// The plugins cohort ships (this test binary also registers the toys of tests/suite/util).
fn shipped() -> Vec<cohort::registry::Described> {
    plugins().into_iter().filter(|p| p.krate == "cohort_plugins").collect()
}

fn registered(kind: Kind) -> BTreeSet<String> {
    plugins().into_iter().filter(|p| p.kind == kind).map(|p| p.name.to_string()).collect()
}

#[test]
fn every_plugin_typetag_knows_is_registered_with_its_description() {
    let cases: [(Kind, BTreeSet<String>); 10] = [
        (Kind::Plant, typetag_names::<Box<dyn PlantSpec>>()),
        (Kind::Sensor, typetag_names::<Box<dyn SensorSpec>>()),
        (Kind::EdgeSensor, typetag_names::<Box<dyn EdgeSensorSpec>>()),
        (Kind::AgentObserver, typetag_names::<Box<dyn AgentObserverSpec>>()),
        (Kind::Observer, typetag_names::<Box<dyn ObserverSpec>>()),
        (Kind::Protocol, typetag_names::<Box<dyn ProtocolSpec>>()),
        (Kind::InnerLoop, typetag_names::<Box<dyn InnerLoopSpec>>()),
        (Kind::Reference, typetag_names::<Box<dyn ReferenceSpec>>()),
        (Kind::Schedule, typetag_names::<Box<dyn ScheduleSpec>>()),
        (Kind::Formation, typetag_names::<Box<dyn FormationSpec>>()),
    ];
    for (kind, names) in cases {
        assert_eq!(registered(kind), names, "{kind}: registered vs known to typetag");
    }
    for p in plugins() {
        assert!(!p.summary.is_empty(), "{} has a summary", p.name);
        for param in &p.params {
            assert!(!param.description.is_empty(), "{}.{} is described", p.name, param.name);
        }
    }
    let vehicle = plugins().into_iter().find(|p| p.name == "SpatialVehicle").unwrap();
    let mass = vehicle.params.iter().find(|p| p.name == "mass").unwrap();
    assert_eq!((mass.ty.as_str(), mass.default.as_deref()), ("number", None));
    let model = vehicle.params.iter().find(|p| p.name == "model").unwrap();
    assert_eq!((model.ty.as_str(), model.default.as_deref()), ("RigidBody | Reduced", Some("RigidBody")));
}

#[test]
fn the_spec_reference_is_generated_and_up_to_date() {
    let out = Command::new(env!("CARGO_BIN_EXE_cohort")).args(["list-plugins", "--markdown"]).output().unwrap();
    assert!(out.status.success());
    let generated = String::from_utf8(out.stdout).unwrap();
    let committed = std::fs::read_to_string(util::root().join("docs/spec-reference.md")).unwrap();
    assert!(
        generated == committed,
        "docs/spec-reference.md is stale: run `cargo run --release -- list-plugins --markdown > docs/spec-reference.md`"
    );
    for p in shipped() {
        assert!(committed.contains(&format!("### `{}`", p.name)));
    }
}

#[test]
fn list_plugins_prints_every_plugin_with_its_parameters() {
    let out = Command::new(env!("CARGO_BIN_EXE_cohort")).arg("list-plugins").output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    for p in shipped() {
        assert!(text.contains(p.name), "{}", p.name);
    }
    assert!(!text.contains("ToyIntegrator"), "the program does not link the tests' plugins");
    assert!(text.contains("gamma") && text.contains("m/s"), "parameters with units");
}

#[test]
fn check_shows_the_assembled_network_without_running_it() {
    let out = Command::new(env!("CARGO_BIN_EXE_cohort"))
        .args(["check", "specs/paper_section5.ron"])
        .current_dir(util::root())
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for needle in [
        "5 agents, 1 reference, 14 edges (13 with an observer)",
        "uav1       state: plant 12, protocol 4, inner_loop 2",
        "plant SpatialVehicle",
        "[5, 10) s: G2",
        "G2: uav2←uav3, uav3←uav1, uav4←uav1, auv5←uav2",
        "evaluated uav1 → uav3 → uav2 → uav4 → auv5",
    ] {
        assert!(text.contains(needle), "`{needle}` in:\n{text}");
    }
    assert!(!util::root().join("runs/check").exists());
    let bad = Command::new(env!("CARGO_BIN_EXE_cohort"))
        .args(["check", "Cargo.toml"])
        .current_dir(util::root())
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn every_shipped_spec_checks_and_says_where_its_parts_come_from() {
    let mut specs: Vec<_> = ["specs", "specs/studies"]
        .iter()
        .flat_map(|dir| std::fs::read_dir(util::root().join(dir)).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    specs.sort();
    assert!(specs.len() >= 6, "{specs:?}");
    for spec in &specs {
        let out = Command::new(env!("CARGO_BIN_EXE_cohort")).arg("check").arg(spec).output().unwrap();
        assert!(out.status.success(), "{}: {}", spec.display(), String::from_utf8_lossy(&out.stderr));
    }
    let out = Command::new(env!("CARGO_BIN_EXE_cohort"))
        .args(["check", "specs/quadrotor_ring.ron"])
        .current_dir(util::root())
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in
        ["includes specs/parts/paper_vehicles.ron: templates/auv, templates/quadrotor", "(group `q`)", "[0, 3.545) s:"]
    {
        assert!(text.contains(needle), "`{needle}` in:\n{text}");
    }
}

#[test]
fn the_spec_reference_covers_the_whole_spec_language() {
    let committed = std::fs::read_to_string(util::root().join("docs/spec-reference.md")).unwrap();
    let language = cohort::spec_language::spec_language();
    let names: Vec<&str> = language.iter().map(|t| t.name.as_str()).collect();
    for expected in [
        "NetworkSpec",
        "TimeSpec",
        "IntegratorSpec",
        "WorldSpec",
        "MediumSpec",
        "GustSpec",
        "AgentParts",
        "AgentSpec",
        "GroupSpec",
        "GroupLayout",
        "TopologySpec",
        "InactiveEdgePolicy",
        "ReportSpec",
        "RecordingSpec",
        "BoundsSpec",
        "TrailSpec",
        "Panel",
        "InitialCondition",
        "ReferenceLinkSpec",
        "GraphSpec",
        "NeighborSpec",
        "LinkSpec",
        "EdgeLinkSpec",
        "Delay",
        "Loss",
    ] {
        assert!(names.contains(&expected), "{expected} is described: {names:?}");
    }
    // every field of every type is in the file, with its meaning
    for t in &language {
        for p in t.params.iter().chain(t.variants.iter().flat_map(|v| v.2.iter()).filter(|p| p.name != "0")) {
            assert!(!p.description.is_empty(), "{}.{} has a description", t.name, p.name);
            assert!(committed.contains(&format!("| `{}` |", p.name)), "{}.{} is in the reference", t.name, p.name);
        }
    }
    let top = &language[0];
    let fields: Vec<&str> = top.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        fields,
        [
            "name",
            "description",
            "seed",
            "time",
            "world",
            "include",
            "templates",
            "references",
            "agents",
            "groups",
            "formation",
            "topology",
            "report",
            "recording",
            "bounds"
        ]
    );
    let layout = language.iter().find(|t| t.name == "GroupLayout").unwrap();
    let ring = layout.variants.iter().find(|v| v.0 == "Ring").unwrap();
    assert_eq!(ring.2.iter().map(|p| p.name.as_str()).collect::<Vec<_>>(), ["radius", "phase", "spacing"]);
    for needle in ["`allow_unreachable`", "`inactive_edges`", "| `weight` |", "`(\"uav1\", 0.5)`", "or absolute"] {
        assert!(committed.contains(needle), "the reference says {needle}");
    }
}
