//! A team of threads that evaluate one network together, evaluation after evaluation.
//!
//! An RK4 step is four evaluations, and a run is tens of thousands of them, each lasting a
//! millisecond or less on a network of a thousand agents. A general pool (rayon's) puts its
//! workers to sleep within microseconds of running out of work, and the caller blocks on a
//! lock while they work; waking a sleeping core costs tens of microseconds (far more in a
//! virtual machine), twice per evaluation, which ate most of what a second thread gained.
//!
//! So a network keeps its own team: the calling thread is member 0 and works too, the other
//! members are threads of their own that spin between evaluations (then yield, and park only
//! after [`PARK_AFTER`] without work, as at the end of a run). [`Team::run`] hands every member
//! the same job, runs member 0's share itself and returns when all are done. It allocates
//! nothing.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a member waits for the next job, spinning then yielding, before it parks.
const PARK_AFTER: Duration = Duration::from_millis(5);

/// Spins before a waiting thread starts yielding its core.
const SPINS: u32 = 1 << 12;

/// The job of one [`Team::run`]: called once on every member with its index.
type Job<'a> = dyn Fn(usize) + Sync + 'a;

/// What the members share.
struct Shared {
    /// The address of the current job's `&Job`, which lives on the stack of [`Team::run`]
    /// until every member has finished it.
    job: AtomicUsize,
    /// Bumped once per job; a member runs the job when it sees a new value.
    epoch: AtomicU64,
    /// Members (other than 0) that finished the current job.
    finished: AtomicUsize,
    /// Members parked on `wake`.
    sleeping: AtomicUsize,
    stop: AtomicBool,
    lock: Mutex<()>,
    wake: Condvar,
    /// The first panic of a member during the current job, re-raised by `run`.
    panic: Mutex<Option<Box<dyn Any + Send>>>,
}

/// The threads a network evaluates itself on: the caller, and `size - 1` others.
pub(crate) struct Team {
    /// None for the caller alone.
    shared: Option<Arc<Shared>>,
    members: Vec<JoinHandle<()>>,
}

impl Team {
    /// One thread: the caller's.
    pub fn single() -> Self {
        Team { shared: None, members: Vec::new() }
    }

    /// The caller and `size - 1` threads named `cohort-1`, `cohort-2`, ...
    pub fn new(size: usize) -> std::io::Result<Self> {
        let shared = Arc::new(Shared::new());
        let mut members = Vec::with_capacity(size.saturating_sub(1));
        for id in 1..size.max(1) {
            let own = Arc::clone(&shared);
            let spawned = std::thread::Builder::new().name(format!("cohort-{id}")).spawn(move || own.serve(id));
            match spawned {
                Ok(handle) => members.push(handle),
                Err(e) => {
                    // the team drops here, stopping the members already started
                    drop(Team { shared: Some(shared), members });
                    return Err(e);
                }
            }
        }
        Ok(Team { shared: Some(shared), members })
    }

    /// The number of threads, the caller's included.
    pub fn size(&self) -> usize {
        self.members.len() + 1
    }

    /// Runs `job(id)` for every member id in `0..size()`, member 0 on the calling thread, and
    /// returns when every member has returned. A member's panic is re-raised here. (`&mut`: one
    /// job at a time.)
    pub fn run(&mut self, job: &Job<'_>) {
        let Some(s) = self.shared.as_deref().filter(|_| !self.members.is_empty()) else {
            job(0);
            return;
        };
        let handle: &Job<'_> = job;
        // The members read the job through this pointer only between the epoch's bump below and
        // their `finished` increment, and `run` returns only after every increment: the job
        // outlives every use.
        s.job.store(&handle as *const &Job<'_> as usize, Ordering::Relaxed);
        s.finished.store(0, Ordering::Relaxed);
        s.epoch.fetch_add(1, Ordering::SeqCst);
        if s.sleeping.load(Ordering::SeqCst) > 0 {
            let _guard = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            s.wake.notify_all();
        }
        let own = catch_unwind(AssertUnwindSafe(|| job(0)));
        let others = self.members.len();
        wait_until(|| s.finished.load(Ordering::Acquire) == others);
        if let Err(payload) = own {
            resume_unwind(payload);
        }
        if let Some(payload) = s.panic.lock().unwrap_or_else(|e| e.into_inner()).take() {
            resume_unwind(payload);
        }
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        let Some(s) = self.shared.as_deref() else { return };
        s.stop.store(true, Ordering::SeqCst);
        {
            let _guard = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            s.wake.notify_all();
        }
        for member in self.members.drain(..) {
            let _ = member.join();
        }
    }
}

impl Shared {
    fn new() -> Self {
        Shared {
            job: AtomicUsize::new(0),
            epoch: AtomicU64::new(0),
            finished: AtomicUsize::new(0),
            sleeping: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
            lock: Mutex::new(()),
            wake: Condvar::new(),
            panic: Mutex::new(None),
        }
    }

