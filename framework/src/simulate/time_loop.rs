//! The time loop of a run: from the run's time to a stopping time, landing on every boundary.

use std::sync::atomic::Ordering;

use super::sampled_law::{call_due_laws, next_law_time};
use super::{RunStats, Simulation};
use crate::error::RunError;
use crate::record::Recorder;
use crate::run::Cursor;
use crate::run::RunScalar;
use crate::run::RunView;
use crate::run::blow_up::first_non_finite;
use crate::run::engine::Engine;

/// Where a fixed step from the cursor ends.
pub(super) struct GridStep {
    pub t_next: f64,
    /// On `b`, a time the run must land on (the grid restarts there).
    pub landed: bool,
    /// On the grid.
    pub on_grid: bool,
}

/// The fixed step from the cursor: to the next grid time, shortened to end on `b` (the next
/// switching or sampling time) or on `until` when it would cross them.
pub(super) fn grid_step(c: &Cursor, dt: f64, b: f64, until: f64, eps: f64) -> GridStep {
    let grid = c.grid_start + (c.grid_k + 1) as f64 * dt;
    if grid >= b - eps {
        GridStep { t_next: b, landed: true, on_grid: false }
    } else if grid >= until - eps && (grid - until).abs() > eps {
        // a stop between grid times: the grid goes on from where it was
        GridStep { t_next: until, landed: false, on_grid: false }
    } else {
        GridStep { t_next: grid, landed: false, on_grid: true }
    }
}

/// One fixed step from the time `t` of the engine's state (first stage evaluated): to the next
/// grid time, shortened to land on the next of `next_sample`, a switch and a sampled sensor's
/// time, or on `t_end`; the cursor's grid restarts where it landed. Returns the time reached,
/// whether it landed on that boundary, and the next switch: what the fixed-step loops of runs in
/// lanes and over dual numbers share.
pub(super) fn take_grid_step<R: RunScalar>(
    net: &mut Engine<'_, R>,
    t: f64,
    next_sample: f64,
    dt: f64,
    t_end: f64,
    eps: f64,
) -> (f64, bool, Option<f64>) {
    let switch = net.next_switch(t);
    let sensor_sample = net.next_sample_time(t).unwrap_or(f64::INFINITY);
    let b = next_sample.min(switch.unwrap_or(f64::INFINITY)).min(sensor_sample);
    let GridStep { t_next, landed, on_grid } = grid_step(&net.state.cursor, dt, b, t_end, eps);
    net.finish_step(t_next);
    let c = &mut net.state.cursor;
    if landed {
        (c.grid_start, c.grid_k) = (b, 0);
    } else if on_grid {
        c.grid_k += 1;
    }
    c.evaluated = false;
    (t_next, landed && (t_next - b).abs() <= eps, switch)
}

