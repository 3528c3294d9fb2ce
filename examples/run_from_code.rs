//! Drive a run from code: load a spec, change it, run it with your own recorder next to the
//! summary, and read the results without any file.
//!
//! `cargo run --release --example run_from_code`

use cohort::prelude::*;
use cohort_plugins as _; // the paper's plugins must be linked for their names to resolve

/// A recorder of our own: the largest formation error after t = 10 s.
#[derive(Default)]
struct WorstAfter10s {
    worst: f64,
}

impl Recorder for WorstAfter10s {
    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), cohort::error::RecordError> {
        if t >= 10.0 {
            for i in 0..net.agent_count() {
                if let Some(e) = net.formation_error(i, t) {
                    self.worst = self.worst.max(e.norm());
                }
            }
        }
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // A variant of the paper's scenario: the observers start from 1 m instead of |d_ij|.
    let text = std::fs::read_to_string("specs/paper_section5.ron")?
        .replace("initial_range: Desired", "initial_range: Value(1.0)");
    let loaded = parse_spec(text, "paper_section5 (r0 = 1 m)")?;
    let network = Model::assemble(&loaded)?;
    println!("{} agents, state of dimension {}", network.agent_count(), network.state_dim());

    let mut sim = Simulation::new(network, loaded.spec.time.clone());
    let mut summary = SummaryRecorder::new("r0 = 1 m", loaded.spec.report.clone());
    let mut worst = WorstAfter10s::default();
    let stats = sim.run(&mut [&mut summary, &mut worst], |_t| {})?;

    println!("{} steps in {:.3} s", stats.steps, stats.wall_time.as_secs_f64());
    print!("{}", summary.summary().expect("the run was summarised").table());
    println!("largest formation error after 10 s: {:.2e} m", worst.worst);
    Ok(())
}
