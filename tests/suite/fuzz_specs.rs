//! A fuzz harness on stable Rust: proptest mutates the text and the values of the shipped specs
//! (deleting, inserting and duplicating text, negating numbers, putting extreme values in place
//! of numbers) and each mutant is loaded, assembled, estimated and, when valid and small, run
//! for ten steps. Nothing may panic; an error must say where (a line and column, or a field).
//!
//! The suite runs 300 cases; `COHORT_FUZZ_CASES=100000 cargo test --release --test suite fuzz_specs::
//! -- --nocapture` is the long run whose result `docs/reliability.md` reports.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use cohort::budget::{Limits, RunEstimate};
use cohort::error::SpecError;
use cohort::prelude::*;
use cohort_plugins as _;
use proptest::prelude::*;

/// The shipped specs the mutants come from (the 10^4-agent swarm is too large to run often).
const SPECS: [&str; 4] = [
    "specs/paper_section5.ron",
    "specs/integrator_chains.ron",
    "specs/quadrotor_ring.ron",
    "specs/mixed_thrust_axes.ron",
];

fn spec_path(k: usize) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(SPECS[k % SPECS.len()])
}

/// A change to a spec's text.
#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Insert(usize, String),
    Negate(usize),
    Duplicate(usize, usize),
    /// The k-th number of the text replaced by a value.
    Value(usize, String),
}

fn clamp(text: &str, k: usize) -> usize {
    let mut k = k % (text.len() + 1);
    while !text.is_char_boundary(k) {
        k -= 1;
    }
    k
}

