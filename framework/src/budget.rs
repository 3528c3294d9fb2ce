//! What a run will cost, known before it starts, and the limits past which cohort will not
//! start it unless told to.
//!
//! A typo in a spec (`duration: 1e6`, `step: 1e-9`, a recording period of 1 ns, a periodic
//! schedule that switches every nanosecond) is a run that would go on for days and fill a disk.
//! [`RunEstimate`] counts, from the assembled network and the time grid, the RK4 steps (every
//! sampling, recording and switching time inside a step adds one), the samples, and the bytes
//! of CSV and recording; [`Limits::check`] refuses an estimate beyond its limits with an error
//! that gives the estimate, the field to change and the option that allows the run.

use crate::error::SpecError;
use crate::model::Model;
use crate::spec::{LoadedSpec, Locator, NetworkSpec, Positive};

/// Bytes per number in `agents.csv` and `edges.csv` (measured: 14 to 19 on the paper's run).
const CSV_BYTES_PER_NUMBER: f64 = 18.0;
/// Bytes per agent per recording sample in the Rerun recording (measured: about 380 on the
/// paper's run, bearings and edges included).
const RRD_BYTES_PER_AGENT_SAMPLE: f64 = 400.0;
/// Switching times counted one by one at most; past this the count is a lower bound.
const SWITCH_COUNT_CAP: usize = 10_000_000;

/// The cost of a run, estimated before it starts.
#[derive(Clone, Debug, PartialEq)]
pub struct RunEstimate {
    /// Agents.
    pub agents: usize,
    /// RK4 steps: the fixed grid, plus one for every sampling, recording, switching or sensor (or
    /// packet) sampling time
    /// that falls inside a step.
    pub steps: f64,
    /// Steps times agents.
    pub agent_steps: f64,
    /// Samples of the time histories (CSV).
    pub samples: f64,
    /// Samples of the recording (when a recording is written).
    pub recording_samples: f64,
    /// Switching times of the schedule in the run (at least this many when `switches_capped`).
    pub switches: usize,
    /// Whether there were more switching times than were counted.
    pub switches_capped: bool,
    /// Bytes of `agents.csv` and `edges.csv`.
    pub csv_bytes: f64,
    /// Bytes of the Rerun recording.
    pub recording_bytes: f64,
    /// Numbers in the state.
    pub state_numbers: usize,
}

impl RunEstimate {
    /// The estimate of a spec's run on its assembled network; `recording` says whether a Rerun
    /// recording will be written.
    pub fn new(spec: &NetworkSpec, net: &Model, recording: bool) -> RunEstimate {
        let t = &spec.time;
        let n = net.agent_count();
        let schedule = net.schedule();
        let (mut switches, mut at) = (0, 0.0);
        while let Some(s) = schedule.next_switch(at) {
            if s > t.duration || switches >= SWITCH_COUNT_CAP {
                break;
            }
            switches += 1;
            at = s;
        }
        let switches_capped = switches >= SWITCH_COUNT_CAP;
        let samples = (t.duration / t.sample_period).floor() + 2.0;
        let recording_period = spec.recording.period.map_or(t.sample_period, Positive::get);
        let recording_samples = if recording { (t.duration / recording_period).floor() + 2.0 } else { 0.0 };
        // every sampling time of a sampled part (a sensor's clock, the links' packets) may add a
        // step (an upper bound: a time that falls on the grid adds none)
        let sampled = net.sample_rates().iter().map(|rate| (t.duration * rate).floor() + 1.0).sum::<f64>();
        let steps = (t.duration / t.step).ceil() + samples + recording_samples + switches as f64 + sampled;
        let layouts = net.layouts();
        let columns = |entries: &[crate::signal::SignalEntry]| -> usize {
            entries.iter().filter_map(|e| e.record.as_ref()).map(|r| r.0.len()).sum()
        };
        let agent_row = 16 + columns(layouts.agent.entries());
        let edge_row = 5 + columns(layouts.edge.entries());
        let edge_rows = net.edges().iter().filter(|e| e.has_observer && !e.from_reference).count();
        let csv_bytes = samples * CSV_BYTES_PER_NUMBER * (n * agent_row + edge_rows * edge_row) as f64;
        RunEstimate {
            agents: n,
            steps,
            agent_steps: steps * n as f64,
            samples,
            recording_samples,
            switches,
            switches_capped,
            csv_bytes,
            recording_bytes: recording_samples * RRD_BYTES_PER_AGENT_SAMPLE * n as f64,
            state_numbers: net.state_dim(),
        }
    }