impl Simulation {
    /// Integrates from the run's time to `until` (at most the spec's duration), sampling the
    /// recorders on their times (and all of them at the end of the run, or where it stops).
    ///
    /// Each pass evaluates the first stage at the accepted state (t, x) once (the cursor says
    /// whether it is done), samples, then takes one step: to the next time of the fixed grid,
    /// shortened to land on a boundary (a recorder's sample, a switch, a sampled part's clock,
    /// the end), after which the grid restarts there; or to `until`, after which the grid goes
    /// on as if the run had not stopped.
    pub(super) fn integrate(
        &mut self,
        until: f64,
        recorders: &mut [&mut dyn Recorder],
        stats: &mut RunStats,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(), RunError> {
        stats.integrator = self.time.integrator.name();
        let dt = self.time.step;
        let t_end = self.time.duration;
        let until = until.min(t_end);
        let eps = 1e-9 * dt;
        let periods: Vec<f64> = recorders.iter().map(|r| r.period().unwrap_or(self.time.sample_period)).collect();
        let time_of = |k: u64, period: f64| (k as f64 * period).min(t_end);
        // each recorder's next sample: the first of its times at or after the run's time
        let t0 = self.state.t();
        let mut next: Vec<u64> =
            periods.iter().map(|&p| if t0 <= eps { 0 } else { ((t0 - eps) / p).ceil().max(0.0) as u64 }).collect();
        let model = &*self.model;
        let mut net = Engine::new(model, &mut self.state, &mut self.exec);
        let mut interrupted = false;
        loop {
            let t = net.state.t;
            let fresh = !net.state.cursor.evaluated;
            if fresh {
                net.first_stage();
                net.state.cursor.evaluated = true;
                stats.evaluations += 1;
                if net.state.cursor.just_switched {
                    let view = RunView::new(model, net.state);
                    for r in recorders.iter_mut() {
                        r.switched(t, &view)?;
                    }
                    net.state.cursor.just_switched = false;
                }
            }
            let at_end = t >= t_end - eps || interrupted;
            if !at_end && call_due_laws(&mut self.laws, &mut self.held, model, &mut net, eps)? {
                stats.evaluations += 1;
            }
            let due = |r: usize, next: &[u64]| at_end || (t - time_of(next[r], periods[r])).abs() <= eps;
            if (0..recorders.len()).any(|r| due(r, &next)) {
                let view = RunView::new(model, net.state);
                if let Some((what, value)) = view.first_non_finite_output() {
                    return Err(RunError::NonFinite { t, what, value });
                }
                if let Some((what, value, bound)) = view.first_out_of_bounds() {
                    return Err(RunError::OutOfBounds { t, what, value, bound });
                }
                for r in 0..recorders.len() {
                    if due(r, &next) {
                        recorders[r].sample(t, &view)?;
                        next[r] += 1;
                    }
                }
                stats.samples += 1;
            }
            if at_end || t >= until - eps {
                break;
            }
            let next_sample = (0..recorders.len()).map(|r| time_of(next[r], periods[r])).fold(t_end, f64::min);
            let switch = net.next_switch(t);
            let sensor_sample = net.next_sample_time(t).unwrap_or(f64::INFINITY);
            let law_time = next_law_time(&self.laws, t, eps);
            let b = next_sample.min(switch.unwrap_or(f64::INFINITY)).min(sensor_sample).min(law_time);
            let (t_next, landed) = match self.adaptive.as_mut() {
                None => {
                    let GridStep { t_next, landed, on_grid } = grid_step(&net.state.cursor, dt, b, until, eps);
                    self.start.copy_from_slice(net.state.x());
                    net.finish_step(t_next);
                    stats.steps += 1;
                    stats.evaluations += 3;
                    let c = &mut net.state.cursor;
                    if landed {
                        (c.grid_start, c.grid_k) = (b, 0);
                    } else if on_grid {
                        c.grid_k += 1;
                    }
                    (t_next, landed)
                }
                Some(a) => a.step(&mut net, t, b.min(until), eps, stats)?,
            };
            let landed = landed && (t_next - b).abs() <= eps;
            net.state.cursor.evaluated = false;
            if let Some(k) = first_non_finite(net.state.x()) {
                let value = net.state.x()[k];
                let what = match net.locate_blow_up(t, t_next - t, &self.start) {
                    Some(origin) => format!("{} (where it began: {origin})", net.describe_state_index(k)),
                    None => net.describe_state_index(k),
                };
                return Err(RunError::NonFinite { t: t_next, what, value });
            }
            // G_k holds on [t_k, t_end]: a switch that falls on the final time starts no
            // interval, and the final sample is taken in the graph that held until then
            let ended = t_next >= t_end - eps;
            if landed && !ended && switch.is_some_and(|s| (s - t_next).abs() <= eps) {
                net.switch_graph();
                net.state.cursor.just_switched = true;
            }
            if !ended && net.update_graph() {
                net.state.cursor.just_switched = true;
            }
            stats.t_final = t_next;
            progress(t_next);
            interrupted = self.stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed));
        }
        stats.t_final = net.state.t;
        let t = net.state.t;
        if interrupted && t < t_end - eps { Err(RunError::Interrupted { t }) } else { Ok(()) }
    }
}
