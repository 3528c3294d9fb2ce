//! Today's paper run against reference trajectories from a build known to be right
//! (`tests/reference/`, see its README): positions, Euler angles and range estimates of the paper
//! scenario under both observer policies, every 10 ms, to 1e-9 m and 1e-9 rad.
//!
//! A change that moves them must say why in its commit and write them again on purpose:
//! `COHORT_UPDATE_REFERENCES=1 cargo test --release --test suite reference_trajectories::`.

use crate::util;

use std::path::PathBuf;

use util::reference::Trajectory;

/// How far today's run may be from the reference, in metres and radians.
const TOLERANCE: f64 = 1e-9;
/// The rounding of the stored numbers (half of it at most), far below the tolerance.
const QUANTUM: f64 = 1e-12;

fn reference_path(name: &str) -> PathBuf {
    util::root().join("tests/reference").join(format!("{name}.traj.gz"))
}

/// Compares the run of `text` with the reference `name`, or writes it when asked to.
fn check(name: &str, text: &str) {
    let trace = util::run_text(text);
    let today = Trajectory::of(&trace);
    assert_eq!(today.samples(), 2001, "{name}: the run covers 20 s every 10 ms");
    for (n, s) in today.names.iter().zip(&today.series) {
        assert!(s.iter().all(|v| v.is_finite()), "{name}: {n} is not finite everywhere");
    }
    let path = reference_path(name);
    if std::env::var_os("COHORT_UPDATE_REFERENCES").is_some() {
        today.write(&path, QUANTUM).expect("the reference is written");
        println!("wrote {}", path.display());
    }
    let reference = Trajectory::read(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    if let Some(difference) = today.first_difference(&reference, TOLERANCE) {
        panic!(
            "{name} moved from its reference {}: {difference}. If the change is meant, write the \
             references again (COHORT_UPDATE_REFERENCES=1) and say why in the commit.",
            path.display()
        );
    }
}

#[test]
fn the_paper_run_matches_its_reference() {
    check("paper_run_policy", &util::paper_text());
}

#[test]
fn the_paper_run_under_the_freeze_policy_matches_its_reference() {
    check("paper_freeze_policy", &util::paper_variant(&[("inactive_edges: Run", "inactive_edges: Freeze")]));
}

#[test]
fn the_format_keeps_every_number_to_half_a_quantum() {
    let t: Vec<f64> = (0..500).map(|k| k as f64 * 0.01).collect();
    let smooth: Vec<f64> = t.iter().map(|t| 3.0 * (1.3 * t).sin() - 7.25).collect();
    let jumps: Vec<f64> = t.iter().map(|t| if *t < 2.0 { 1e6 } else { -4.0e-7 }).collect();
    let traj = Trajectory { names: vec!["t".into(), "smooth".into(), "jumps".into()], series: vec![t, smooth, jumps] };
    let path = std::env::temp_dir().join(format!("cohort-reference-{}.traj.gz", std::process::id()));
    traj.write(&path, QUANTUM).unwrap();
    let back = Trajectory::read(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(back.names, traj.names);
    for (a, b) in traj.series.iter().zip(&back.series) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 0.5 * QUANTUM * (1.0 + 1e-3) + x.abs() * f64::EPSILON, "{x} came back as {y}");
        }
    }
    // and a difference is found where it is, first in time
    let mut moved = back.clone();
    moved.series[1][300] += 2e-9;
    moved.series[2][400] += 5e-9;
    let found = moved.first_difference(&back, TOLERANCE).expect("a difference");
    assert!(found.starts_with("at sample 300 (t = 3 s): smooth"), "{found}");
}