    /// The loop of member `id`: wait for a new epoch, run the job, count itself finished.
    fn serve(&self, id: usize) {
        let mut seen = 0u64;
        loop {
            let Some(epoch) = self.next_epoch(seen) else { return };
            seen = epoch;
            let address = self.job.load(Ordering::Relaxed);
            // SAFETY: `run` stored the address of a `&Job` that stays alive until this member
            // increments `finished` (the epoch's SeqCst bump orders the store before our read).
            let job: &Job<'_> = unsafe { *(address as *const &Job<'_>) };
            if let Err(payload) = catch_unwind(AssertUnwindSafe(|| job(id))) {
                self.panic.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert(payload);
            }
            self.finished.fetch_add(1, Ordering::Release);
        }
    }

    /// Waits for an epoch other than `seen`: spinning, then yielding, then parked. `None` when
    /// the team stops.
    fn next_epoch(&self, seen: u64) -> Option<u64> {
        let started = Instant::now();
        let mut spins = 0u32;
        loop {
            if self.stop.load(Ordering::Acquire) {
                return None;
            }
            let epoch = self.epoch.load(Ordering::SeqCst);
            if epoch != seen {
                return Some(epoch);
            }
            if spins < SPINS {
                spins += 1;
                std::hint::spin_loop();
            } else if started.elapsed() < PARK_AFTER {
                std::thread::yield_now();
            } else {
                let guard = self.lock.lock().unwrap_or_else(|e| e.into_inner());
                self.sleeping.fetch_add(1, Ordering::SeqCst);
                // Re-checked under the lock after counting ourselves asleep: `run` bumps the
                // epoch before it reads `sleeping`, so either it sees us and notifies (taking
                // the lock, hence after we wait) or we see its epoch here.
                let guard = self
                    .wake
                    .wait_while(guard, |_| {
                        self.epoch.load(Ordering::SeqCst) == seen && !self.stop.load(Ordering::SeqCst)
                    })
                    .unwrap_or_else(|e| e.into_inner());
                self.sleeping.fetch_sub(1, Ordering::SeqCst);
                drop(guard);
                spins = 0;
            }
        }
    }
}

/// A barrier for the members of one job, spinning (they wait for microseconds at most).
pub(crate) struct SpinBarrier {
    arrived: AtomicUsize,
    threads: usize,
}

impl SpinBarrier {
    pub fn new(threads: usize) -> Self {
        SpinBarrier { arrived: AtomicUsize::new(0), threads }
    }

    /// Returns once all `threads` members have called it.
    pub fn wait(&self) {
        self.arrived.fetch_add(1, Ordering::AcqRel);
        wait_until(|| self.arrived.load(Ordering::Acquire) >= self.threads);
    }
}

/// Spins (then yields) until `done()`: for waits of microseconds, between members of one job.
#[inline]
pub(crate) fn wait_until(done: impl Fn() -> bool) {
    let mut spins = 0u32;
    while !done() {
        if spins < SPINS {
            spins += 1;
            std::hint::spin_loop();
        } else {
            std::thread::yield_now();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicU64;

    #[test]
    fn every_member_runs_each_job_once_and_run_returns_after_all() {
        let mut team = Team::new(3).expect("threads start");
        assert_eq!(team.size(), 3);
        let counts: Vec<AtomicU64> = (0..3).map(|_| AtomicU64::new(0)).collect();
        for round in 0..1000u64 {
            team.run(&|id| {
                counts[id].fetch_add(round + 1, Ordering::Relaxed);
            });
            // every member's share is in before run returns
            let expected = (round + 1) * (round + 2) / 2;
            assert!(counts.iter().all(|c| c.load(Ordering::Relaxed) == expected), "round {round}");
        }
    }

    #[test]
    fn parked_members_wake_for_the_next_job() {
        let mut team = Team::new(2).expect("threads start");
        let hits = AtomicU64::new(0);
        for _ in 0..3 {
            // long enough for the second member to park
            std::thread::sleep(PARK_AFTER * 3);
            team.run(&|_| {
                hits.fetch_add(1, Ordering::Relaxed);
            });
        }
        assert_eq!(hits.load(Ordering::Relaxed), 6);
    }

    #[test]
    fn a_members_panic_reaches_the_caller_after_the_others_finish() {
        let mut team = Team::new(2).expect("threads start");
        let finished = AtomicU64::new(0);
        let caught = catch_unwind(AssertUnwindSafe(|| {
            team.run(&|id| {
                if id == 1 {
                    panic!("member 1 fails");
                }
                finished.fetch_add(1, Ordering::Relaxed);
            })
        }));
        let message = caught.expect_err("the panic is re-raised").downcast::<&str>().map(|m| *m);
        assert_eq!(message.ok(), Some("member 1 fails"));
        assert_eq!(finished.load(Ordering::Relaxed), 1);
        // the team still works
        team.run(&|_| {
            finished.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(finished.load(Ordering::Relaxed), 3);
    }

    #[test]
    fn one_member_runs_on_the_caller() {
        let mut team = Team::single();
        assert_eq!(team.size(), 1);
        let caller = std::thread::current().id();
        team.run(&|id| {
            assert_eq!(id, 0);
            assert_eq!(std::thread::current().id(), caller);
        });
    }
}
