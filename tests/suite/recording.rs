//! The Rerun recording: it decodes, holds every sample on `sim_time` with the values of the
//! CSV files, draws the graph changing at the switches, is the same for the same run, and the
//! live sinks fail with clear messages.
#![cfg(feature = "rerun")]

use crate::util;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use rerun::external::re_log_types::StoreKind;
use rerun::{ChunkStore, ChunkStoreConfig, Scalars, TimelineName, Transform3D};

fn cohort(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cohort")).args(args).current_dir(util::root()).output().expect("cohort runs")
}

/// Runs the paper spec into a fresh folder and returns it.
fn run_paper(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cohort-recording-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = cohort(&["run", "specs/paper_section5.ron", "--no-figures", "-q", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    dir
}

fn paper_run() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| run_paper("a"))
}

/// The recording store of an .rrd file (its blueprint stores left out), and how many
/// blueprint stores it has.
fn recording(path: &Path) -> (ChunkStore, usize) {
    let mut file = std::fs::File::open(path).expect("the recording exists");
    let stores = ChunkStore::from_rrd_reader(&ChunkStoreConfig::DEFAULT, &mut file).expect("the recording decodes");
    let blueprints = stores.keys().filter(|id| id.kind() == StoreKind::Blueprint).count();
    let store = stores.into_iter().find(|(id, _)| id.kind() == StoreKind::Recording).expect("a recording store").1;
    (store, blueprints)
}

fn sim_time() -> TimelineName {
    TimelineName::from("sim_time")
}

