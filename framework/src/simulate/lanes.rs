//! Up to four runs of one model side by side, one per SIMD lane.
//!
//! Runs of one model that differ only in their initial states and seeds take the same
//! evaluation order, the same switching times and the same sampling times, so the engine can
//! evaluate them together over [`F64x4`]: one instruction computes the same operation of four
//! runs. Every lane computes its run's numbers bit for bit ([`crate::lane`]), so each lane's
//! recorders see what they would see in a run of its own.
//!
//! Each lane keeps its own end: a lane whose state stops being finite, whose recorded signals
//! leave their bounds, or whose recorder fails ends there, its recorders finished at that
//! state, while the other lanes go on. The ended lane is refilled with a live lane's numbers,
//! which it computes without being read.
//!
//! What lanes cannot hold, [`LaneSimulation::new`] refuses ([`LaneMismatch`]): the adaptive
//! integrator (each run takes its own steps), links that lose or delay packets and
//! state-dependent schedules (each run draws its own packets and graphs), sampled laws, and
//! runs of different layouts.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::RunStats;
use super::time_loop::take_grid_step;
use crate::error::RunError;
use crate::lane::F64x4;
use crate::model::Model;
use crate::record::Recorder;
use crate::run::engine::Engine;
use crate::run::{Executor, LANES, LaneMismatch, RunState, RunView};
use crate::spec::TimeSpec;

/// Up to four runs of one model, evaluated in lanes.
pub struct LaneSimulation {
    /// Each run's model (the first one's parts compute every lane).
    models: Vec<Arc<Model>>,
    state: RunState<F64x4>,
    exec: Executor<F64x4>,
    time: TimeSpec,
    /// What each run's recorders read: its lane, copied out at each sample.
    runs: Vec<RunState>,
    stop: Option<Arc<AtomicBool>>,
}

/// How one lane's run ended.
#[derive(Debug)]
pub struct LaneOutcome {
    /// `Ok` at the end of the run, or why it stopped (as a run of its own says it, except
    /// that a blow-up does not say where it began: run it alone for that).
    pub result: Result<(), RunError>,
    /// What the run did.
    pub stats: RunStats,
}

/// The time structure every lane must share.
fn same_structure(a: &Model, b: &Model) -> bool {
    let strides = |m: &Model| (m.layouts().message.stride(), m.layouts().agent.stride(), m.layouts().edge.stride());
    a.state_dim() == b.state_dim()
        && a.node_count() == b.node_count()
        && a.edge_count() == b.edge_count()
        && a.kind_count() == b.kind_count()
        && strides(a) == strides(b)
        && a.sample_rates() == b.sample_rates()
}

impl LaneSimulation {
    /// Prepares 1 to 4 runs, one per model, and computes x(0) of all. The models must come from
    /// one spec with only the initial conditions and the seed changed: each lane takes its
    /// model's initial state and seed, and every lane is computed by the first model's parts (a
    /// model with another gain would run with the first one's; [`crate::sweep`] packs only runs
    /// that differ so). What can be checked is: another layout, other clocks, links or a
    /// state-dependent schedule are refused.
    pub fn new(models: Vec<Arc<Model>>, time: TimeSpec) -> Result<Self, LaneMismatch> {
        if models.is_empty() || models.len() > LANES {
            return Err(LaneMismatch(format!("{} runs: lanes hold 1 to {LANES}", models.len())));
        }
        if !time.integrator.is_rk4() {
            return Err(LaneMismatch("the adaptive integrator takes each run's own steps".into()));
        }
        let first = &models[0];
        if first.has_links() {
            return Err(LaneMismatch("links that lose or delay packets draw each run's own packets".into()));
        }
        if first.is_state_dependent() {
            return Err(LaneMismatch("a state-dependent schedule gives each run its own graphs".into()));
        }
        if let Some(k) = models.iter().position(|m| !same_structure(first, m)) {
            return Err(LaneMismatch(format!("run {k} has another layout or clocks than run 0")));
        }
        let runs: Vec<RunState> = models.iter().map(|m| RunState::new(m, m.seed())).collect();
        let lanes: [&RunState; LANES] = std::array::from_fn(|k| &runs[k.min(runs.len() - 1)]);
        let mut state = RunState::from_lanes(lanes)?;
        let mut exec = Executor::<F64x4>::new(first);
        Engine::new(first, &mut state, &mut exec).start();
        let mut sim = LaneSimulation { models, state, exec, time, runs, stop: None };
        sim.refresh_all();
        Ok(sim)
    }

