//! What `summary.json` holds around a run's [`Summary`]: how the run ended and what it cost.
//!
//! Two programs write one: `cohort run` ([`RunSummaryFile`], written whatever happened, so that
//! a run that stopped still says why and how far it got) and a sweep, for each run it keeps
//! ([`SweepRunSummaryFile`]). The fields serialize in the order they are declared.

use serde::{Serialize, Serializer};

use super::Summary;
use crate::error::RunError;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// It reached its final time.
    Ok,
    /// A number became NaN or infinite, or left the spec's `bounds`.
    Diverged,
    /// Anything else (a spec that did not assemble, a file that could not be written).
    Failed,
    /// Stopped by an interrupt (Ctrl-C) before its final time.
    Interrupted,
}

impl Status {
    /// `ok`, `diverged`, `failed` or `interrupted`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Diverged => "diverged",
            Status::Failed => "failed",
            Status::Interrupted => "interrupted",
        }
    }

    /// How a run that ended with `result` ended: `Diverged` for a non-finite number or one out
    /// of bounds, `Interrupted` for a stop flag, `Failed` for any other error.
    pub fn of<T>(result: &Result<T, RunError>) -> Self {
        match result {
            Ok(_) => Status::Ok,
            Err(RunError::Interrupted { .. }) => Status::Interrupted,
            Err(RunError::NonFinite { .. } | RunError::OutOfBounds { .. }) => Status::Diverged,
            Err(_) => Status::Failed,
        }
    }
}

impl Serialize for Status {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

/// `summary.json` of `cohort run`.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummaryFile<'a> {
    /// The spec's path as given.
    pub spec: String,
    /// The spec's absolute path (what a later run into the same folder compares).
    pub spec_file: String,
    /// How the run ended.
    pub status: Status,
    /// Why it stopped, when it diverged or failed.
    pub error: Option<String>,
    /// The time the integration reached, s.
    pub t_reached: f64,
    /// The time of the last sample, s (none if no sample was taken).
    pub last_sample_t: Option<f64>,
    /// The spec's `time.step`, s.
    pub step: f64,
    /// Steps taken.
    pub steps: u64,
    /// Evaluations of F(t, x).
    pub evaluations: u64,
    /// The run's cost as estimated before it started ([`crate::budget::RunEstimate::describe`]).
    pub estimate: String,
    /// The summary, if the run was started.
    pub summary: Option<&'a Summary>,
}

/// `summary.json` of one run that a sweep keeps, written whatever happened.
#[derive(Clone, Debug, Serialize)]
pub struct SweepRunSummaryFile<'a> {
    /// The run's index in the sweep.
    pub run: usize,
    /// The run's seed.
    pub seed: u64,
    /// How the run ended.
    pub status: Status,
    /// Why it stopped, when it did not end `ok`.
    pub error: Option<String>,
    /// The time the integration reached, s.
    pub t_reached: f64,
    /// Steps taken.
    pub steps: u64,
    /// The summary of what it recorded (until it stopped), if it was started.
    pub summary: Option<&'a Summary>,
}

impl RunSummaryFile<'_> {
    /// The file's text: pretty-printed JSON.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self)
    }
}

impl SweepRunSummaryFile<'_> {
    /// The file's text: pretty-printed JSON.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The envelope's keys come in the order `summary.json` has always had them.
    #[test]
    fn the_envelope_keeps_its_keys_in_order() {
        let file = RunSummaryFile {
            spec: "specs/a.ron".into(),
            spec_file: "/x/specs/a.ron".into(),
            status: Status::Diverged,
            error: Some("a number became NaN".into()),
            t_reached: 1.5,
            last_sample_t: Some(1.25),
            step: 0.001,
            steps: 1500,
            evaluations: 6001,
            estimate: "1500 steps".into(),
            summary: None,
        };
        let text = serde_json::to_string(&file).unwrap();
        assert_eq!(
            text,
            r#"{"spec":"specs/a.ron","spec_file":"/x/specs/a.ron","status":"diverged","error":"a number became NaN","t_reached":1.5,"last_sample_t":1.25,"step":0.001,"steps":1500,"evaluations":6001,"estimate":"1500 steps","summary":null}"#
        );
    }
}
