//! The README's main command: `cohort run specs/paper_section5.ron` writes the time histories
//! and the summary, and prints the summary.

use crate::util;

use std::process::Command;

#[test]
fn the_paper_run_writes_its_csv_files_and_summary() {
    let out_dir = std::env::temp_dir().join(format!("cohort-cli-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_cohort"))
        .args(["run", "specs/paper_section5.ron", "--out"])
        .arg(&out_dir)
        .current_dir(util::root())
        .output()
        .expect("cohort runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("every formation error < 0.01 m after"), "{stdout}");

    let mut agents = csv::Reader::from_path(out_dir.join("agents.csv")).unwrap();
    let header: Vec<String> = agents.headers().unwrap().iter().map(String::from).collect();
    for column in [
        "t",
        "agent",
        "x",
        "y",
        "z",
        "vx",
        "vy",
        "vz",
        "phi",
        "theta",
        "psi",
        "thrust",
        "tau_phi",
        "tau_theta",
        "tau_psi",
        "formation_error",
    ] {
        assert!(header.iter().any(|h| h == column), "agents.csv has `{column}`: {header:?}");
    }
    let rows: Vec<csv::StringRecord> = agents.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 2001 * 5, "one row per sample per agent, t = 0 and t = 20 included");
    assert_eq!((&rows[0][0], &rows[0][1]), ("0", "uav1"));
    assert_eq!((&rows[rows.len() - 1][0], &rows[rows.len() - 1][1]), ("20", "auv5"));
    // every number is a finite number (an empty cell is an absent value); "-inf" and "inf" and
    // "NaN" all fail to be finite
    let text_columns = ["agent", "graph"];
    for r in &rows {
        for (h, c) in header.iter().zip(r.iter()) {
            if !text_columns.contains(&h.as_str()) && !c.is_empty() {
                let v: f64 = c.parse().unwrap_or_else(|_| panic!("`{h}` holds `{c}`, not a number"));
                assert!(v.is_finite(), "`{h}` holds {c} at t = {}", &r[0]);
            }
        }
    }
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let value = |r: &csv::StringRecord, name: &str| -> f64 { r[column(name)].parse().unwrap() };
    // the values are the run's: uav1 starts at (−1, 1.5, 7) m (SCENARIO.md), and every agent ends
    // within 1 cm of its slot
    assert_eq!([value(&rows[0], "x"), value(&rows[0], "y"), value(&rows[0], "z")], [-1.0, 1.5, 7.0]);
    let last: Vec<&csv::StringRecord> = rows.iter().filter(|r| &r[0] == "20").collect();
    assert_eq!(last.len(), 5);
    for r in &last {
        let e = value(r, "formation_error");
        assert!(e > 0.0 && e < 0.01, "{} ends {e} m from its slot", &r[1]);
    }

    let mut edges = csv::Reader::from_path(out_dir.join("edges.csv")).unwrap();
    let header: Vec<String> = edges.headers().unwrap().iter().map(String::from).collect();
    for column in ["t", "agent", "neighbor", "active", "range", "range_estimate"] {
        assert!(header.iter().any(|h| h == column), "edges.csv has `{column}`");
    }
    let edge_rows: Vec<csv::StringRecord> = edges.records().map(|r| r.unwrap()).collect();
    assert_eq!(edge_rows.len(), 2001 * 13);
    let at = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (range, estimate) = (at("range"), at("range_estimate"));
    let number = |r: &csv::StringRecord, k: usize| -> f64 {
        let v: f64 = r[k].parse().unwrap_or_else(|_| panic!("`{}` is not a number", &r[k]));
        assert!(v.is_finite(), "a range or estimate is {v}");
        v
    };
    // the ranges are of the paper's pyramid (edge lengths 5 to 15.8 m, held within centimetres at
    // the end), and the largest error over all 13 edges at 20 s is the summary's
    let mut final_error: f64 = 0.0;
    for r in &edge_rows {
        let (true_range, estimated) = (number(r, range), number(r, estimate));
        assert!((1.0..30.0).contains(&true_range), "a range of {true_range} m at t = {}", &r[0]);
        if &r[0] == "20" {
            assert!((4.9..16.0).contains(&true_range), "a range of {true_range} m at 20 s");
            final_error = util::nan_max(final_error, (estimated - true_range).abs());
        }
    }

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap()).unwrap();
    let s = &summary["summary"];
    assert_eq!(s["samples"], 2001);
    assert_eq!(s["formation"][0]["tolerance"], 0.05);
    // the README's 7.06 s and 8.96 s (the paper: "about 6 s"), within 0.05 s
    let settled = [s["formation"][0]["after"].as_f64().unwrap(), s["formation"][1]["after"].as_f64().unwrap()];
    assert!((settled[0] - 7.06).abs() < 0.05 && (settled[1] - 8.96).abs() < 0.05, "settled after {settled:?} s");
    // switches at 5, 10 and 15 s; the one at 20 s, the final time, is not made (G4 holds on [15, 20])
    let switches: Vec<f64> =
        s["range"]["after_switches"].as_array().unwrap().iter().map(|w| w["t"].as_f64().unwrap()).collect();
    assert_eq!(switches, [5.0, 10.0, 15.0]);
    let summary_final = s["range"]["final_max_error_all_edges"].as_f64().unwrap();
    assert!(summary_final < 1e-6, "{summary_final}");
    assert!(
        summary_final > 0.0 && (summary_final - final_error).abs() <= 1e-12 * final_error,
        "the summary's final range error {summary_final} is edges.csv's {final_error}"
    );
    assert_eq!(s["range"]["final_edges_above_tolerance"].as_array().unwrap().len(), 0);
    assert_eq!(s["agents"].as_array().unwrap().len(), 5);
    // uav1's first demand, at t = 0, is its largest (the README's 16.092 N)
    let peak = s["agents"][0]["peak_inputs"]["thrust"].as_f64().unwrap();
    assert!((peak - 16.092).abs() < 1e-3, "uav1's peak thrust {peak} N");
    assert!(s["wall_time_s"].as_f64().unwrap() > 0.0);

    // the paper-style figures, drawn at the end of the run and again by `cohort plot`
    for name in ["fig4_paths", "fig5_errors", "fig6_euler", "fig7_ranges", "fig8_inputs"] {
        let png = std::fs::read(out_dir.join(format!("figures/{name}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{name}");
        assert!(png.len() > 50_000, "{name} has content: {} bytes", png.len());
    }
    let plot = Command::new(env!("CARGO_BIN_EXE_cohort")).arg("plot").arg(&out_dir).output().unwrap();
    assert!(plot.status.success());
    assert_eq!(String::from_utf8_lossy(&plot.stdout).lines().count(), 5);
    std::fs::remove_dir_all(&out_dir).ok();
}

#[test]
fn plotting_a_folder_that_is_not_a_run_says_so() {
    let out =
        Command::new(env!("CARGO_BIN_EXE_cohort")).args(["plot", "specs"]).current_dir(util::root()).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr.contains("specs/agents.csv"), "{stderr}");
}

#[test]
fn a_run_that_diverges_stops_with_exit_code_1_and_keeps_its_samples() {
    // a thousandfold λ_1 makes (46) explode within a few steps
    let text = util::paper_variant(&[("lambda_1: 3.0, k_3: 20.0", "lambda_1: 3000.0, k_3: 20.0")]);
    let dir = std::env::temp_dir().join(format!("cohort-diverge-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("diverging.ron");
    std::fs::write(&spec, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cohort"))
        .args(["run", spec.to_str().unwrap(), "--out", dir.join("run").to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("became NaN") && stderr.contains("agent `"), "{stderr}");
    let agents = std::fs::read_to_string(dir.join("run/agents.csv")).unwrap();
    let rows: Vec<&str> = agents.lines().skip(1).collect();
    assert!(rows.len() >= 5 && rows.len().is_multiple_of(5), "whole samples were kept: {} rows", rows.len());
    assert!(!agents.contains("NaN") && !agents.contains("inf"), "no non-finite number was written");
    std::fs::remove_dir_all(&dir).ok();
}
