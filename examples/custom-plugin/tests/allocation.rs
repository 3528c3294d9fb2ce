//! The unicycles' parts allocate nothing per step: running the example spec twice as long makes
//! exactly as many heap allocations (they all happen when the run is set up).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use cohort::prelude::*;

use cohort_example_unicycle as _;
use cohort_plugins as _;

struct Counting;

thread_local! {
    /// Allocations by this thread (tests run in parallel threads).
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `Simulation::run` over `duration` seconds of the example spec.
fn allocations_during_run(duration: f64) -> u64 {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("spec.ron");
    let loaded = load_spec(path).unwrap_or_else(|e| panic!("the example spec loads: {e}"));
    let mut time = loaded.spec.time.clone();
    time.duration = duration;
    let network = Model::assemble(&loaded).unwrap_or_else(|e| panic!("the example spec assembles: {e}"));
    let mut sim = Simulation::new(network, time);
    let before = ALLOCATIONS.with(Cell::get);
    sim.run(&mut [], |_| {}).unwrap_or_else(|e| panic!("the run completes: {e}"));
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn steps_allocate_nothing() {
    let (short, long) = (allocations_during_run(1.0), allocations_during_run(2.0));
    assert_eq!(short, long, "{} allocations per extra second", long as i64 - short as i64);
}
