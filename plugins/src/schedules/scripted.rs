//! Graphs switched at given times.

use serde::{Deserialize, Serialize};

use cohort::graph::GraphSpec;
use cohort::prelude::*;
use cohort::schedule::Outline;

use super::SwitchingSequence;

/// Switches among named graphs at scripted times: `sequence: [(0.0, "G1"), (3.2, "G2"), …]`,
/// each graph active from its time until the next.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScriptedSpec {
    /// The graphs, by their names.
    pub graphs: Vec<GraphSpec>,
    /// (time, graph name): strictly increasing times, the first one 0, s.
    pub sequence: Vec<(f64, String)>,
}

#[cohort::plugin("Scripted", contract = &[])]
impl ScheduleSpec for ScriptedSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn GraphSchedule>, BuildError> {
        let graphs = super::build_graphs(&self.graphs, outline.agents)?;
        if self.sequence.is_empty() {
            return Err(BuildError::field("sequence", "must give at least the graph at t = 0: [(0.0, \"G1\")]"));
        }
        let names: Vec<String> = self.graphs.iter().map(|g| g.name.clone()).collect();
        let (mut times, mut index) = (Vec::new(), Vec::new());
        for (k, (t, name)) in self.sequence.iter().enumerate() {
            let field = format!("sequence[{k}]");
            if !t.is_finite() || (k == 0 && *t != 0.0) || times.last().is_some_and(|last| t <= last) {
                return Err(BuildError::field(
                    field,
                    format!("time {t}: the times must be finite, strictly increasing and start at 0"),
                ));
            }
            let g = names.iter().position(|n| n == name).ok_or_else(|| {
                BuildError::field(
                    &field,
                    format!("names `{name}`, which is not a graph; the graphs are {}", cohort::graph::list(&names)),
                )
            })?;
            times.push(*t);
            index.push(g);
        }
        Ok(Box::new(SwitchingSequence::new(graphs, times, index)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(sequence: &[(f64, &str)]) -> ScriptedSpec {
        let g = |name: &str| GraphSpec { name: name.into(), receives: Default::default() };
        ScriptedSpec {
            graphs: vec![g("A"), g("B")],
            sequence: sequence.iter().map(|(t, n)| (*t, n.to_string())).collect(),
        }
    }

    #[test]
    fn follows_its_script() {
        let agents = vec!["a".to_string()];
        let outline = Outline { agents: &agents, leaders: &[0], duration: 10.0, seed: Default::default() };
        let s = spec(&[(0.0, "A"), (0.7, "B"), (2.5, "A")]).build(&outline).unwrap();
        assert_eq!([0.0, 0.69, 0.7, 2.0, 2.5, 9.0].map(|t| s.graph_at(t)), [0, 0, 1, 1, 0, 0]);
        assert_eq!(s.switches_until(10.0), vec![0.7, 2.5]);
        assert!(spec(&[(0.5, "A")]).build(&outline).is_err());
        assert!(spec(&[(0.0, "A"), (1.0, "B"), (1.0, "A")]).build(&outline).is_err());
        let e = spec(&[(0.0, "C")]).build(&outline).err().unwrap().to_string();
        assert!(e.contains("`C`") && e.contains("`A`, `B`"), "{e}");
    }
}