/// (time in s, values) of every temporal row of an entity's component, sorted by time.
fn rows<T: Clone>(
    store: &ChunkStore,
    entity: &str,
    component: rerun::ComponentIdentifier,
    read: impl Fn(&rerun::log::Chunk) -> Vec<Vec<T>>,
) -> Vec<(f64, Vec<T>)> {
    let mut out = Vec::new();
    for chunk in store.iter_physical_chunks() {
        if chunk.entity_path().to_string() != entity
            || chunk.is_static()
            || !chunk.components().contains_component(component)
        {
            continue;
        }
        let times: Vec<f64> = chunk.iter_indices(&sim_time()).map(|(t, _)| t.as_i64() as f64 * 1e-9).collect();
        out.extend(times.into_iter().zip(read(chunk)));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

fn scalars(store: &ChunkStore, entity: &str) -> Vec<(f64, Vec<f64>)> {
    let c = Scalars::descriptor_scalars().component;
    rows(store, entity, c, |chunk| chunk.iter_slices::<f64>(c).map(|s| s.to_vec()).collect())
}

/// A time as whole milliseconds (the samples are 10 ms apart).
fn ms(t: f64) -> i64 {
    (t * 1000.0).round() as i64
}

/// agents.csv as (t in ms, agent) → column → value.
fn agents_csv(dir: &Path) -> BTreeMap<(i64, String), BTreeMap<String, f64>> {
    let mut reader = csv::Reader::from_path(dir.join("agents.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let mut out = BTreeMap::new();
    for r in reader.records() {
        let r = r.unwrap();
        let row =
            header.iter().zip(r.iter()).filter_map(|(h, v)| v.parse::<f64>().ok().map(|v| (h.clone(), v))).collect();
        out.insert((ms(r[0].parse().unwrap()), r[1].to_string()), row);
    }
    out
}

#[test]
fn the_recording_has_the_expected_entities_one_timeline_and_a_layout() {
    let (store, blueprints) = recording(&paper_run().join("recording.rrd"));
    assert_eq!(blueprints, 1, "the layout travels with the recording");
    let entities: BTreeSet<String> = store.iter_physical_chunks().map(|c| c.entity_path().to_string()).collect();
    let mut expected = vec![
        "/world",
        "/world/graph",
        "/world/trails",
        "/world/bearings",
        "/world/estimates",
        "/world/formation/slots",
        "/world/references",
        "/world/references/circle/path",
        "/plots/formation_error",
        "/plots/attitude/phi",
        "/plots/attitude/psi",
        "/plots/ranges/uav2",
        "/plots/ranges/auv5",
        "/plots/range_errors",
        "/plots/inputs/thrust",
        "/plots/inputs/tau_psi",
        "/plots/graph",
    ]
    .into_iter()
    .map(String::from)
    .collect::<Vec<_>>();
    for agent in ["uav1", "uav2", "uav3", "uav4", "auv5"] {
        expected.push(format!("/world/agents/{agent}"));
        expected.push(format!("/world/agents/{agent}/thrust"));
    }
    expected.push("/world/agents/uav1/body/boxes".into());
    expected.push("/world/agents/auv5/body/ellipsoids".into());
    for e in &expected {
        assert!(entities.contains(e), "missing {e}; the recording has {entities:?}");
    }
    for chunk in store.iter_physical_chunks().filter(|c| !c.is_static()) {
        let timelines: Vec<String> = chunk.timelines().keys().map(|t| t.to_string()).collect();
        assert_eq!(timelines, vec!["sim_time"], "{}: only sim_time, no log_time", chunk.entity_path());
    }
}

#[test]
fn poses_and_plots_hold_every_sample_with_the_csv_values() {
    let dir = paper_run();
    let (store, _) = recording(&dir.join("recording.rrd"));
    let csv = agents_csv(dir);
    let translation = Transform3D::descriptor_translation().component;
    for agent in ["uav3", "auv5"] {
        let poses = rows(&store, &format!("/world/agents/{agent}"), translation, |chunk| {
            chunk.iter_slices::<[f32; 3]>(translation).map(|s| s.to_vec()).collect()
        });
        assert_eq!(poses.len(), 2001, "{agent}: one pose per 10 ms sample, t = 0 and 20 s included");
        for (t, p) in &poses {
            let row = &csv[&(ms(*t), agent.to_string())];
            for (k, c) in ["x", "y", "z"].iter().enumerate() {
                assert!((p[0][k] as f64 - row[*c]).abs() < 1e-5 * (1.0 + row[*c].abs()), "{agent} {c} at {t}");
            }
        }
    }
    let errors = scalars(&store, "/plots/formation_error");
    assert_eq!(errors.len(), 2001);
    for (t, v) in errors.iter().step_by(97) {
        for (k, agent) in ["uav1", "uav2", "uav3", "uav4", "auv5"].iter().enumerate() {
            assert_eq!(v[k], csv[&(ms(*t), agent.to_string())]["formation_error"], "{agent} at {t}");
        }
    }
    // range errors against edges.csv
    let mut reader = csv::Reader::from_path(dir.join("edges.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (range, estimate) = (col("range"), col("range_estimate"));
    let at_10s: Vec<f64> = reader
        .records()
        .map(|r| r.unwrap())
        .filter(|r| &r[0] == "10")
        .map(|r| r[estimate].parse::<f64>().unwrap() - r[range].parse::<f64>().unwrap())
        .collect();
    let recorded = scalars(&store, "/plots/range_errors");
    let row = &recorded.iter().find(|(t, _)| (t - 10.0).abs() < 1e-9).unwrap().1;
    assert_eq!(row.len(), 13, "the first max_series = 12 of the 13 edges, then the largest of all 13");
    assert_eq!(at_10s.len(), 13, "edges.csv has the 13 edges at 10 s");
    for (a, b) in row.iter().zip(&at_10s).take(12) {
        assert!((a - b).abs() < 1e-15, "{a} vs {b}");
    }
    let largest = at_10s.iter().fold(0.0f64, |m, e| util::nan_max(m, e.abs()));
    assert!((row[12] - largest).abs() < 1e-15);
    // the active graph's index: G1..G4 every 5 s; G4 holds on [15, 20], the switch that falls on
    // the final time is not made
    let graph = scalars(&store, "/plots/graph");
    assert!(graph.len() >= 4, "the graph panel holds the four graphs: {} rows", graph.len());
    for (t, v) in &graph {
        let expected = ((t + 1e-9) / 5.0).floor().min(3.0);
        assert_eq!(v[0], expected, "graph at {t}");
    }
}

#[test]
fn the_graph_changes_exactly_at_the_switching_times() {
    let (store, _) = recording(&paper_run().join("recording.rrd"));
    let vectors = rerun::Arrows3D::descriptor_vectors().component;
    let graph = rows(&store, "/world/graph", vectors, |chunk| {
        chunk.iter_slices::<[f32; 3]>(vectors).map(|s| s.to_vec()).collect()
    });
    // every graph is a spanning tree on 5 agents (4 edges), plus the reference → uav1 while the
    // leader is far enough from the reference for an arrow to show
    assert!(graph.iter().all(|(_, arrows)| arrows.len() == 4 || arrows.len() == 5));
    assert_eq!(graph.iter().filter(|(t, _)| (t - 5.0).abs() < 1e-9).count(), 2, "drawn at the switch, and sampled");
    // at the switching time, the new graph is drawn: G2's uav4 receives from uav1 instead of uav3
    let before = &graph.iter().rev().find(|(t, _)| *t < 5.0 - 1e-9).unwrap().1;
    let at = &graph.iter().find(|(t, _)| (t - 5.0).abs() < 1e-9).unwrap().1;
    assert_ne!(before, at);
}

/// Every chunk of the recording store as (entity, static?, times, components), sorted.
type Content = Vec<(String, bool, Vec<i64>, Vec<(String, String)>)>;

fn content(path: &Path) -> Content {
    let (store, _) = recording(path);
    let mut out: Content = store
        .iter_physical_chunks()
        .map(|chunk| {
            let times = chunk.iter_indices(&sim_time()).map(|(t, _)| t.as_i64()).collect();
            let mut components: Vec<(String, String)> = chunk
                .components()
                .iter()
                .map(|(id, column)| (id.to_string(), format!("{:?}", column.list_array)))
                .collect();
            components.sort();
            (chunk.entity_path().to_string(), chunk.is_static(), times, components)
        })
        .collect();
    out.sort();
    out
}

#[test]
fn the_same_run_records_the_same_content() {
    let again = run_paper("b");
    let (a, b) = (content(&paper_run().join("recording.rrd")), content(&again.join("recording.rrd")));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(x == y, "{} differs between two runs", x.0);
    }
    std::fs::remove_dir_all(again).ok();
}

#[test]
fn spawning_without_a_viewer_installed_says_how_to_get_one() {
    let dir = std::env::temp_dir().join(format!("cohort-spawn-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_cohort"))
        .args(["run", "specs/paper_section5.ron", "--spawn", "--no-figures", "--out", dir.to_str().unwrap()])
        .current_dir(util::root())
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("cannot start the Rerun viewer") && stderr.contains("pip install rerun-sdk"), "{stderr}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn connecting_to_no_viewer_reports_that_nothing_was_delivered_and_keeps_the_files() {
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port(); // then free
    let dir = std::env::temp_dir().join(format!("cohort-connect-{}", std::process::id()));
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let out = cohort(&[
        "run",
        "specs/paper_section5.ron",
        "--no-figures",
        "-q",
        "--connect",
        &url,
        "--viewer-timeout",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("no Rerun viewer answered"), "{stderr}");
    assert!(recording(&dir.join("recording.rrd")).0.iter_physical_chunks().count() > 0, "the file is complete");
    assert!(std::fs::read_to_string(dir.join("agents.csv")).unwrap().lines().count() == 2001 * 5 + 1);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_thousand_agents_are_drawn_as_one_batch_with_aggregated_plots() {
    let dir = std::env::temp_dir().join(format!("cohort-swarm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("swarm1000.ron");
    std::fs::write(&spec, util::swarm_text(1000, 0.01, 0.3)).unwrap();
    let out =
        cohort(&["run", spec.to_str().unwrap(), "--no-figures", "-q", "--out", dir.join("run").to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (store, _) = recording(&dir.join("run/recording.rrd"));
    let entities: BTreeSet<String> = store.iter_physical_chunks().map(|c| c.entity_path().to_string()).collect();
    assert!(entities.contains("/world/swarm") && entities.contains("/world/swarm/headings"));
    assert!(!entities.iter().any(|e| e.starts_with("/world/agents/")), "no entity per agent");
    assert!(entities.len() < 60, "a bounded number of entities: {}", entities.len());
    let positions = rerun::Points3D::descriptor_positions().component;
    let swarm =
        rows(&store, "/world/swarm", positions, |c| c.iter_slices::<[f32; 3]>(positions).map(|s| s.to_vec()).collect());
    assert_eq!(swarm.len(), 31);
    assert!(swarm.iter().all(|(_, p)| p.len() == 1000));
    let errors = scalars(&store, "/plots/formation_error");
    assert_eq!(errors[0].1.len(), 14, "12 agents, then the maximum and the mean over all 1000");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_spec_chooses_its_panels_and_its_recording_rate() {
    let dir = std::env::temp_dir().join(format!("cohort-panels-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("panels.ron");
    let text = util::paper_variant(&[(
        "    report: (formation_tolerances",
        "    recording: (period: 0.05, panels: [Formation, Graph]),\n    report: (formation_tolerances",
    )]);
    std::fs::write(&spec, text).unwrap();
    let out =
        cohort(&["run", spec.to_str().unwrap(), "--no-figures", "-q", "--out", dir.join("run").to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (store, _) = recording(&dir.join("run/recording.rrd"));
    let entities: BTreeSet<String> = store.iter_physical_chunks().map(|c| c.entity_path().to_string()).collect();
    let plots: Vec<&String> = entities.iter().filter(|e| e.starts_with("/plots/")).collect();
    assert_eq!(plots, vec!["/plots/formation_error", "/plots/graph"]);
    assert_eq!(scalars(&store, "/plots/formation_error").len(), 401, "every 50 ms over 20 s");
    // the CSV files keep the spec's own sample period
    let rows = std::fs::read_to_string(dir.join("run/agents.csv")).unwrap().lines().count();
    assert_eq!(rows, 2001 * 5 + 1);
    std::fs::remove_dir_all(&dir).ok();
}
