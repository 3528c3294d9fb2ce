//! The warnings of a summary: what a run did that it should not have, in sentences, for
//! `summary.json`'s `warnings` and the printed summary's `warning:` lines.

use super::types::Summary;

/// The warnings of a finished summary: each flag raised together with a peak of the part that
/// raised it (the attitude resolution clipped its arcsin argument: the desired attitude did not
/// realise the demanded acceleration while it was raised), then two agents closer than the
/// report's safety radius.
pub(super) fn warnings(s: &Summary) -> Vec<String> {
    let mut out = Vec::new();
    for f in s.flags.iter().filter(|f| !f.peaks.is_empty()) {
        let peaks: Vec<String> =
            f.peaks.iter().map(|(k, p)| format!("|{k}| up to {:.3} (at {:.3} s)", p.value, p.t)).collect();
        out.push(format!(
            "{} raised `{}` from {:.3} s to {:.3} s, in {} samples ({:.3} s in all), with {}",
            f.agent,
            f.flag,
            f.first,
            f.last,
            f.samples,
            f.time_raised,
            peaks.join(", ")
        ));
    }
    if let Some(sep) = s.separation.as_ref().filter(|sep| sep.below_safety_radius)
        && let Some(r) = sep.safety_radius
    {
        out.push(format!(
            "{} and {} came within {:.3} m of each other at {:.3} s, below the safety radius of {r} m (two agents were closer than it in {} samples, first at {:.3} s)",
            sep.agents[0],
            sep.agents[1],
            sep.min_distance,
            sep.t,
            sep.samples_below,
            sep.first_below.unwrap_or(sep.t)
        ));
    }
    out
}
