//! The hot loop allocates nothing per step: a run twice as long makes exactly as many heap
//! allocations (they all happen when the run is set up), recorders included.

use crate::util;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use cohort::prelude::*;

struct Counting;

thread_local! {
    /// Allocations by this thread (tests run in parallel threads).
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    ALLOCATIONS.with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `Simulation::run` over `duration` seconds of the paper scenario.
fn allocations_during_run(duration: f64, record: bool) -> u64 {
    allocations_during(&util::paper_text(), duration, record, |_| {})
}

/// Allocations made by `Simulation::run` over `duration` seconds of `text`, a variant of the
/// paper scenario (five agents, 1 ms steps, 10 ms samples).
fn allocations_during(text: &str, duration: f64, record: bool, prepare: impl Fn(&mut Simulation)) -> u64 {
    let loaded = util::parse(text);
    let mut time = loaded.spec.time.clone();
    time.duration = duration;
    let net = Model::assemble(&loaded).unwrap();
    let mut sim = Simulation::new(net, time);
    prepare(&mut sim);
    let dir =
        std::env::temp_dir().join(format!("cohort-alloc-{}-{}-{duration}-{record}", std::process::id(), text.len()));
    let mut csv = CsvRecorder::new(&dir);
    let mut summary = SummaryRecorder::new("alloc", loaded.spec.report.clone());
    let before = ALLOCATIONS.with(Cell::get);
    let stats = if record {
        sim.run(&mut [&mut csv, &mut summary], |_| {}).unwrap()
    } else {
        sim.run(&mut [], |_| {}).unwrap()
    };
    let n = ALLOCATIONS.with(Cell::get) - before;
    // the run did its steps (1 ms each) to the end: a run that stopped or skipped its steps
    // would allocate as little
    assert_eq!(stats.t_final, duration, "the run reached {} s", stats.t_final);
    assert_eq!(stats.steps, (duration / 0.001).round() as u64, "{} steps in {duration} s", stats.steps);
    if record {
        // one row per agent and 10 ms sample, t = 0 included, with finite numbers
        let csv = std::fs::read_to_string(dir.join("agents.csv")).expect("agents.csv");
        assert_eq!(csv.lines().count(), 1 + 5 * (100 * duration as usize + 1));
        assert!(!csv.contains("NaN") && !csv.contains("inf"), "every number is finite");
    }
    std::fs::remove_dir_all(&dir).ok();
    n
}

#[test]
fn steps_allocate_nothing() {
    // 1 s and 2 s cross the same number of switches (none), so only the steps differ
    let (short, long) = (allocations_during_run(1.0, false), allocations_during_run(2.0, false));
    assert_eq!(short, long, "{} allocations per extra second", long as i64 - short as i64);
}

#[test]
fn sampling_into_csv_and_the_summary_allocates_nothing() {
    let (short, long) = (allocations_during_run(1.0, true), allocations_during_run(2.0, true));
    assert_eq!(short, long, "{} allocations per extra second", long as i64 - short as i64);
}

/// The AUV in a current with gusts (96 Fourier modes evaluated at each stage of each step): the
/// medium's field is evaluated in place, so the steps still allocate nothing.
#[test]
fn steps_through_a_gusty_current_allocate_nothing() {
    let text = util::paper_variant(&[(
        "world: (gravity: (0.0, 0.0, -9.81)),",
        r#"world: (gravity: (0.0, 0.0, -9.81), media: {"air": (), "water": (mean: (0.2, 0.0, 0.0), gusts: Some((intensity: 0.1, length_scale: 5.0, seed: Some(3))))}),"#,
    )]);
    let (short, long) = (allocations_during(&text, 1.0, true, |_| {}), allocations_during(&text, 2.0, true, |_| {}));
    assert_eq!(short, long, "{} allocations per extra second", long as i64 - short as i64);
}

/// A law computed outside the engine at every step (a `SampledLaw` of period = the step, setting
/// the quadrotors' `command_offset`) adds no allocation per call.
#[test]
fn a_sampled_law_called_at_every_step_allocates_nothing() {
    use cohort::run::RunView;
    use cohort::simulate::{HeldInputs, SampledLaw};

    /// δ_i = −0.1 v_i: a small damping on top of the paper's law, from the true velocities.
    struct Damping;
    impl SampledLaw for Damping {
        fn name(&self) -> &str {
            "damping"
        }
        fn period(&self) -> f64 {
            0.001
        }
        fn update(&mut self, _t: f64, run: &RunView<'_>, inputs: &mut HeldInputs) -> Result<(), String> {
            let mut set = 0;
            for i in 0..run.model().agent_count() {
                let v = run.body(i).velocity;
                if let Some(input) = run.model().external_inputs(i).next() {
                    inputs.set(i, &input, &[-0.1 * v.x, -0.1 * v.y, -0.1 * v.z])?;
                    set += 1;
                }
            }
            if set == 0 { Err("no agent has an input".into()) } else { Ok(()) }
        }
    }
    let text = util::paper_with_command_offsets();
    let attach = |sim: &mut Simulation| sim.add_sampled_law(Box::new(Damping)).unwrap();
    let (short, long) = (allocations_during(&text, 1.0, true, attach), allocations_during(&text, 2.0, true, attach));
    assert_eq!(short, long, "{} allocations per extra second", long as i64 - short as i64);
}
