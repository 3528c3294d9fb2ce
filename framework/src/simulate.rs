//! Running a network: the time grid, switching, sampling and the checks that keep a run honest.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::error::RunError;
use crate::network::Network;
use crate::record::Recorder;
use crate::spec::TimeSpec;

/// What a run did.
#[derive(Clone, Debug, Default)]
pub struct RunStats {
    /// RK4 steps taken.
    pub steps: u64,
    /// Evaluations of F(t, x) (four per step, plus one per sample where no step starts).
    pub evaluations: u64,
    /// Sampling times (at which at least one recorder sampled).
    pub samples: u64,
    /// The simulated time reached, s.
    pub t_final: f64,
    /// Wall-clock time of the run (integration and recording).
    pub wall_time: Duration,
}

/// A network with its state and its time grid.
pub struct Simulation {
    network: Network,
    x: Vec<f64>,
    time: TimeSpec,
    stop: Option<Arc<AtomicBool>>,
    last: RunStats,
}

impl Simulation {
    /// Prepares a run: computes x(0).
    pub fn new(mut network: Network, time: TimeSpec) -> Self {
        let x = network.initial_state();
        Simulation { network, x, time, stop: None, last: RunStats::default() }
    }

    /// Stops the run at the first step boundary after `flag` is set (by a Ctrl-C handler, say):
    /// every recorder takes a last sample there and is finished, and the run returns
    /// [`RunError::Interrupted`].
    pub fn stop_when(&mut self, flag: Arc<AtomicBool>) {
        self.stop = Some(flag);
    }

    /// The network.
    pub fn network(&self) -> &Network {
        &self.network
    }

    /// The network, to change how it runs (its threads, say).
    pub fn network_mut(&mut self) -> &mut Network {
        &mut self.network
    }

    /// The state.
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// Runs from t = 0 to the spec's duration with fixed RK4 steps, never stepping over a
    /// switching time, a recorder's sampling time or a sampled sensor's (a step that would cross
    /// one is shortened to end on it; the grid then restarts there). Samples are taken at t = 0, every sample period, and at the
    /// end, each from an evaluation of F at exactly that (t, x), after any switch at t; a switch
    /// at the final time is not made (the last graph holds on [t_k, t_end]).
    ///
    /// The run stops with [`RunError::NonFinite`] as soon as the state or a recorded signal is
    /// NaN or infinite (naming where it began: [`Network::locate_blow_up`]), with
    /// [`RunError::OutOfBounds`] when a sample leaves the network's bounds, and with
    /// [`RunError::Interrupted`] when asked to
    /// ([`stop_when`](Simulation::stop_when)). Every recorder is finished (its files flushed)
    /// whatever happens; [`last_run`](Simulation::last_run) says what was done.
    pub fn run(
        &mut self,
        recorders: &mut [&mut dyn Recorder],
        mut progress: impl FnMut(f64),
    ) -> Result<RunStats, RunError> {
        let started = Instant::now();
        let mut stats = RunStats::default();
        let mut result = Ok(());
        for r in recorders.iter_mut() {
            if let Err(e) = r.start(&self.network) {
                result = Err(e.into());
                break;
            }
        }
        if result.is_ok() {
            result = self.integrate(recorders, &mut stats, &mut progress);
        }
        for r in recorders.iter_mut() {
            let finished = r.finish(&self.network);
            if result.is_ok() {
                result = finished.map_err(RunError::from);
            }
        }
        stats.wall_time = started.elapsed();
        self.last = stats.clone();
        result.map(|()| stats)
    }

    /// What the last run did, also when it stopped with an error (the time it reached, its
    /// steps and samples).
    pub fn last_run(&self) -> &RunStats {
        &self.last
    }

    fn integrate(
        &mut self,
        recorders: &mut [&mut dyn Recorder],
        stats: &mut RunStats,
        progress: &mut impl FnMut(f64),
    ) -> Result<(), RunError> {
        let dt = self.time.step;
        let t_end = self.time.duration;
        let eps = 1e-9 * dt;
        let periods: Vec<f64> = recorders.iter().map(|r| r.period().unwrap_or(self.time.sample_period)).collect();
        let mut next: Vec<u64> = vec![0; recorders.len()];
        let time_of = |k: u64, period: f64| (k as f64 * period).min(t_end);
        let mut t = 0.0;
        let (mut grid_start, mut grid_k) = (0.0, 0u64);
        let net = &mut self.network;
        let mut just_switched = false;
        let mut interrupted = false;
        // the state at the start of the step, to retake a step that blows up
        let mut start = vec![0.0; self.x.len()];
        loop {
            net.first_stage(t, &mut self.x);
            stats.evaluations += 1;
            if just_switched {
                for r in recorders.iter_mut() {
                    r.switched(t, net)?;
                }
                just_switched = false;
            }
            let at_end = t >= t_end - eps || interrupted;
            let due = |r: usize, next: &[u64]| at_end || (t - time_of(next[r], periods[r])).abs() <= eps;
            if (0..recorders.len()).any(|r| due(r, &next)) {
                if let Some((what, value)) = net.first_non_finite_output() {
                    return Err(RunError::NonFinite { t, what, value });
                }
                if let Some((what, value, bound)) = net.first_out_of_bounds() {
                    return Err(RunError::OutOfBounds { t, what, value, bound });
                }
                for r in 0..recorders.len() {
                    if due(r, &next) {
                        recorders[r].sample(t, net, &self.x)?;
                        next[r] += 1;
                    }
                }
                stats.samples += 1;
            }
            if at_end {
                break;
            }
            let next_sample = (0..recorders.len()).map(|r| time_of(next[r], periods[r])).fold(t_end, f64::min);
            let switch = net.next_switch(t);
            let sensor_sample = net.next_sample_time(t).unwrap_or(f64::INFINITY);
            let b = next_sample.min(switch.unwrap_or(f64::INFINITY)).min(sensor_sample);
            let grid = grid_start + (grid_k + 1) as f64 * dt;
            let (t_next, landed) = if grid >= b - eps { (b, true) } else { (grid, false) };
            start.copy_from_slice(&self.x);
            net.finish_step(t, t_next - t, &mut self.x);
            stats.steps += 1;
            stats.evaluations += 3;
            if landed {
                (grid_start, grid_k) = (b, 0);
            } else {
                grid_k += 1;
            }
            let t_prev = t;
            t = t_next;
            if let Some(k) = self.x.iter().position(|v| !v.is_finite()) {
                let value = self.x[k];
                let what = match net.locate_blow_up(t_prev, t - t_prev, &start) {
                    Some(origin) => format!("{} (where it began: {origin})", net.describe_state_index(k)),
                    None => net.describe_state_index(k),
                };
                return Err(RunError::NonFinite { t, what, value });
            }
            // G_k holds on [t_k, t_end]: a switch that falls on the final time starts no
            // interval, and the final sample is taken in the graph that held until then
            let ended = t >= t_end - eps;
            if landed && !ended && switch.is_some_and(|s| (s - t).abs() <= eps) {
                net.switch_graph(t, &mut self.x);
                just_switched = true;
            }
            if !ended && net.update_graph(t, &mut self.x) {
                just_switched = true;
            }
            stats.t_final = t;
            progress(t);
            interrupted = self.stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed));
        }
        stats.t_final = t;
        if interrupted && t < t_end - eps { Err(RunError::Interrupted { t }) } else { Ok(()) }
    }
}
