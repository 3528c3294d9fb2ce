//! The promises of `docs/reliability.md` that the bad-spec corpus does not hold: interrupts,
//! failed runs, run folders, bounds, run estimates, leaderless networks.

use crate::util;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

fn cohort(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cohort")).args(args).current_dir(util::root()).output().expect("cohort runs")
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cohort-reliability-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary.json")).expect("json")
}

/// The rows of a CSV file, each split into its fields.
fn rows(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).expect("the csv");
    assert!(text.ends_with('\n'), "{} ends with a complete row", path.display());
    text.lines().map(|l| l.split(',').map(str::to_string).collect()).collect()
}

#[test]
fn ctrl_c_stops_at_a_step_with_complete_rows_a_summary_and_exit_code_130() {
    let dir = scratch("interrupt");
    let out = dir.join("run");
    let child = Command::new(env!("CARGO_BIN_EXE_cohort"))
        .args(["run", "specs/paper_section5.ron", "--no-figures", "-q", "--out", out.to_str().unwrap()])
        .current_dir(util::root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cohort starts");
    // interrupt once the run has written its first rows
    let csv = out.join("agents.csv");
    for _ in 0..600 {
        if std::fs::metadata(&csv).is_ok_and(|m| m.len() > 4096) {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    // SAFETY: sending a signal to our own child process.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let output = child.wait_with_output().expect("cohort ends");
    let stderr = String::from_utf8_lossy(&output.stderr);
    let s = summary(&out);
    if s["status"] == "ok" {
        // the machine finished the 20 s run before the signal arrived: nothing to check
        assert_eq!(output.status.code(), Some(0), "{stderr}");
        return;
    }
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted at t = "), "{stderr}");
    assert!(stderr.contains(out.to_str().unwrap()), "says where the files are: {stderr}");
    assert_eq!(s["status"], "interrupted");
    let reached = s["t_reached"].as_f64().expect("t_reached");
    assert!(reached > 0.0 && reached < 20.0, "{reached}");
    assert_eq!(s["last_sample_t"].as_f64(), Some(reached), "the last sample is taken where the run stopped");
    for file in ["agents.csv", "edges.csv"] {
        let r = rows(&out.join(file));
        let width = r[0].len();
        assert!(r.iter().all(|row| row.len() == width), "{file}: every row is complete");
        let last_t: f64 = r.last().unwrap()[0].parse().unwrap();
        assert!((last_t - reached).abs() < 1e-9, "{file} ends at {last_t}, the run at {reached}");
    }
    #[cfg(feature = "rerun")]
    {
        // the recording was closed: it decodes, and its last pose is at the stop
        let last = last_recorded_time(&out.join("recording.rrd"));
        assert!((last - reached).abs() < 1e-6, "the recording ends at {last}, the run at {reached}");
    }
    // 5 agents per sample, samples every 10 ms, at t = 0 and at the stop
    let samples = (rows(&csv).len() - 1) / 5;
    let q = reached / 0.01;
    let on_grid = (q + 1e-6).floor();
    assert_eq!(samples, on_grid as usize + 1 + usize::from(q - on_grid > 1e-6));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_diverging_run_writes_its_summary_with_status_error_and_time() {
    let dir = scratch("diverge");
    // an unstable chain (A(alpha) not Hurwitz, accepted with `unchecked_gains`) grows as e^{4.6 t}
    let text = std::fs::read_to_string(util::root().join("specs/integrator_chains.ron"))
        .unwrap()
        .replace("alpha: [4.0, 4.0], k: [9.0, 6.0]", "alpha: [-40.0, 4.0], k: [9.0, 6.0], unchecked_gains: true");
    let spec = dir.join("unstable.ron");
    std::fs::write(&spec, text).unwrap();
    let out =
        cohort(&["run", spec.to_str().unwrap(), "--no-figures", "-q", "--out", dir.join("run").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("beyond its bound") && stderr.contains("`bounds`"), "{stderr}");
    let s = summary(&dir.join("run"));
    assert_eq!(s["status"], "diverged");
    assert!(s["error"].as_str().unwrap().contains("beyond its bound"));
    let t = s["t_reached"].as_f64().unwrap();
    // where e^{4.6 t} crosses the bound: measured 2.26 s, bound ±0.05 s
    assert!(t > 0.0 && t < 20.0 && (t - 2.26).abs() < 0.05, "stopped at {t}");
    assert!(s["summary"]["agents"].as_array().is_some_and(|a| a.len() == 6), "what was recorded is summarised");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_run_folder_is_replaced_by_its_own_spec_and_refused_to_another_unless_forced() {
    let dir = scratch("folder");
    let out = dir.join("run");
    let out_s = out.to_str().unwrap();
    let run = |spec: &str, extra: &[&str]| {
        let mut args = vec!["run", spec, "--no-figures", "-q", "--out", out_s];
        args.extend_from_slice(extra);
        cohort(&args)
    };
    assert!(run("specs/integrator_chains.ron", &[]).status.success());
    // a leftover of an older run of the same spec is removed, a foreign file kept
    std::fs::create_dir_all(out.join("figures")).unwrap();
    std::fs::write(out.join("figures/fig4_paths.png"), b"old").unwrap();
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    assert!(run("specs/integrator_chains.ron", &[]).status.success());
    assert!(!out.join("figures").exists(), "the old run's figures are gone");
    assert!(out.join("notes.txt").exists(), "a file cohort does not write is kept");

    let refused = run("specs/mixed_thrust_axes.ron", &[]);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1));
    assert!(
        stderr.contains("holds a run of") && stderr.contains("integrator_chains.ron") && stderr.contains("--force"),
        "{stderr}"
    );
    assert!(run("specs/mixed_thrust_axes.ron", &["--force"]).status.success());
    assert!(summary(&out)["spec"].as_str().unwrap().ends_with("mixed_thrust_axes.ron"));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn check_shows_the_estimate_and_refuses_a_run_beyond_the_limits_unless_told() {
    let paper = cohort(&["check", "specs/paper_section5.ron"]);
    let text = String::from_utf8_lossy(&paper.stdout);
    // 20000 grid steps + 2002 samples (+ 2002 recording samples with the Rerun feature) + 4 switches
    let steps = if cfg!(feature = "rerun") { 24008 } else { 22006 };
    assert!(
        text.contains(&format!("estimate: {steps} steps ({} agent-steps), 2002 samples, 4 switches", 5 * steps)),
        "{text}"
    );

    let dir = scratch("limits");
    let spec = dir.join("long.ron");
    let long = util::paper_text().replace("duration: 20.0", "duration: 1e6");
    std::fs::write(&spec, long).unwrap();
    let refused = cohort(&["check", spec.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("1.0e8 samples (limit 1.0e7)") && stderr.contains("--no-limits"), "{stderr}");
    let allowed = cohort(&["check", spec.to_str().unwrap(), "--no-limits"]);
    assert!(allowed.status.success(), "{}", String::from_utf8_lossy(&allowed.stderr));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_leaderless_network_is_said_to_be_one_and_its_graphs_roots_are_named() {
    let dir = scratch("leaderless");
    let text = std::fs::read_to_string(util::root().join("specs/integrator_chains.ron"))
        .unwrap()
        .replace(",\n         reference: (name: \"helix\"))", ")");
    assert!(!text.contains("reference: (name"));
    let spec = dir.join("leaderless.ron");
    std::fs::write(&spec, text).unwrap();
    let out = cohort(&["check", spec.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(stdout.contains("no agent follows a reference: a leaderless formation"), "{stdout}");
    assert!(stdout.contains("a spanning tree rooted at c0") && !stdout.contains("from the leaders"), "{stdout}");
    std::fs::remove_dir_all(dir).ok();
}

/// The largest `sim_time` (s) of a recording's data; it must decode.
#[cfg(feature = "rerun")]
fn last_recorded_time(path: &Path) -> f64 {
    use rerun::external::re_log_types::StoreKind;
    let mut file = std::fs::File::open(path).expect("the recording exists");
    let stores = rerun::ChunkStore::from_rrd_reader(&rerun::ChunkStoreConfig::DEFAULT, &mut file)
        .expect("an interrupted run's recording decodes");
    let (_, store) = stores.into_iter().find(|(id, _)| id.kind() == StoreKind::Recording).expect("a recording");
    let timeline = rerun::TimelineName::from("sim_time");
    store
        .iter_physical_chunks()
        .flat_map(|c| c.iter_indices(&timeline).map(|(t, _)| t.as_i64()).collect::<Vec<_>>())
        .max()
        .expect("data on sim_time") as f64
        * 1e-9
}

#[cfg(feature = "rerun")]
#[test]
fn the_recording_id_comes_from_the_spec_and_seed_or_the_option() {
    use rerun::external::re_log_types::StoreKind;
    let dir = scratch("recording-id");
    let id_of = |spec: &str, tag: &str, extra: &[&str]| {
        let out = dir.join(tag);
        let mut args = vec!["run", spec, "--no-figures", "-q", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let run = cohort(&args);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let mut file = std::fs::File::open(out.join("recording.rrd")).unwrap();
        let stores = rerun::ChunkStore::from_rrd_reader(&rerun::ChunkStoreConfig::DEFAULT, &mut file).unwrap();
        let id = stores.keys().find(|id| id.kind() == StoreKind::Recording).unwrap().recording_id().to_string();
        (id, std::fs::read(out.join("agents.csv")).unwrap())
    };
    let (a, csv_a) = id_of("specs/integrator_chains.ron", "a", &[]);
    let (b, csv_b) = id_of("specs/integrator_chains.ron", "b", &[]);
    assert_eq!(a, b, "one spec, one id");
    assert!(a.starts_with("cohort-integrator_chains-"), "{a}");
    assert_eq!(csv_a, csv_b, "the same bytes");
    let (c, _) = id_of("specs/mixed_thrust_axes.ron", "c", &[]);
    assert_ne!(a, c);
    let (d, _) = id_of("specs/integrator_chains.ron", "d", &["--recording-id", "mine"]);
    assert_eq!(d, "mine");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_blow_up_is_traced_to_the_part_and_signal_where_it_began() {
    // 0.35 s steps are far too long for the attitude loops; with every bound lifted the run
    // goes on until a number is not finite. Which agent's number comes first depends on the last
    // bits of a run gone wild (it moved when cohort's own sine replaced glibc's); this step is
    // one where it is not the agent where the NaN began, the case a trace is for
    let dir = scratch("blow-up");
    let text = util::paper_text()
        .replace(
            "time: (step: 0.001, duration: 20.0, sample_period: 0.01)",
            "time: (step: 0.35, duration: 3.0, sample_period: 0.35)",
        )
        .replacen(
            "    topology: (",
            "    bounds: (position: inf, speed: inf, signal: inf, stop_at_euler_singularity: false),\n    topology: (",
            1,
        );
    let spec = dir.join("blow_up.ron");
    std::fs::write(&spec, text).unwrap();
    let out =
        cohort(&["run", spec.to_str().unwrap(), "-q", "--no-figures", "--out", dir.join("run").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    // the state's first non-finite number is uav2's, but the NaN came from auv5's inner loop
    assert!(stderr.contains("at t = 1.05 s, agent `uav2`, plant state `body_velocity_x`"), "{stderr}");
    assert!(
        stderr.contains("where it began: RK4 stage 2 of the step from t = 0.7 s: signal `actuation` of agent `auv5`, written by its inner_loop, became NaN"),
        "{stderr}"
    );
    std::fs::remove_dir_all(dir).ok();
}
