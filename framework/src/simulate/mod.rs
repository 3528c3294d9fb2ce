//! Running a model: the time grid, switching, sampling and the checks that keep a run honest.
//!
//! A [`Simulation`] owns one run of a shared [`Model`]: its [`RunState`], the [`Executor`] that
//! evaluates it and the spec's time. [`run`](Simulation::run) integrates to the end with
//! recorders; [`advance`](Simulation::advance) integrates to a given time and stops there, so
//! that another program can step the run, look at it ([`view`](Simulation::view)), change an
//! input and go on; [`snapshot`](Simulation::snapshot) and [`restore`](Simulation::restore)
//! copy the run state out and back; [`reset`](Simulation::reset) starts again from x(0).
//! [`add_sampled_law`](Simulation::add_sampled_law) attaches a law computed outside the
//! engine at fixed times ([`SampledLaw`]).

mod adaptive;
mod duals;
mod external_inputs;
mod lanes;
mod sampled_law;
mod time_loop;

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use crate::error::RunError;
use crate::model::Model;
use crate::random::RunSeed;
use crate::record::Recorder;
use crate::run::engine::Engine;
use crate::run::{Executor, RunState, RunView, Threads};
use crate::spec::TimeSpec;

use adaptive::Adaptive;
pub use duals::{DualMismatch, DualSimulation};
pub use external_inputs::InputError;
pub use lanes::{LaneOutcome, LaneSimulation};
pub use sampled_law::{HeldInputs, SampledLaw};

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
    /// 1 + 4·steps for RK4, 1 + 7·steps + 6·rejected_steps for Dormand–Prince; and one more
    /// at each time the sampled laws set their inputs ([`SampledLaw`]).
    pub evaluations: u64,
    /// Sampling times (at which at least one recorder sampled).
    pub samples: u64,
    /// The simulated time reached, s.
    pub t_final: f64,
    /// Wall-clock time of the run (integration and recording).
    pub wall_time: Duration,
}

/// One run of a model, with its time grid.
pub struct Simulation {
    model: Arc<Model>,
    state: RunState,
    exec: Executor,
    time: TimeSpec,
    stop: Option<Arc<AtomicBool>>,
    last: RunStats,
    /// The Dormand–Prince stepper's buffers, with that integrator.
    adaptive: Option<Adaptive>,
    /// The state at the start of the last step, to retake a step that blows up.
    start: Vec<f64>,
    /// The laws computed outside the engine ([`SampledLaw`]), and what they set at one time.
    laws: Vec<Box<dyn SampledLaw>>,
    held: HeldInputs,
}

impl Simulation {
    /// Prepares a run of `model` with the spec's seed: computes x(0).
    pub fn new(model: impl Into<Arc<Model>>, time: TimeSpec) -> Self {
        let model = model.into();
        let exec = Executor::new(&model);
        Self::with_executor(model, time, exec)
    }

    /// Prepares a run of `model` on `threads` threads (see [`Threads`]): computes x(0) there.
    pub fn with_threads(model: impl Into<Arc<Model>>, time: TimeSpec, threads: Threads) -> Result<Self, String> {
        let model = model.into();
        let mut exec = Executor::new(&model);
        exec.set_threads(&model, threads)?;
        Ok(Self::with_executor(model, time, exec))
    }

    fn with_executor(model: Arc<Model>, time: TimeSpec, mut exec: Executor) -> Self {
        let seed = model.seed();
        let mut state = RunState::new(&model, seed);
        Engine::new(&model, &mut state, &mut exec).start();
        let adaptive = Adaptive::for_time(&time, model.state_dim());
        let start = vec![0.0; model.state_dim()];
        Simulation {
            model,
            state,
            exec,
            time,
            stop: None,
            last: RunStats::default(),
            adaptive,
            start,
            laws: Vec::new(),
            held: HeldInputs::default(),
        }
    }

    /// Stops the run at the first step boundary after `flag` is set (by a Ctrl-C handler, say):
    /// every recorder takes a last sample there and is finished, and the run returns
    /// [`RunError::Interrupted`].
    pub fn stop_when(&mut self, flag: Arc<AtomicBool>) {
        self.stop = Some(flag);
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The model, shared (another run of it needs no new assembly).
    pub fn shared_model(&self) -> Arc<Model> {
        Arc::clone(&self.model)
    }

    /// The run as it is now: everything the last evaluation computed.
    pub fn view(&self) -> RunView<'_> {
        RunView::new(&self.model, &self.state)
    }

    /// The state vector x at the run's time.
    pub fn state(&self) -> &[f64] {
        self.state.x()
    }

    /// The run's time, s.
    pub fn t(&self) -> f64 {
        self.state.t()
    }

    /// The spec's time: step, duration, sampling, integrator.
    pub fn time(&self) -> &TimeSpec {
        &self.time
    }

