//! A formation given as one offset p_i per agent, relative to the formation's origin (the
//! reference). The paper's inverted pyramid is p_1 = 0, p_2 = (5, 0, 0), p_3 = (5, −5, 0),
//! p_4 = (0, −5, 0), p_5 = (2.5, −2.5, −15).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use cohort::formation::ConstantFormation;
use cohort::parameter::Parameter;
use cohort::prelude::*;
use cohort::schedule::Outline;

/// Desired offsets p_i given per agent, relative to the formation's origin (the reference):
/// d_ij = p_i − p_j.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OffsetsSpec {
    /// p_i for every agent, m (each number a parameter a sensitivity run can differentiate
    /// with respect to).
    pub offsets: BTreeMap<String, [Parameter; 3]>,
}

#[cohort::plugin("Offsets", contract = &[])]
impl FormationSpec for OffsetsSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn Formation>, BuildError> {
        let agents = outline.agents;
        let by_name = cohort::graph::index_of(agents);
        for name in self.offsets.keys() {
            if !by_name.contains_key(name.as_str()) {
                return Err(BuildError::field(
                    format!("offsets.{name}"),
                    format!("names `{name}`, which is not an agent; the agents are {}", cohort::graph::list(agents)),
                ));
            }
        }
        let mut flat = Vec::with_capacity(3 * agents.len());
        for a in agents {
            let p = self.offsets.get(a).ok_or_else(|| {
                BuildError::field("offsets", format!("has no offset for agent `{a}`; every agent needs one"))
            })?;
            ensure_all_finite(&format!("offsets.{a}"), &p.map(Parameter::value))?;
            flat.extend_from_slice(p);
        }
        Ok(Box::new(ConstantFormation::with_parameters(3, flat)))
    }
}
