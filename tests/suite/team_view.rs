//! The view of a team that travels (issue 27): six vehicles following waypoints in a two-layer
//! grid under range-limited graphs. The 3D view's camera sees every agent at every sample, every
//! agent has its series in the plots' legends, the graphs have names a person can read, and each
//! switch is logged with the edges it adds and removes, in the recording and in the summary.
//! A run that stops still draws its figures.
#![cfg(feature = "rerun")]

use crate::util;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use cohort::record::rerun::framing::{Bounds, Framing};
use nalgebra::Vector3;
use rerun::external::re_log_types::StoreKind;
use rerun::external::re_sdk_types::blueprint::archetypes::EyeControls3D;
use rerun::{ChunkStore, ChunkStoreConfig, SeriesLines, TextLog, TimelineName, Transform3D};

const AGENTS: [&str; 6] = ["q1", "q2", "q3", "a1", "a2", "h1"];

/// The issue's team, its vehicles those of `specs/parts/paper_vehicles.ron`: the leader q1
/// follows a route east then north, and the grid's slots lie east and north of it, so the team
/// ends beyond both its starting points and the route.
fn spec(templates: [&str; 6], duration: f64) -> String {
    let parts = util::root().join("specs/parts/paper_vehicles.ron");
    let starts = [
        "(-1.0, 1.0, 8.0)",
        "(4.0, 1.0, 8.0)",
        "(9.0, 0.0, 8.0)",
        "(0.0, 0.0, 3.0)",
        "(5.0, 0.0, 3.0)",
        "(10.0, 0.0, 3.0)",
    ];
    let agents: Vec<String> = (0..6)
        .map(|k| {
            let reference =
                if k == 0 { r#", reference: (name: "route", sensors: [{"RelativePosition": ()}])"# } else { "" };
            format!(
                r#"(name: "{}", template: "{}", initial: (position: {}){reference})"#,
                AGENTS[k], templates[k], starts[k]
            )
        })
        .collect();
    format!(
        r#"(
    name: "team",
    time: (step: 0.001, duration: {duration:?}, sample_period: 0.01),
    world: (gravity: (0.0, 0.0, -9.81)),
    report: (formation_tolerances: [0.1], range_tolerance: 0.05),
    include: ["{}"],
    references: {{
        "route": {{"Waypoints": (knots: [(0.0, (0.0, 0.0, 10.0)), (8.0, (6.0, 0.0, 10.0)), (16.0, (6.0, 6.0, 10.0)), (20.0, (6.0, 6.0, 10.0))])}},
    }},
    agents: [
        {}
    ],
    formation: {{"Grid": (columns: 3, spacing: (4.0, 4.0), per_layer: 3, layer_spacing: 5.0)}},
    topology: (schedule: {{"RangeLimited": (connect_range: 7.0, disconnect_range: 7.5)}}),
)"#,
        parts.display(),
        agents.join(",\n        ")
    )
}

fn cohort(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cohort")).args(args).current_dir(util::root()).output().expect("cohort runs")
}

