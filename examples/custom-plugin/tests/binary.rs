//! The example's program, built by Cargo and run as a user runs it: it writes the run's files
//! and prints the summary, and a broken spec exits with code 2 and says where.

use std::path::PathBuf;
use std::process::Command;

fn program() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cohort-example-unicycle"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cohort-unicycle-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    dir
}

#[test]
fn the_program_runs_the_example_spec_and_writes_its_files() {
    let dir = scratch("run");
    let spec = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("spec.ron");
    let out = program().arg(&spec).current_dir(&dir).output().expect("the program starts");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("ugv3") && stdout.contains("every formation error < 0.01 m after"), "{stdout}");

    let run = dir.join("runs/custom-plugin");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).expect("summary.json")).unwrap();
    let agents = summary["summary"]["agents"].as_array().expect("agents in the summary");
    assert_eq!(agents.len(), 7);
    let unicycles: Vec<_> =
        agents.iter().filter(|a| a["name"].as_str().is_some_and(|n| n.starts_with("ugv"))).collect();
    assert_eq!(unicycles.len(), 3, "ugv1, ugv2, ugv3");
    for a in unicycles {
        // (H2) at T = 20 s with α = 1 and initial errors of a few metres: about 1e-8 m
        let error = a["final_formation_error"].as_f64().expect("a final error");
        assert!(error < 1e-7, "{}: {error}", a["name"]);
    }
    let rows = std::fs::read_to_string(run.join("agents.csv")).expect("agents.csv").lines().count();
    assert_eq!(rows, 1 + 2001 * 7, "a header and one row per sample and agent");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_broken_spec_exits_with_code_2_and_names_the_place() {
    let dir = scratch("broken");
    let text = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("spec.ron")).unwrap();
    let broken = text.replacen("hand_offset: 0.4", "hand_offset: -0.4", 1);
    std::fs::write(dir.join("broken.ron"), &broken).unwrap();
    let out = program().arg("broken.ron").current_dir(&dir).output().expect("the program starts");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let line = broken[..broken.find("hand_offset: -0.4").unwrap()].matches('\n').count() + 1;
    assert!(stderr.contains("hand_offset") && stderr.contains(&format!("line {line}")), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}
