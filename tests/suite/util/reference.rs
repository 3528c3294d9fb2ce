//! Reference trajectories: a run's time series kept in `tests/reference/`, compressed, so that a
//! test can compare today's run with a build known to be right and name the first sample and
//! quantity that differ.
//!
//! # Format
//! A gzip stream holding a text header and a binary body:
//!
//! ```text
//! cohort reference trajectory 1
//! samples 2001
//! quantum 1e-12
//! series 44
//! t
//! uav1.x
//! ...
//! <body>
//! ```
//!
//! Each series (one line of the header, in that order) holds one number per sample: its value
//! rounded to an integer multiple q of the quantum, written as the second difference of q along
//! the samples (q_k − 2 q_{k−1} + q_{k−2}, zero before the first sample), zigzag-encoded into
//! LEB128 varints. Smooth trajectories sampled finely have small second differences, so the body
//! compresses well; the rounding (half a quantum) is far below the tolerance a test compares
//! with.

use std::io::{Read, Write};
use std::path::Path;

use flate2::Compression;
use flate2::read::GzDecoder;
use flate2::write::GzEncoder;

use super::Trace;

const MAGIC: &str = "cohort reference trajectory 1";

/// Named time series of one run, one number per sample each.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// The series' names, `t` first.
    pub names: Vec<String>,
    /// The series, each as long as `names[0]`'s.
    pub series: Vec<Vec<f64>>,
}

impl Trajectory {
    /// The positions (m), Euler angles (rad) and range estimates (m) of a run, with its times:
    /// `t`, then `agent.x`, `.y`, `.z`, `.phi`, `.theta`, `.psi` for each agent, then
    /// `agent<-neighbor.range_estimate` for each edge with a range observer.
    pub fn of(trace: &Trace) -> Trajectory {
        let mut names = vec!["t".to_string()];
        let mut series = vec![trace.t.clone()];
        for a in &trace.agents {
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                names.push(format!("{}.{axis}", a.name));
                series.push(a.position.iter().map(|p| p[k]).collect());
            }
            for (k, angle) in ["phi", "theta", "psi"].iter().enumerate() {
                names.push(format!("{}.{angle}", a.name));
                series.push(a.euler.iter().map(|e| e[k]).collect());
            }
        }
        for e in &trace.edges {
            names.push(format!("{}<-{}.range_estimate", e.receiver, e.sender));
            series.push(e.estimate.clone());
        }
        Trajectory { names, series }
    }

    /// The number of samples.
    pub fn samples(&self) -> usize {
        self.series.first().map_or(0, Vec::len)
    }

    /// Writes the trajectory, rounded to `quantum`.
    pub fn write(&self, path: &Path, quantum: f64) -> std::io::Result<()> {
        let mut header =
            format!("{MAGIC}\nsamples {}\nquantum {quantum:e}\nseries {}\n", self.samples(), self.names.len());
        for name in &self.names {
            header.push_str(name);
            header.push('\n');
        }
        let mut body = Vec::new();
        for (name, s) in self.names.iter().zip(&self.series) {
            let (mut q1, mut q2) = (0i64, 0i64);
            for &v in s {
                let q = (v / quantum).round();
                assert!(q.is_finite() && q.abs() < 9.0e18, "{name}: {v} cannot be kept at a quantum of {quantum}");
                let q = q as i64;
                write_varint(&mut body, zigzag(q - 2 * q1 + q2));
                (q2, q1) = (q1, q);
            }
        }
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let mut gz = GzEncoder::new(std::fs::File::create(path)?, Compression::best());
        gz.write_all(header.as_bytes())?;
        gz.write_all(&body)?;
        gz.finish()?;
        Ok(())
    }

    /// Reads a trajectory written by [`write`](Trajectory::write).
    pub fn read(path: &Path) -> Result<Trajectory, String> {
        let file = std::fs::File::open(path).map_err(|e| format!("cannot open {}: {e}", path.display()))?;
        let mut bytes = Vec::new();
        GzDecoder::new(file).read_to_end(&mut bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut at = 0;
        let mut line = || -> Result<String, String> {
            let end = bytes[at..].iter().position(|&b| b == b'\n').ok_or("the header ends early")?;
            let text = String::from_utf8(bytes[at..at + end].to_vec()).map_err(|e| e.to_string())?;
            at += end + 1;
            Ok(text)
        };
        if line()? != MAGIC {
            return Err(format!("{} is not a reference trajectory", path.display()));
        }
        let field = |text: String, key: &str| -> Result<String, String> {
            text.strip_prefix(key).map(|v| v.trim().to_string()).ok_or(format!("expected `{key}`, got `{text}`"))
        };
        let samples: usize = field(line()?, "samples")?.parse().map_err(|e| format!("samples: {e}"))?;
        let quantum: f64 = field(line()?, "quantum")?.parse().map_err(|e| format!("quantum: {e}"))?;
        let count: usize = field(line()?, "series")?.parse().map_err(|e| format!("series: {e}"))?;
        let names = (0..count).map(|_| line()).collect::<Result<Vec<_>, _>>()?;
        let mut body = &bytes[at..];
        let mut series = Vec::with_capacity(count);
        for name in &names {
            let (mut q1, mut q2) = (0i64, 0i64);
            let mut s = Vec::with_capacity(samples);
            for _ in 0..samples {
                let d = unzigzag(read_varint(&mut body).ok_or_else(|| format!("{name}: the body ends early"))?);
                let q = d + 2 * q1 - q2;
                s.push(q as f64 * quantum);
                (q2, q1) = (q1, q);
            }
            series.push(s);
        }
        if !body.is_empty() {
            return Err(format!("{} bytes after the last series", body.len()));
        }
        Ok(Trajectory { names, series })
    }

    /// The first sample (in time) and series at which `self` and `reference` differ by more than
    /// `tolerance`, described; also when their samples or series differ, or a value is not finite.
    pub fn first_difference(&self, reference: &Trajectory, tolerance: f64) -> Option<String> {
        if self.names != reference.names {
            let missing: Vec<_> = reference.names.iter().filter(|n| !self.names.contains(n)).collect();
            let extra: Vec<_> = self.names.iter().filter(|n| !reference.names.contains(n)).collect();
            return Some(format!("the series differ: missing {missing:?}, new {extra:?}"));
        }
        if self.samples() != reference.samples() {
            return Some(format!("{} samples, the reference has {}", self.samples(), reference.samples()));
        }
        for k in 0..self.samples() {
            for (s, name) in self.names.iter().enumerate() {
                let (today, then) = (self.series[s][k], reference.series[s][k]);
                let d = (today - then).abs();
                if !(d <= tolerance) {
                    return Some(format!(
                        "at sample {k} (t = {} s): {name} is {today:e}, the reference {then:e} (difference {d:e}, tolerance {tolerance:e})",
                        self.series[0][k]
                    ));
                }
            }
        }
        None
    }
}

fn zigzag(v: i64) -> u64 {
    ((v << 1) ^ (v >> 63)) as u64
}

fn unzigzag(v: u64) -> i64 {
    ((v >> 1) as i64) ^ -((v & 1) as i64)
}

fn write_varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn read_varint(input: &mut &[u8]) -> Option<u64> {
    let mut v = 0u64;
    for shift in (0..64).step_by(7) {
        let (&b, rest) = input.split_first()?;
        *input = rest;
        v |= u64::from(b & 0x7f) << shift;
        if b < 0x80 {
            return Some(v);
        }
    }
    None
}
