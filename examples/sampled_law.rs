//! A law computed outside the engine at fixed times, written in Rust: the digital consensus of
//! `specs/digital_consensus.ron`,
//!
//! ```text
//! u_i(t) = −g Σ_j a_ij (x_i(t_k) − x_j(t_k))   on [t_k, t_k + T)
//! ```
//!
//! set every T seconds into the agents' `External` inputs `chain_input` and held in between
//! (`SampledLaw`). It prints the final states as JSON, so that the same law written in Python
//! (`@cohort.protocol`) can be compared with it to the bit (the Python package's tests do).
//!
//! `cargo run --release --example sampled_law [-- SPEC [GAIN [PERIOD]]]`

use cohort::prelude::*;
use cohort::simulate::{HeldInputs, SampledLaw};
use cohort_plugins as _; // the paper's plugins must be linked for their names to resolve

/// The sampled consensus law on every agent's `chain_state` (x first), into `chain_input`.
struct DigitalConsensus {
    gain: f64,
    period: f64,
    /// x_i(t_k) of every agent, and u_i: kept between calls so that a call allocates nothing.
    x: Vec<f64>,
    u: Vec<f64>,
}

impl SampledLaw for DigitalConsensus {
    fn name(&self) -> &str {
        "digital consensus"
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn update(&mut self, _t: f64, run: &RunView<'_>, inputs: &mut HeldInputs) -> Result<(), String> {
        let model = run.model();
        let n = model.agent_count();
        let state = model.layouts().agent.find("chain_state").ok_or("no agent writes `chain_state`")?;
        let dim = model.external_inputs(0).find(|e| e.name == "chain_input").ok_or("no input `chain_input`")?;
        let d = dim.initial.len();
        self.x.clear();
        for i in 0..n {
            self.x.extend_from_slice(&run.agent_bus(i)[state.offset..state.offset + d]);
        }
        self.u.clear();
        self.u.resize(n * d, 0.0);
        for i in 0..n {
            for e in run.active_topology().in_edges(i).iter().filter(|e| !e.reference) {
                let j = e.sender as usize;
                for c in 0..d {
                    self.u[i * d + c] -= self.gain * e.weight * (self.x[i * d + c] - self.x[j * d + c]);
                }
            }
        }
        for i in 0..n {
            let input = model.external_inputs(i).find(|e| e.name == "chain_input").ok_or("no input `chain_input`")?;
            inputs.set(i, &input, &self.u[i * d..(i + 1) * d])?;
        }
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args.first().map_or("specs/digital_consensus.ron", String::as_str);
    let gain: f64 = args.get(1).map_or(Ok(2.0), |g| g.parse())?;
    let period: f64 = args.get(2).map_or(Ok(0.1), |p| p.parse())?;
    let loaded = load_spec(path)?;
    let model = Model::assemble(&loaded)?;
    let mut sim = Simulation::new(model, loaded.spec.time.clone());
    sim.add_sampled_law(Box::new(DigitalConsensus { gain, period, x: Vec::new(), u: Vec::new() }))?;
    sim.run(&mut [], |_| {})?;
    let x: Vec<String> = sim.state().iter().map(|v| format!("{v:?}")).collect();
    println!("{{\"t\": {:?}, \"x\": [{}]}}", sim.t(), x.join(", "));
    Ok(())
}