/// The byte ranges of the numbers in a text (a digit run with its sign, point and exponent).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit() && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut j = i;
            while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.' || b[j] == b'e' || b[j] == b'-') {
                j += 1;
            }
            out.push((start, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn apply(text: &str, m: &Mutation) -> String {
    match m {
        Mutation::Delete(a, len) => {
            let (a, b) = (clamp(text, *a), clamp(text, a + len));
            format!("{}{}", &text[..a.min(b)], &text[b.max(a)..])
        }
        Mutation::Insert(a, s) => {
            let a = clamp(text, *a);
            format!("{}{}{}", &text[..a], s, &text[a..])
        }
        Mutation::Negate(k) => {
            let n = numbers(text);
            let (at, _) = n[k % n.len()];
            format!("{}-{}", &text[..at], &text[at..])
        }
        Mutation::Duplicate(a, len) => {
            let (a, b) = (clamp(text, *a), clamp(text, a + len));
            let (a, b) = (a.min(b), a.max(b));
            format!("{}{}{}", &text[..b], &text[a..b], &text[b..])
        }
        Mutation::Value(k, v) => {
            let n = numbers(text);
            let (a, b) = n[k % n.len()];
            format!("{}{}{}", &text[..a], v, &text[b..])
        }
    }
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let extreme = prop_oneof![
        Just("0"),
        Just("-1"),
        Just("0.0"),
        Just("-0.0"),
        Just("1e308"),
        Just("-1e308"),
        Just("1e-308"),
        Just("NaN"),
        Just("inf"),
        Just("-inf"),
        Just("4294967296"),
        Just("18446744073709551615"),
        Just("1e9"),
        Just("1e-9"),
        Just("3"),
    ]
    .prop_map(str::to_string);
    prop_oneof![
        (any::<usize>(), 1usize..40).prop_map(|(a, l)| Mutation::Delete(a, l)),
        (
            any::<usize>(),
            prop_oneof![
                Just("0".to_string()),
                Just("-".to_string()),
                Just(",".to_string()),
                Just("(".to_string()),
                Just("]".to_string()),
                Just("\"".to_string()),
                Just("\u{e9}".to_string()),
                Just("1e308".to_string()),
                Just("NaN".to_string()),
                "[a-z]{1,6}".prop_map(|s| s),
            ]
        )
            .prop_map(|(a, s)| Mutation::Insert(a, s)),
        any::<usize>().prop_map(Mutation::Negate),
        (any::<usize>(), 1usize..200).prop_map(|(a, l)| Mutation::Duplicate(a, l)),
        (any::<usize>(), extreme.clone()).prop_map(|(k, v)| Mutation::Value(k, v)),
        (any::<usize>(), extreme).prop_map(|(k, v)| Mutation::Value(k, v)),
    ]
}

/// What became of the mutants (printed at the end of a long run).
static RAN: AtomicUsize = AtomicUsize::new(0);
static REFUSED: AtomicUsize = AtomicUsize::new(0);
static UNLOCATED: AtomicUsize = AtomicUsize::new(0);
static TOO_LARGE: AtomicUsize = AtomicUsize::new(0);
static CASES: AtomicUsize = AtomicUsize::new(0);

/// Whether an error says where: a line and column, or the field it is about.
fn says_where(e: &SpecError) -> bool {
    match e {
        SpecError::Parse { .. } => true,
        SpecError::Invalid { location, field, .. } => location.is_some() || !field.is_empty(),
        SpecError::Io { .. } => true,
    }
}

/// Loads, assembles, estimates and runs a mutant for ten steps.
fn exercise(text: String, file: &Path) -> Result<(), String> {
    let loaded = match parse_spec(text, file) {
        Ok(l) => l,
        Err(e) => return refused(&e),
    };
    let net = match Model::assemble(&loaded) {
        Ok(n) => n,
        Err(e) => return refused(&e),
    };
    let estimate = RunEstimate::new(&loaded.spec, &net, true);
    if let Err(e) = Limits::default().check(&estimate, &loaded) {
        TOO_LARGE.fetch_add(1, Ordering::Relaxed);
        return refused(&e);
    }
    let mut time = loaded.spec.time.clone();
    time.duration = (10.0 * time.step).min(time.duration);
    time.sample_period = time.sample_period.max(time.step);
    if estimate.state_numbers > 1_000_000 {
        return Ok(());
    }
    let mut sim = Simulation::new(net, time);
    let mut summary = SummaryRecorder::new("fuzz", loaded.spec.report.clone());
    match sim.run(&mut [&mut summary], |_| {}) {
        Ok(_) | Err(RunError::NonFinite { .. } | RunError::OutOfBounds { .. }) => {
            RAN.fetch_add(1, Ordering::Relaxed);
            Ok(())
        }
        Err(e) => Err(format!("the run failed: {e}")),
    }
}

fn refused(e: &SpecError) -> Result<(), String> {
    if std::env::var("COHORT_FUZZ_VERBOSE").is_ok() {
        println!("refused: {e}");
    }
    REFUSED.fetch_add(1, Ordering::Relaxed);
    if !says_where(e) {
        UNLOCATED.fetch_add(1, Ordering::Relaxed);
        return Err(format!("an error that does not say where: {e}"));
    }
    Ok(())
}

fn cases() -> u32 {
    std::env::var("COHORT_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(300)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, .. ProptestConfig::default() })]

    /// No mutant makes cohort panic, and every refusal says where.
    #[test]
    fn mutated_specs_never_panic_and_every_error_says_where(spec in 0usize..SPECS.len(), m in mutation()) {
        let file = spec_path(spec);
        let text = std::fs::read_to_string(&file).expect("a shipped spec");
        let mutant = apply(&text, &m);
        let outcome = std::panic::catch_unwind(|| exercise(mutant, &file));
        let k = CASES.fetch_add(1, Ordering::Relaxed) + 1;
        if k == cases() as usize {
            println!(
                "fuzz: {k} cases: {} ran ten steps, {} refused ({} as too large), {} refused without saying where",
                RAN.load(Ordering::Relaxed),
                REFUSED.load(Ordering::Relaxed),
                TOO_LARGE.load(Ordering::Relaxed),
                UNLOCATED.load(Ordering::Relaxed)
            );
            // the harness fuzzes runs, not only the parser: many mutants must get to run
            prop_assert!(RAN.load(Ordering::Relaxed) * 10 >= k, "only {} of {k} mutants ran", RAN.load(Ordering::Relaxed));
        }
        prop_assert!(outcome.is_ok(), "panicked on {:?} of {}", m, SPECS[spec]);
        let result = outcome.unwrap_or(Ok(()));
        prop_assert!(result.is_ok(), "{:?} of {}: {}", m, SPECS[spec], result.unwrap_err());
    }
}
