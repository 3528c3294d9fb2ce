//! cohort's integration tests: one binary, one module per subject.
//!
//! Every file here used to be a test crate of its own, and each of the 33 linked cohort, its
//! plugins and the Rerun SDK; as modules of one crate they link once (the layout cargo and
//! rust-analyzer use for their own tests). Run one subject with its module path:
//!
//! ```sh
//! cargo test --release --test suite paper_claims::
//! ```
//!
//! `util` holds what several subjects share (the paper spec, toy plugins, reference
//! trajectories); `swarm_spec` is the benches' generator of large swarms.

mod util;

#[path = "../../benches/util/swarm_spec.rs"]
mod swarm_spec;

mod allocation;
mod bad_specs;
mod bearing_predictor;
mod cli;
mod contracts;
mod discrete_updates;
mod engine;
mod estimators;
mod excitation;
mod external_input;
mod formations;
mod fuzz_specs;
mod imperfections;
mod integrators;
mod lanes;
mod late_frames;
mod links;
mod media;
mod mixed_thrust_axes;
mod noise;
mod paper_claims;
mod paper_spec;
mod parquet_readback;
mod parquet_run;
mod plugin_registry;
mod protocol_variants;
mod python;
mod range_observer;
mod recording;
mod reference_trajectories;
mod reliability;
mod run_state;
mod sampled_law;
mod saturation;
mod schedules;
mod sensitivity;
mod separation;
mod slurm;
mod spec_errors;
mod spec_reuse;
mod spec_writer;
mod spline_route;
mod string_stability;
mod summary_honesty;
mod swarm_10k;
mod sweep;
mod sweep_promises;
mod team_view;
mod theorem1;
mod threads;
