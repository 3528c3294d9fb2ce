//! Recording a run for the Rerun viewer: a 3D view of the network and the time series of its
//! errors, estimates and inputs, on one timeline, `sim_time`.
//!
//! # Entities
//!
//! | path | what |
//! |---|---|
//! | `/world` | view coordinates, z up |
//! | `/world/references/<name>/path` | a reference's whole path (static) |
//! | `/world/references` | the references' positions |
//! | `/world/formation/slots` | the desired slots, reference + p_i (wireframe cubes) |
//! | `/world/agents/<name>` | the agent's pose (translation and attitude) and body axes |
//! | `/world/agents/<name>/body/*` | its shapes, in the body frame (static) |
//! | `/world/agents/<name>/<arrow>` | arrows that follow its signals (its thrust) |
//! | `/world/swarm` | all agents as one batch, above `max_agent_entities` agents |
//! | `/world/trails` | one strip per agent over the last `trail.length` seconds |
//! | `/world/graph` | the active graph's edges, sender to receiver |
//! | `/world/bearings` | the bearings measured on active edges, as rays from the receiver |
//! | `/world/estimates`, `/world/estimate_errors` | where each receiver's observer puts its neighbour, joined to the true position |
//! | `/plots/...` | the time series of the layout's panels |
//! | `/log/switches` | a text entry at each switch of the graph: `t = 9.26 s: +q2→q3, −a1→q1` |
//!
//! # Layout
//! The blueprint (`blueprint.rs`) is sent when the recording is finished, with a camera that
//! frames every agent's position over the whole run and the references' paths
//! ([`framing`]); a live viewer also gets one at the start, framed on the starting points, the
//! references' paths and the formation's slots along them. A file holds one blueprint.
//!
//! # Scale
//! Everything is batched: one entity per agent for its pose (a handful per agent in all), one
//! entity for all edges, all bearings, all trails, one entity per plot with one series per
//! agent. Above `max_agent_entities` agents the 3D view draws all agents as one batch of
//! points with heading arrows, trails are drawn for at most `max_series` agents and bearings and
//! estimates are left out; plots show the first `max_series` agents or edges and, above that, the
//! maximum and the mean over all of them.
//!
//! Values are buffered and sent with `send_columns` in chunks of at most `CHUNK_ROWS` samples
//! (and every 0.2 s of wall time when a viewer is watching live), so the viewer receives a
//! few large chunks rather than many small messages.
//!
//! # Reproducibility
//! The wall-clock `log_time` timeline is off and the recording id is derived from the run's
//! name, so a run gives the same recording every time: the same entities, times and values
//! (`rerun rrd compare` reports two files equal). The files are not byte for byte equal: rerun
//! 0.36 gives every row a random id and writes its file footer from hash maps.

mod blueprint;
pub mod framing;
mod plots;
mod scene;
mod uncertainty;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use rerun::{RecordingStream, TimeColumn};

use super::Recorder;
use super::switch_summary::SwitchTally;
use crate::error::RecordError;
use crate::run::RunView;
use crate::spec::RecordingSpec;

/// The most samples buffered before they are sent.
const CHUNK_ROWS: usize = 250;

/// Where a recording goes.
#[derive(Clone, Debug, PartialEq)]
pub enum RerunSink {
    /// An `.rrd` file.
    File(PathBuf),
    /// A viewer started by the recorder (`rerun` must be on the `PATH`).
    Spawn,
    /// A running viewer (or server) at this gRPC URL.
    Connect(String),
}

/// The default URL of a local viewer.
pub const DEFAULT_URL: &str = rerun::DEFAULT_CONNECT_URL;

/// Records a run for the Rerun viewer.
pub struct RerunRecorder {
    rec: Option<RecordingStream>,
    spec: RecordingSpec,
    name: String,
    duration: f64,
    live: bool,
    scene: scene::Scene,
    plots: plots::Plots,
    times: Vec<f64>,
    last_send: Instant,
    flush_timeout: Duration,
    switches: SwitchTally,
    /// The camera of the layout sent when the recording was finished.
    framing: Option<framing::Framing>,
}

fn rerun_error(e: impl std::fmt::Display) -> RecordError {
    RecordError::Other(format!("rerun: {e}"))
}

impl RerunRecorder {
    /// A recorder of the run `name` lasting `duration` seconds, into the given sinks.
    pub fn new(name: &str, duration: f64, spec: &RecordingSpec, sinks: &[RerunSink]) -> Result<Self, RecordError> {
        Self::with_id(name, &format!("cohort-{name}"), duration, spec, sinks)
    }