    /// One line: `2.0e4 steps (1.0e5 agent-steps), 2001 samples, 11 MB of CSV, 4 MB of recording`.
    pub fn describe(&self) -> String {
        let switches = if self.switches_capped {
            format!(", more than {} switches", self.switches)
        } else if self.switches > 0 {
            format!(", {} switches", self.switches)
        } else {
            String::new()
        };
        let recording = if self.recording_samples > 0.0 {
            format!(", {} of recording", bytes(self.recording_bytes))
        } else {
            String::new()
        };
        format!(
            "{} steps ({} agent-steps), {} samples{switches}, {} of CSV{recording}",
            count(self.steps),
            count(self.agent_steps),
            count(self.samples),
            bytes(self.csv_bytes)
        )
    }
}

/// The most a run may cost before cohort refuses to start it (the CLI's `--no-limits` lifts
/// them). The defaults allow about a day of computing and tens of gigabytes.
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// RK4 steps.
    pub steps: f64,
    /// Steps times agents.
    pub agent_steps: f64,
    /// Samples of the time histories or of the recording.
    pub samples: f64,
    /// Bytes of CSV plus recording.
    pub output_bytes: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits { steps: 1e8, agent_steps: 2e10, samples: 1e7, output_bytes: 20e9 }
    }
}

impl Limits {
    /// No limit at all.
    pub fn none() -> Limits {
        Limits { steps: f64::INFINITY, agent_steps: f64::INFINITY, samples: f64::INFINITY, output_bytes: f64::INFINITY }
    }

    /// An error, located at the field to change, when the estimate exceeds a limit.
    pub fn check(&self, estimate: &RunEstimate, loaded: &LoadedSpec) -> Result<(), SpecError> {
        let spec = &loaded.spec;
        let t = &spec.time;
        let recording_period = spec.recording.period.map_or(t.sample_period, Positive::get);
        let grid = (t.duration / t.step).ceil();
        // the field that makes the run this large
        let culprit = if estimate.samples > self.samples || estimate.csv_bytes > self.output_bytes / 2.0 {
            ("time.sample_period", vec!["time", "sample_period"], "lengthen it or shorten `time.duration`")
        } else if estimate.recording_samples > self.samples || estimate.recording_bytes > self.output_bytes / 2.0 {
            ("recording.period", vec!["recording", "period"], "lengthen it (or write no recording: `--no-rrd`)")
        } else if estimate.switches as f64 > grid && estimate.switches as f64 > self.steps / 4.0 {
            ("topology.schedule", vec!["topology", "schedule"], "switch less often")
        } else if recording_period < t.step && estimate.recording_samples > grid {
            ("recording.period", vec!["recording", "period"], "lengthen it")
        } else if t.sample_period < t.step && estimate.samples > grid {
            ("time.sample_period", vec!["time", "sample_period"], "lengthen it")
        } else if t.duration > 1e4 {
            ("time.duration", vec!["time", "duration"], "shorten it")
        } else {
            ("time.step", vec!["time", "step"], "lengthen it or shorten `time.duration`")
        };
        let over: Vec<String> = [
            (estimate.steps > self.steps, format!("{} steps (limit {})", count(estimate.steps), count(self.steps))),
            (
                estimate.agent_steps > self.agent_steps,
                format!("{} agent-steps (limit {})", count(estimate.agent_steps), count(self.agent_steps)),
            ),
            (
                estimate.samples.max(estimate.recording_samples) > self.samples,
                format!(
                    "{} samples (limit {})",
                    count(estimate.samples.max(estimate.recording_samples)),
                    count(self.samples)
                ),
            ),
            (
                estimate.csv_bytes + estimate.recording_bytes > self.output_bytes,
                format!(
                    "{} of output (limit {})",
                    bytes(estimate.csv_bytes + estimate.recording_bytes),
                    bytes(self.output_bytes)
                ),
            ),
        ]
        .into_iter()
        .filter_map(|(over, text)| over.then_some(text))
        .collect();
        if over.is_empty() {
            return Ok(());
        }
        let (field, tokens, fix) = culprit;
        Err(SpecError::Invalid {
            file: loaded.file.clone(),
            field: field.into(),
            message: format!(
                "this run would take {}: more than cohort runs unless told to ({}). {fix}, or pass `--no-limits` to run it anyway",
                over.join(", "),
                estimate.describe()
            ),
            location: Locator::new(&loaded.source).find(&tokens),
        })
    }
}

/// `20000`, `1.0e9`.
fn count(v: f64) -> String {
    if v < 1e6 { format!("{v:.0}") } else { format!("{v:.1e}") }
}

/// `11 MB`, `530 GB`.
fn bytes(b: f64) -> String {
    let units = [("GB", 1e9), ("MB", 1e6), ("KB", 1e3)];
    for (unit, size) in units {
        if b >= size {
            return format!("{:.0} {unit}", b / size);
        }
    }
    format!("{b:.0} B")
}