/// Runs spec text into a fresh folder; returns the folder and the output.
fn run(tag: &str, text: &str, extra: &[&str]) -> (PathBuf, std::process::Output) {
    let dir = std::env::temp_dir().join(format!("cohort-team-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("team.ron");
    std::fs::write(&spec, text).unwrap();
    let out_dir = dir.join("run");
    let mut args = vec!["run", spec.to_str().unwrap(), "--out", out_dir.to_str().unwrap()];
    args.extend_from_slice(extra);
    let out = cohort(&args);
    (out_dir, out)
}

/// The team of the test: quadrotors everywhere, 20 s.
fn team_run() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let (dir, out) = run("quads", &spec(["quadrotor"; 6], 20.0), &["--no-figures", "-q"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        dir
    })
}

/// The stores of a recording: the recording's, and its blueprints.
fn stores(path: &Path) -> (ChunkStore, Vec<ChunkStore>) {
    let mut file = std::fs::File::open(path).expect("the recording exists");
    let stores = ChunkStore::from_rrd_reader(&ChunkStoreConfig::DEFAULT, &mut file).expect("the recording decodes");
    let mut recording = None;
    let mut blueprints = Vec::new();
    for (id, store) in stores {
        match id.kind() {
            StoreKind::Recording => recording = Some(store),
            StoreKind::Blueprint => blueprints.push(store),
        }
    }
    (recording.expect("a recording store"), blueprints)
}

/// The values of one component of an entity, over all its temporal rows, with their times (s).
fn rows<T: Clone>(
    store: &ChunkStore,
    entity: &str,
    component: rerun::ComponentIdentifier,
    read: impl Fn(&rerun::log::Chunk) -> Vec<Vec<T>>,
) -> Vec<(f64, Vec<T>)> {
    let timeline = TimelineName::from("sim_time");
    let mut out = Vec::new();
    for chunk in store.iter_physical_chunks() {
        if chunk.entity_path().to_string() != entity || !chunk.components().contains_component(component) {
            continue;
        }
        let times: Vec<f64> = if chunk.is_static() {
            vec![f64::NEG_INFINITY; chunk.num_rows()]
        } else {
            chunk.iter_indices(&timeline).map(|(t, _)| t.as_i64() as f64 * 1e-9).collect()
        };
        out.extend(times.into_iter().zip(read(chunk)));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// The camera the recording's blueprint sets.
fn camera(blueprint: &ChunkStore) -> Framing {
    let read = |component: rerun::ComponentIdentifier| -> Vector3<f64> {
        let chunk = blueprint
            .iter_physical_chunks()
            .find(|c| {
                c.entity_path().to_string().ends_with("/EyeControls3D") && c.components().contains_component(component)
            })
            .expect("the blueprint sets the 3D view's eye");
        let v = chunk.iter_slices::<[f32; 3]>(component).next().expect("a value")[0];
        Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64)
    };
    Framing {
        eye: read(EyeControls3D::descriptor_position().component),
        target: read(EyeControls3D::descriptor_look_target().component),
    }
}

/// "The camera's bounds contain every vehicle": every recorded position of every agent, over
/// the whole run, lies within the cone the camera keeps in sight; and the team did go beyond
/// its starting points and the route (what the camera was framed on before).
#[test]
fn the_camera_sees_every_agent_at_every_sample() {
    let dir = team_run();
    let (store, blueprints) = stores(&dir.join("recording.rrd"));
    assert_eq!(blueprints.len(), 1, "one layout, sent when the recording is finished");
    let framing = camera(&blueprints[0]);
    let translation = Transform3D::descriptor_translation().component;
    // the route's knots bound it (minimum-jerk segments between them)
    let mut start_and_route = Bounds::default();
    for p in [[0.0, 0.0, 10.0], [6.0, 0.0, 10.0], [6.0, 6.0, 10.0]] {
        start_and_route.add(&Vector3::from(p));
    }
    let mut beyond = 0;
    for agent in AGENTS {
        let poses = rows(&store, &format!("/world/agents/{agent}"), translation, |c| {
            c.iter_slices::<[f32; 3]>(translation).map(|s| s.to_vec()).collect()
        });
        assert_eq!(poses.len(), 2001, "{agent}");
        start_and_route.add(&to_f64(poses[0].1[0]));
        for (t, p) in &poses {
            let p = to_f64(p[0]);
            assert!(framing.sees(&p), "{agent} at {t} s at {p:?}: {} rad off the line of sight", framing.angle_to(&p));
        }
        let last = to_f64(poses.last().unwrap().1[0]);
        let outside = (0..3).any(|k| last[k] > start_and_route.hi[k] + 1.0 || last[k] < start_and_route.lo[k] - 1.0);
        beyond += usize::from(outside);
    }
    assert!(beyond >= 3, "{beyond} agents end more than 1 m beyond the starting points and the route");
}

fn to_f64(p: [f32; 3]) -> Vector3<f64> {
    Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64)
}

/// Every plot of agents names all six, and every one of those series has numbers.
#[test]
fn every_agent_is_in_the_legends() {
    let (store, _) = stores(&team_run().join("recording.rrd"));
    let names = SeriesLines::descriptor_names().component;
    let scalars = rerun::Scalars::descriptor_scalars().component;
    for plot in ["/plots/formation_error", "/plots/inputs/thrust", "/plots/attitude/phi"] {
        let legend = rows(&store, plot, names, |c| {
            c.iter_slices::<String>(names).map(|s| s.iter().map(|n| n.to_string()).collect()).collect()
        });
        let legend: Vec<String> = legend.into_iter().flat_map(|(_, n)| n).collect();
        for agent in AGENTS {
            assert!(
                legend.iter().any(|n| n == agent || n.starts_with(&format!("{agent} "))),
                "{plot}: {agent} missing from {legend:?}"
            );
        }
        let values = rows(&store, plot, scalars, |c| c.iter_slices::<f64>(scalars).map(|s| s.to_vec()).collect());
        let width = values[0].1.len();
        assert_eq!(width, legend.len(), "{plot}: one series per name");
        for k in 0..width {
            assert!(values.iter().any(|(_, v)| v[k].is_finite()), "{plot}: series {} has no number", legend[k]);
        }
    }
}

/// The graphs are `in range #k`; the summary lists each switch with the edges it adds and
/// removes, and the recording logs the same at the switching time.
#[test]
fn each_switch_is_named_and_lists_its_edges() {
    let dir = team_run();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let switches = json["summary"]["switches"].as_array().expect("switches");
    assert!(!switches.is_empty(), "the team's graph changes as it travels");
    // each switch's edge count is the previous one's plus what it adds, less what it removes
    let mut previous: Option<u64> = None;
    for s in switches {
        let name = s["graph"].as_str().unwrap();
        assert!(name.starts_with("in range #") && !name.contains('@'), "{name}");
        let list = |k: &str| -> Vec<String> {
            s[k].as_array().unwrap().iter().map(|e| e.as_str().unwrap().to_string()).collect()
        };
        let (added, removed) = (list("added"), list("removed"));
        assert_eq!(
            (added.len(), removed.len()),
            (s["added_count"].as_u64().unwrap() as usize, s["removed_count"].as_u64().unwrap() as usize)
        );
        assert!(added.iter().all(|e| !removed.contains(e)), "{name}");
        for e in added.iter().chain(&removed) {
            let (from, to) = e.split_once('→').unwrap();
            assert!(AGENTS.contains(&from) && AGENTS.contains(&to) && from != to, "{e}");
        }
        let edges = s["edges"].as_u64().unwrap();
        if let Some(before) = previous {
            assert_eq!(edges + removed.len() as u64, before + added.len() as u64, "{name}");
        }
        previous = Some(edges);
    }
    // the recording's log: one entry per switch, at its time, with the same edits
    let (store, _) = stores(&dir.join("recording.rrd"));
    let text = TextLog::descriptor_text().component;
    let log = rows(&store, "/log/switches", text, |c| {
        c.iter_slices::<String>(text).map(|s| s.iter().map(|n| n.to_string()).collect()).collect()
    });
    assert_eq!(log.len(), switches.len());
    for ((t, line), s) in log.iter().zip(switches) {
        let at = s["t"].as_f64().unwrap();
        assert!((t - at).abs() < 1e-6, "{t} vs {at}");
        let added = s["added"].as_array().unwrap();
        let first = added.first().or(s["removed"].as_array().unwrap().first()).and_then(|e| e.as_str()).unwrap_or("");
        assert!(line[0].starts_with(&format!("t = {at:.2} s: ")) && line[0].contains(first), "{line:?}");
    }
    // agents.csv names the same graphs
    let csv = std::fs::read_to_string(dir.join("agents.csv")).unwrap();
    let graphs: BTreeSet<&str> = csv.lines().skip(1).filter_map(|l| l.split(',').nth(2)).collect();
    assert!(graphs.iter().all(|g| g.starts_with("in range #")), "{graphs:?}");
}

/// A run that stops (an AUV reaches the pitch singularity) still draws its figures, from what it
/// recorded, and says so.
#[test]
fn a_run_that_stops_draws_its_figures() {
    let templates = ["quadrotor", "quadrotor", "quadrotor", "auv", "auv", "auv"];
    let (dir, out) = run("stops", &spec(templates, 20.0), &["--no-rrd"]);
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(stderr.contains("singularity"), "{stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "diverged");
    let t = json["last_sample_t"].as_f64().unwrap();
    assert!(t > 1.0 && t < 20.0, "stopped at {t}");
    assert!(stdout.contains(&format!("drew 5 figures of the run up to {t:.3} s in ")), "{stdout}");
    for figure in ["fig4_paths.png", "fig5_errors.png", "fig6_euler.png", "fig7_ranges.png", "fig8_inputs.png"] {
        let bytes = std::fs::metadata(dir.join("figures").join(figure)).map(|m| m.len()).unwrap_or(0);
        assert!(bytes > 10_000, "{figure}: {bytes} bytes");
    }
}