    /// Evaluates on `threads` threads (see [`Threads`]); the outputs of a run do not depend on
    /// it. When a team cannot start, the run goes on with the calling thread alone.
    pub fn set_threads(&mut self, threads: Threads) -> Result<(), String> {
        self.exec.set_threads(&self.model, threads)
    }

    /// The number of threads evaluations run on.
    pub fn threads(&self) -> usize {
        self.exec.threads()
    }

    /// How many agents each thread evaluates in the model's graph `k`, and how many of its
    /// fresh edges join agents of different threads.
    pub fn thread_split(&mut self, k: usize) -> (Vec<usize>, usize) {
        let topology = self.state.topology(&self.model, k).clone();
        self.exec.split(&self.model, &topology)
    }

    /// A copy of the run's state: [`restore`](Simulation::restore) it to go on from here again.
    pub fn snapshot(&self) -> RunState {
        self.state.clone()
    }

    /// Makes `state` (a snapshot of a run of this model) the run's state.
    pub fn restore(&mut self, state: RunState) -> Result<(), RunError> {
        if state.x().len() != self.model.state_dim() || state.node_keys.len() != self.model.node_count() {
            return Err(RunError::Setup("the state restored is not that of a run of this model".into()));
        }
        self.state = state;
        if self.state.cursor.evaluated {
            // the first stage's k1 is the executor's, not the state's
            Engine::new(&self.model, &mut self.state, &mut self.exec).recompute_first_stage();
        }
        Ok(())
    }

    /// Starts the run again from x(0), with the spec's seed or `seed`. A model whose parts drew
    /// from the seed when they were built (a `RandomSwitching` schedule without a seed of its
    /// own) keeps those draws: assemble it again to change them.
    pub fn reset(&mut self, seed: Option<u64>) {
        let seed = seed.map(RunSeed).unwrap_or(self.model.seed());
        self.state = RunState::new(&self.model, seed);
        Engine::new(&self.model, &mut self.state, &mut self.exec).start();
        self.last = RunStats::default();
    }

    /// Runs from the run's time (t = 0 for a new simulation) to the spec's duration with fixed
    /// RK4 steps (or adaptive Dormand–Prince steps, as `time.integrator` says), never stepping
    /// over a switching time, a recorder's sampling time or a sampled part's (a step that would
    /// cross one is shortened to end on it; the grid then restarts there). Samples are taken at
    /// t = 0, every sample period, and at the end, each from an evaluation of F at exactly that
    /// (t, x), after any switch at t; a switch at the final time is not made (the last graph
    /// holds on [t_k, t_end]).
    ///
    /// The run stops with [`RunError::NonFinite`] as soon as the state or a recorded signal is
    /// NaN or infinite (naming where it began), with [`RunError::OutOfBounds`] when a sample
    /// leaves the model's bounds, and with [`RunError::Interrupted`] when asked to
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
            if let Err(e) = r.start(&RunView::new(&self.model, &self.state)) {
                result = Err(e.into());
                break;
            }
        }
        if result.is_ok() {
            result = self.integrate(self.time.duration, recorders, &mut stats, &mut progress);
        }
        for r in recorders.iter_mut() {
            let finished = r.finish(&RunView::new(&self.model, &self.state));
            if result.is_ok() {
                result = finished.map_err(RunError::from);
            }
        }
        stats.wall_time = started.elapsed();
        self.last = stats.clone();
        result.map(|()| stats)
    }

    /// Integrates from the run's time to `until` (at most the spec's duration) without
    /// recorders, and evaluates the run there, so that [`view`](Simulation::view) shows
    /// (until, x(until)). The steps are those of one whole run, and the run stops on `until`
    /// by shortening the step that would cross it: a run advanced in chunks that end on its own
    /// grid (multiples of the step since the last switching or sampling time, or those times
    /// themselves) computes the same numbers, bit for bit, as one that is not stopped. Where it
    /// stops, it checks what a recorder's sample checks: the recorded signals are finite
    /// ([`RunError::NonFinite`]) and within the spec's bounds ([`RunError::OutOfBounds`]).
    pub fn advance(&mut self, until: f64) -> Result<RunStats, RunError> {
        let started = Instant::now();
        let mut stats = RunStats::default();
        let mut result = self.integrate(until, &mut [], &mut stats, &mut |_| {});
        if result.is_ok() {
            // what a recorder's sample would check, at the time the run stops
            let (t, view) = (self.state.t(), RunView::new(&self.model, &self.state));
            if let Some((what, value)) = view.first_non_finite_output() {
                result = Err(RunError::NonFinite { t, what, value });
            } else if let Some((what, value, bound)) = view.first_out_of_bounds() {
                result = Err(RunError::OutOfBounds { t, what, value, bound });
            }
        }
        stats.wall_time = started.elapsed();
        self.last = stats.clone();
        result.map(|()| stats)
    }

    /// What the last run (or advance) did, also when it stopped with an error (the time it
    /// reached, its steps and samples).
    pub fn last_run(&self) -> &RunStats {
        &self.last
    }
}
