//! What `check` can tell of a run before it starts: where the reference and the formation ask a
//! vehicle for what it cannot give ([`cohort::preflight`]).

use std::fmt::Write as _;

use cohort::preflight::{DemandWarning, angle_warnings};
use cohort::prelude::*;

use super::seconds;

/// The preflight's warnings for a run of `duration` s sampled every `sample_period` s.
pub fn warnings(net: &Model, duration: f64, sample_period: f64) -> Vec<DemandWarning> {
    cohort::preflight::run_demand_warnings(net, duration, sample_period)
}

/// The warnings in words, one paragraph per agent (nothing without warnings).
pub fn describe_warnings(out: &mut String, net: &Model, warnings: &[DemandWarning], duration: f64) {
    let angles = angle_warnings(net);
    let unfelt = net.unfelt_media();
    if warnings.is_empty() && angles.is_empty() && unfelt.is_empty() {
        return;
    }
    let names = net.agent_names();
    let _ = writeln!(out, "\nwarnings");
    for medium in unfelt {
        let _ = writeln!(
            out,
            "  warning: `world.media` declares `{medium}`, which no vehicle feels: no plant names it as its `medium`, or those that do have no drag, so its flow changes nothing"
        );
        let _ = writeln!(
            out,
            "    remedy: give the plants that move through it `medium: \"{medium}\"` (with a linear drag), or remove it"
        );
    }
    for w in angles.iter().take(super::SHOWN) {
        let senders: Vec<&str> = w.senders.iter().map(|&j| names[j].as_str()).collect();
        let _ = writeln!(
            out,
            "  warning: `{}` brings its yaw to consensus with every neighbour, and may hear `{}`, whose law does not control its yaw: {} yaw follows its course and winds as it turns, and `{}` would follow it",
            names[w.receiver],
            senders.join("`, `"),
            if senders.len() == 1 { "that" } else { "their" },
            names[w.receiver]
        );
        let _ = writeln!(
            out,
            "    remedy: `angle_neighbors: SameAngle` on the formation laws (only the neighbours that control the same angle enter the angle consensus)"
        );
    }
    if angles.len() > super::SHOWN {
        let _ = writeln!(
            out,
            "  ... and {} more agents whose yaw consensus hears such agents",
            angles.len() - super::SHOWN
        );
    }
    for w in warnings {
        let _ = writeln!(
            out,
            "  warning: `{}` at t = {} s: {}; for {} s of the {} s run in all",
            net.agent_names()[w.agent],
            seconds(w.first),
            w.issue.what,
            seconds(w.duration.min(duration)),
            seconds(duration)
        );
        let _ = writeln!(out, "    remedy: {}", w.issue.remedy);
    }
    if !warnings.is_empty() {
        let _ = writeln!(
            out,
            "  (the demands above are the reference and the formation's feedforward, before the closed loop)"
        );
    }
}