    /// As [`new`](RerunRecorder::new), with the recording id the viewer knows the run by (two
    /// recordings with one id merge in the viewer).
    pub fn with_id(
        name: &str,
        recording_id: &str,
        duration: f64,
        spec: &RecordingSpec,
        sinks: &[RerunSink],
    ) -> Result<Self, RecordError> {
        use rerun::sink::{FileSink, GrpcSink, LogSink};
        let mut boxed: Vec<Box<dyn LogSink>> = Vec::new();
        let mut live = false;
        for sink in sinks {
            match sink {
                RerunSink::File(path) => {
                    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                        std::fs::create_dir_all(dir)
                            .map_err(|source| RecordError::Io { path: dir.to_path_buf(), source })?;
                    }
                    let file =
                        FileSink::new(path).map_err(|e| RecordError::Other(format!("{}: {e}", path.display())))?;
                    boxed.push(Box::new(file));
                }
                RerunSink::Spawn => {
                    rerun::spawn(&rerun::SpawnOptions::default()).map_err(|e| {
                        RecordError::Other(format!(
                            "cannot start the Rerun viewer: {e}\n(install it with `pip install rerun-sdk==0.36.3`, or record to a file and open it later)"
                        ))
                    })?;
                    boxed.push(Box::new(GrpcSink::new(proxy_uri(DEFAULT_URL)?)));
                    live = true;
                }
                RerunSink::Connect(url) => {
                    boxed.push(Box::new(GrpcSink::new(proxy_uri(url)?)));
                    live = true;
                }
            }
        }
        let rec = rerun::RecordingStreamBuilder::new("cohort")
            .recording_id(recording_id)
            .set_sinks(boxed)
            .map_err(rerun_error)?;
        rec.set_log_time_enabled(false);
        Ok(RerunRecorder {
            rec: Some(rec),
            spec: spec.clone(),
            name: name.to_string(),
            duration,
            live,
            scene: scene::Scene::default(),
            plots: plots::Plots::default(),
            times: Vec::new(),
            last_send: Instant::now(),
            flush_timeout: Duration::from_secs(10),
            switches: SwitchTally::default(),
            framing: None,
        })
    }

    /// The camera of the layout, once the recording is finished.
    pub fn framing(&self) -> Option<framing::Framing> {
        self.framing
    }

    /// How long to wait at the end for a live viewer to take the data (default 10 s).
    pub fn with_flush_timeout(mut self, timeout: Duration) -> Self {
        self.flush_timeout = timeout;
        self
    }

    fn rec(&self) -> Result<&RecordingStream, RecordError> {
        self.rec.as_ref().ok_or_else(|| RecordError::Other("the recording is closed".into()))
    }

    /// Sends what is buffered.
    fn send(&mut self) -> Result<(), RecordError> {
        let Some(rec) = self.rec.as_ref() else { return Ok(()) };
        if !self.times.is_empty() {
            let time = || TimeColumn::new_duration_secs("sim_time", self.times.iter().copied());
            self.scene.send(rec, &time).map_err(rerun_error)?;
            self.plots.send(rec, &time).map_err(rerun_error)?;
            self.times.clear();
        }
        self.scene.send_trails(rec).map_err(rerun_error)?;
        self.last_send = Instant::now();
        Ok(())
    }
}

fn proxy_uri(url: &str) -> Result<rerun::external::re_uri::ProxyUri, RecordError> {
    url.parse()
        .map_err(|e| RecordError::Other(format!("`{url}` is not a Rerun gRPC URL ({e}); for instance {DEFAULT_URL}")))
}

impl Recorder for RerunRecorder {
    fn period(&self) -> Option<f64> {
        self.spec.period.map(crate::spec::Positive::get)
    }

    fn start(&mut self, net: &RunView<'_>) -> Result<(), RecordError> {
        let rec = self.rec()?.clone();
        rec.log_static(rerun::EntityPath::properties(), &rerun::RecordingInfo::new().with_name(self.name.clone()))
            .map_err(rerun_error)?;
        self.scene = scene::Scene::new(net, &self.spec, self.duration);
        self.scene.log_static(&rec, net, self.duration).map_err(rerun_error)?;
        self.plots = plots::Plots::new(net, &self.spec);
        self.plots.log_static(&rec).map_err(rerun_error)?;
        self.switches = SwitchTally::start(net);
        if self.live {
            // a viewer that watches the run gets a layout now, and the final one at the end
            let (eye, target) = self.scene.expected_framing().as_f32();
            blueprint::send(&rec, &blueprint::layout(&self.plots), eye, target).map_err(rerun_error)?;
        }
        Ok(())
    }

    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), RecordError> {
        self.times.push(t);
        self.scene.sample(t, net);
        self.plots.sample(t, net);
        let live_due = self.live && self.last_send.elapsed() > Duration::from_millis(200);
        if self.times.len() >= CHUNK_ROWS || live_due {
            self.send()?;
        }
        Ok(())
    }

    fn switched(&mut self, t: f64, net: &RunView<'_>) -> Result<(), RecordError> {
        // the graph drawn changes exactly at the switching time, whatever the recording period
        let rec = self.rec()?.clone();
        self.scene.log_graph_now(&rec, t, net).map_err(rerun_error)?;
        let switch = self.switches.switched(t, net);
        let line = format!("t = {t:.2} s: {} (now {}, {} edges)", switch.changes(), switch.graph, switch.edges);
        rec.log("log/switches", &rerun::TextLog::new(line)).map_err(rerun_error)
    }

    fn finish(&mut self, _net: &RunView<'_>) -> Result<(), RecordError> {
        let mut sent = self.send();
        if let Some(rec) = self.rec.as_ref() {
            // the layout, framed on where the team went over the run (also when it stopped early)
            let framing = self.scene.framing();
            let (eye, target) = framing.as_f32();
            let bp = blueprint::layout(&self.plots);
            sent = sent.and(blueprint::send(rec, &bp, eye, target).map_err(rerun_error));
            self.framing = Some(framing);
        }
        let Some(rec) = self.rec.take() else { return sent };
        if self.live {
            if rec.flush_with_timeout(self.flush_timeout).is_err() {
                // A gRPC stream whose viewer never answered blocks forever when dropped.
                std::mem::forget(rec);
                return Err(RecordError::Other(format!(
                    "no Rerun viewer answered within {:?}; the live recording was not delivered (the file, if any, is complete)",
                    self.flush_timeout
                )));
            }
        } else {
            rec.flush_blocking().map_err(rerun_error)?;
        }
        sent
    }
}