    /// Stops the runs at the first step boundary after `flag` is set, as
    /// [`Simulation::stop_when`](super::Simulation::stop_when) does.
    pub fn stop_when(&mut self, flag: Arc<AtomicBool>) {
        self.stop = Some(flag);
    }

    /// How many runs the lanes hold.
    pub fn runs(&self) -> usize {
        self.runs.len()
    }

    /// Run `k` as it is now (what its recorders read).
    pub fn view(&self, k: usize) -> RunView<'_> {
        RunView::new(&self.models[k], &self.runs[k])
    }

    fn refresh(&mut self, k: usize) {
        self.state.lane_into(k, &mut self.runs[k]);
    }

    /// The live lanes' runs as they are now: four full lanes in one pass, fewer one by one.
    fn refresh_alive(&mut self, alive: &[bool; LANES]) {
        match <&mut [RunState; LANES]>::try_from(&mut self.runs[..]) {
            Ok(runs) if alive.iter().all(|&a| a) => self.state.lanes_into(runs),
            _ => {
                for k in (0..self.runs.len()).filter(|&k| alive[k]) {
                    self.refresh(k);
                }
            }
        }
    }

    fn refresh_all(&mut self) {
        for k in 0..self.runs.len() {
            self.refresh(k);
        }
    }

    /// Runs every lane to the spec's duration with fixed RK4 steps, exactly as
    /// [`Simulation::run`](super::Simulation::run) runs each alone, each lane with its own
    /// recorders (`recorders[k]` for run k, which must sample at the same times in every
    /// lane). Every recorder is finished whatever happens.
    pub fn run(&mut self, recorders: &mut [&mut [&mut dyn Recorder]]) -> Vec<LaneOutcome> {
        let started = Instant::now();
        let used = self.runs.len();
        let mut outcomes: Vec<LaneOutcome> =
            (0..used).map(|_| LaneOutcome { result: Ok(()), stats: RunStats::default() }).collect();
        if recorders.len() != used {
            for o in &mut outcomes {
                o.result = Err(RunError::Setup(format!("{} recorder sets for {used} runs", recorders.len())));
            }
            return outcomes;
        }
        let period_of = |r: &dyn Recorder| r.period().unwrap_or(self.time.sample_period);
        let periods: Vec<f64> = recorders[0].iter().map(|r| period_of(&**r)).collect();
        if recorders.iter().any(|set| set.iter().map(|r| period_of(&**r)).ne(periods.iter().copied())) {
            for o in &mut outcomes {
                o.result = Err(RunError::Setup("runs in lanes must record at the same times".into()));
            }
            return outcomes;
        }
        let mut alive = [false; LANES];
        for k in 0..used {
            alive[k] = true;
            for r in recorders[k].iter_mut() {
                if let Err(e) = r.start(&self.view(k)) {
                    outcomes[k].result = Err(e.into());
                    alive[k] = false;
                    break;
                }
            }
        }
        self.refill_ended(&alive);
        self.integrate(recorders, &periods, &mut alive, &mut outcomes);
        for (k, outcome) in outcomes.iter_mut().enumerate() {
            if alive[k] {
                self.refresh(k);
            }
            for r in recorders[k].iter_mut() {
                let finished = r.finish(&RunView::new(&self.models[k], &self.runs[k]));
                if outcome.result.is_ok() {
                    outcome.result = finished.map_err(RunError::from);
                }
            }
            outcome.stats.integrator = self.time.integrator.name();
            outcome.stats.wall_time = started.elapsed() / used as u32;
        }
        outcomes
    }

    /// Lanes that ended (and the spare ones) take a live lane's numbers (none if every lane
    /// ended).
    fn refill_ended(&mut self, alive: &[bool; LANES]) {
        let Some(live) = alive.iter().position(|&a| a) else { return };
        for k in (0..LANES).filter(|&k| !alive[k]) {
            self.state.refill_lane(live, k);
        }
    }

    /// Ends lane k with `error`: its recorders see its state now (finished by `run`).
    fn end(&mut self, k: usize, error: RunError, alive: &mut [bool; LANES], outcomes: &mut [LaneOutcome]) {
        self.refresh(k);
        outcomes[k].result = Err(error);
        alive[k] = false;
    }

    /// The time loop of [`Simulation::integrate`](super::Simulation) for fixed steps, over the
    /// lanes.
    fn integrate(
        &mut self,
        recorders: &mut [&mut [&mut dyn Recorder]],
        periods: &[f64],
        alive: &mut [bool; LANES],
        outcomes: &mut [LaneOutcome],
    ) {
        let used = self.runs.len();
        let dt = self.time.step;
        let t_end = self.time.duration;
        let eps = 1e-9 * dt;
        let time_of = |k: u64, period: f64| (k as f64 * period).min(t_end);
        let mut next: Vec<u64> = vec![0; periods.len()];
        let model = Arc::clone(&self.models[0]);
        let mut interrupted = false;
        // the lanes alive when ended lanes were last refilled (a refilled lane computes its live
        // lane's numbers from then on, so it is refilled again only when another lane ends)
        let mut refilled = *alive;
        loop {
            if !alive[..used].iter().any(|&a| a) {
                break;
            }
            let t = self.state.t;
            let mut net = Engine::new(&model, &mut self.state, &mut self.exec);
            if !net.state.cursor.evaluated {
                net.first_stage();
                net.state.cursor.evaluated = true;
                for k in (0..used).filter(|&k| alive[k]) {
                    outcomes[k].stats.evaluations += 1;
                }
                if net.state.cursor.just_switched {
                    net.state.cursor.just_switched = false;
                    for k in 0..used {
                        if !alive[k] {
                            continue;
                        }
                        self.refresh(k);
                        let view = RunView::new(&self.models[k], &self.runs[k]);
                        if let Some(e) = recorders[k].iter_mut().find_map(|r| r.switched(t, &view).err()) {
                            self.end(k, e.into(), alive, outcomes);
                        }
                    }
                }
            }
            let at_end = t >= t_end - eps || interrupted;
            let due = |r: usize, next: &[u64]| at_end || (t - time_of(next[r], periods[r])).abs() <= eps;
            if (0..periods.len()).any(|r| due(r, &next)) {
                self.refresh_alive(alive);
                for k in 0..used {
                    if !alive[k] {
                        continue;
                    }
                    let view = RunView::new(&self.models[k], &self.runs[k]);
                    let error = if let Some((what, value)) = view.first_non_finite_output() {
                        Some(RunError::NonFinite { t, what, value })
                    } else if let Some((what, value, bound)) = view.first_out_of_bounds() {
                        Some(RunError::OutOfBounds { t, what, value, bound })
                    } else {
                        (0..periods.len())
                            .filter(|&r| due(r, &next))
                            .find_map(|r| recorders[k][r].sample(t, &view).err())
                            .map(RunError::from)
                    };
                    if let Some(e) = error {
                        self.end(k, e, alive, outcomes);
                    }
                }
                for r in 0..next.len() {
                    if due(r, &next) {
                        next[r] += 1;
                    }
                }
                for k in (0..used).filter(|&k| alive[k]) {
                    outcomes[k].stats.samples += 1;
                }
            }
            if at_end {
                break;
            }
            if *alive != refilled {
                self.refill_ended(alive);
                refilled = *alive;
            }
            let next_sample = (0..periods.len()).map(|r| time_of(next[r], periods[r])).fold(t_end, f64::min);
            let mut net = Engine::new(&model, &mut self.state, &mut self.exec);
            let (t_next, landed, switch) = take_grid_step(&mut net, t, next_sample, dt, t_end, eps);
            let blown = self.state.lanes_not_finite();
            for k in 0..used {
                if !(alive[k] && blown[k]) {
                    continue;
                }
                let i = self.state.first_non_finite_in_lane(k).unwrap_or(0);
                let value = self.state.x[i].0[k];
                let what = self.models[k].describe_state_index_with(&self.models[k].edges, i);
                self.end(k, RunError::NonFinite { t: t_next, what, value }, alive, outcomes);
            }
            if *alive != refilled {
                self.refill_ended(alive);
                refilled = *alive;
            }
            for k in (0..used).filter(|&k| alive[k]) {
                let stats = &mut outcomes[k].stats;
                stats.steps += 1;
                stats.evaluations += 3;
                stats.t_final = t_next;
            }
            let mut net = Engine::new(&model, &mut self.state, &mut self.exec);
            let ended = t_next >= t_end - eps;
            if landed && !ended && switch.is_some_and(|s| (s - t_next).abs() <= eps) {
                net.switch_graph();
                net.state.cursor.just_switched = true;
            }
            interrupted = self.stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed));
        }
        let t = self.state.t;
        for (k, o) in outcomes.iter_mut().enumerate() {
            if alive[k] && interrupted && t < t_end - eps {
                o.result = Err(RunError::Interrupted { t });
            }
        }
    }
}
