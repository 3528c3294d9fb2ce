//! Running a network: the time grid, switching, sampling and the checks that keep a run honest.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::error::RunError;
use crate::integrate::{DormandPrince, OdeSystem, StepControl, StepTooSmall, Tolerances};
use crate::network::Network;
use crate::record::Recorder;
use crate::spec::{IntegratorSpec, TimeSpec};

/// What a run did.
#[derive(Clone, Debug, Default)]
pub struct RunStats {
    /// The integrator (`Rk4`, `DormandPrince`).
    pub integrator: &'static str,
    /// Steps taken (accepted steps, for Dormand–Prince).
    pub steps: u64,
    /// Dormand–Prince steps rejected by the error control and retried shorter (0 for RK4).
    pub rejected_steps: u64,
    /// Evaluations of F(t, x): one at every accepted state (the first stage of each step, and
    /// the final state), plus three more per RK4 step, or six more per Dormand–Prince attempt:
    /// 1 + 4·steps for RK4, 1 + 7·steps + 6·rejected_steps for Dormand–Prince.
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

    /// Runs from t = 0 to the spec's duration with fixed RK4 steps (or adaptive Dormand–Prince
    /// steps, as `time.integrator` says), never stepping over a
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
        stats.integrator = self.time.integrator.name();
        let mut adaptive = match self.time.integrator {
            IntegratorSpec::Rk4 => None,
            IntegratorSpec::DormandPrince { rtol, atol, min_step, max_step, initial_step } => Some(Adaptive {
                stepper: DormandPrince::new(self.x.len(), Tolerances { rtol, atol }),
                control: StepControl::new(
                    min_step.unwrap_or(1e-10 * self.time.duration),
                    max_step.unwrap_or(self.time.duration),
                ),
                h: initial_step,
            }),
        };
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
            let (t_next, landed) = match adaptive.as_mut() {
                None => {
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
                    (t_next, landed)
                }
                Some(a) => a.step(net, t, b, eps, &mut self.x, stats)?,
            };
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

/// The Dormand–Prince stepper of a run and the step its controller chose.
struct Adaptive {
    stepper: DormandPrince,
    control: StepControl,
    /// The next step to try (`None` before the first: then estimated from k1); a step
    /// shortened to land on a boundary leaves it as it was.
    h: Option<f64>,
}

impl Adaptive {
    /// One accepted step from the accepted state (t, x), whose first stage the network has just
    /// evaluated (k1 is taken from it: a retried step never evaluates it again), landing on the
    /// boundary b when the step reaches it. Rejected tries (an error above the tolerance, or a
    /// number that is not finite) are retried shorter, down to the controller's `min_step`.
    /// Returns the time reached and whether it is b.
    fn step(
        &mut self,
        net: &mut Network,
        t: f64,
        b: f64,
        eps: f64,
        x: &mut [f64],
        stats: &mut RunStats,
    ) -> Result<(f64, bool), RunError> {
        self.stepper.k1_mut().copy_from_slice(net.first_stage_derivative());
        let mut h = match self.h {
            Some(h) => h,
            None => self.stepper.initial_step(x, &self.control),
        };
        let mut rejected = false;
        loop {
            let land = t + h >= b - eps;
            let step = if land { b - t } else { h };
            let err = self.stepper.attempt(&mut Trials(net), t, step, x);
            stats.evaluations += 6;
            if err <= 1.0 {
                let next = self.control.next(step, err, rejected);
                self.h = Some(if land { next.max(h) } else { next });
                self.stepper.accept(x);
                stats.steps += 1;
                return Ok(if land { (b, true) } else { (t + step, false) });
            }
            stats.rejected_steps += 1;
            rejected = true;
            if step <= self.control.min_step {
                return Err(self.give_up(net, t, step, err, x));
            }
            h = self.control.next(step, err, true).max(self.control.min_step);
        }
    }

    /// The error of a step that failed at the shortest step: a number that is not finite
    /// (named, with where it began), or an error control that cannot be satisfied.
    fn give_up(&self, net: &mut Network, t: f64, h: f64, err: f64, x: &[f64]) -> RunError {
        let candidate = self.stepper.candidate();
        match candidate.iter().position(|v| !v.is_finite()) {
            Some(k) if err.is_infinite() => {
                let what = match net.locate_blow_up(t, h, x) {
                    Some(origin) => format!("{} (where it began: {origin})", net.describe_state_index(k)),
                    None => net.describe_state_index(k),
                };
                RunError::NonFinite { t: t + h, what, value: candidate[k] }
            }
            _ => RunError::StepTooSmall(StepTooSmall { t, min_step: self.control.min_step, error: err }),
        }
    }
}

/// The network seen by the Dormand–Prince stepper: its evaluations are trial stages, not
/// accepted states.
struct Trials<'a>(&'a mut Network);

impl OdeSystem for Trials<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }

    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.0.trial_derivative(t, x, dx);
    }
}
