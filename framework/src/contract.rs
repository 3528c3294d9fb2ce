//! Signal contracts: what a plugin reads and writes on each bus, declared with its registration.
//!
//! A part declares its signals when it is built ([`crate::build::BuildContext`]), and only then:
//! until a spec names it, nobody can see what it needs. A *contract* says the same thing ahead
//! of time, as data, next to the plugin's registration:
//!
//! ```ignore
//! const CONTRACT: &[SignalUse] = &[
//!     SignalUse::read::<[f64; 2]>(Bus::Agent, "unicycle_input", "m/s, rad/s"),
//!     SignalUse::write::<Vector3<f64>>(Bus::Message, "kinematic_velocity", "m/s"),
//!     SignalUse::write::<Vector3<f64>>(Bus::Message, "euler", "rad").from_state(),
//! ];
//! #[cohort::plugin("Unicycle", contract = CONTRACT)]
//! impl PlantSpec for UnicycleSpec { /* fn build … */ }
//! ```
//!
//! `cohort list-plugins` and `docs/spec-reference.md` print every contract, so that a plugin
//! author sees what a plant must publish for the paper's laws to receive from it; assembly uses
//! them to say which known plugins provide a signal that nothing in the network writes
//! ([`providers`]).
//!
//! A contract cannot drift from `build`: every time a part registered with `#[cohort::plugin]`
//! is built (in a network or a [`crate::harness::Harness`]), what it declared is compared with
//! its contract ([`compare`], through [`ContractScope`]), and a difference is a
//! [`BuildError::Contract`](crate::error::BuildError::Contract) that names the plugin, the
//! signal, and what differs. [`verify`] makes the same comparison over an assembled network.

use crate::registry::Kind;
use crate::signal::Bus;
use crate::signal_use::{Access, Senders};
pub use crate::signal_use::{Difference, Dim, SignalUse, WRAPPED};

impl SignalUse {
    /// The notes of the line: which senders, state-derived, when.
    pub fn notes(&self, kind: Kind) -> String {
        let mut notes = Vec::new();
        match (self.bus, self.access) {
            (Bus::Message, Access::Read) => match self.from {
                Senders::All => notes.push("from every sender".to_string()),
                Senders::Agents => notes.push("from agents only".to_string()),
                Senders::References => notes.push("from the reference only".to_string()),
            },
            (Bus::Message, Access::Write) if kind == Kind::Reference => notes.push("a function of time".into()),
            (Bus::Message, Access::Write) if self.from_state => notes.push("from its state".into()),
            (Bus::Message, Access::Write) => notes.push("from its inputs".into()),
            _ => {}
        }
        if let Some(w) = self.when {
            notes.push(format!("only {w}"));
        }
        notes.join("; ")
    }
}

/// The registered plugins whose contracts write `name` on `bus` (with their kinds), by kind then
/// name: what a spec could add when nothing writes a signal some part reads.
pub fn providers(bus: Bus, name: &str) -> Vec<(Kind, &'static str)> {
    let mut out: Vec<(Kind, &'static str)> = crate::registry::plugins()
        .into_iter()
        .filter(|p| {
            p.contract.is_some_and(|c| c.iter().any(|s| s.bus == bus && s.access == Access::Write && s.name == name))
        })
        .map(|p| (p.kind, p.name))
        .collect();
    out.sort();
    out.dedup();
    out
}

/// The providers of a signal in words: "`Attitude` (sensors), `RangeObserver` (observer)", or
/// `None` if no known plugin writes it.
pub fn providers_text(bus: Bus, name: &str) -> Option<String> {
    let p = providers(bus, name);
    if p.is_empty() {
        return None;
    }
    Some(p.iter().map(|(k, n)| format!("`{n}` ({})", k.spec_field())).collect::<Vec<_>>().join(", "))
}

/// The registry kind of the plugin that builds a part.
pub fn kind_of(part: crate::build::Part) -> Option<Kind> {
    use crate::build::Part;
    Some(match part {
        Part::Engine => return None,
        Part::Reference => Kind::Reference,
        Part::Sensor(_) => Kind::Sensor,
        Part::AgentObserver => Kind::AgentObserver,
        Part::EdgeSensor(_) | Part::ReferenceSensor(_) => Kind::EdgeSensor,
        Part::EdgeObserver | Part::ReferenceObserver => Kind::Observer,
        Part::Protocol => Kind::Protocol,
        Part::InnerLoop => Kind::InnerLoop,
        Part::Plant => Kind::Plant,
    })
}

/// Whether a declared port is what a contract entry says.
fn matches(s: &SignalUse, p: &crate::build::Port) -> bool {
    if s.name == WRAPPED {
        return s.bus == p.bus && s.access == p.access;
    }
    let typed = match s.dim {
        Dim::Fixed(d) => d == p.dim && s.ty == p.ty,
        Dim::Param(_) => p.ty == "slice",
    };
    let senders = !(p.bus == Bus::Message && p.access == Access::Read) || s.from == p.from;
    let derivation = !(p.bus == Bus::Message && p.access == Access::Write && p.part == crate::build::Part::Plant)
        || s.from_state == p.from_state;
    s.bus == p.bus && s.access == p.access && s.name == p.contract_name() && typed && senders && derivation
}

/// What differs between a contract entry and a declared use of a signal of the same name.
fn differences(s: &SignalUse, p: &crate::build::Port) -> Vec<String> {
    let mut out = Vec::new();
    if s.bus != p.bus {
        out.push(format!("bus: {} in the contract, {} in build", s.bus, p.bus));
    }
    if s.access != p.access {
        out.push(format!("access: {:?} in the contract, {:?} in build", s.access, p.access));
    }
    match s.dim {
        Dim::Fixed(d) if s.ty != p.ty || d != p.dim => {
            if s.ty != p.ty {
                out.push(format!("type: {} in the contract, {} in build", s.ty, p.ty));
            }
            if d != p.dim {
                out.push(format!("dim: {d} in the contract, {} in build", p.dim));
            }
        }
        Dim::Param(_) if p.ty != "slice" => out.push(format!("type: slice in the contract, {} in build", p.ty)),
        _ => {}
    }
    if p.bus == Bus::Message && p.access == Access::Read && s.from != p.from {
        out.push(format!("senders: {:?} in the contract, {:?} in build", s.from, p.from));
    }
    if p.bus == Bus::Message
        && p.access == Access::Write
        && p.part == crate::build::Part::Plant
        && s.from_state != p.from_state
    {
        out.push(format!("from_state: {} in the contract, {} in build", s.from_state, p.from_state));
    }
    out
}

/// Compares the uses of signals one part declared when it was built (`ports`: its own, not those
/// of a part it wraps) with its plugin's contract: each use must be an entry of the contract
/// (same bus, access, name, type and length, senders, and for a plant's message whether it is
/// state-derived), and each entry without a `when` must have been declared. Returns the index in
/// the contract of the entry each use is, or every difference.
pub fn compare(contract: &[SignalUse], ports: &[&crate::build::Port]) -> Result<Vec<usize>, Vec<Difference>> {
    let mut found = Vec::new();
    let mut problems = Vec::new();
    for p in ports {
        match contract.iter().position(|s| matches(s, p)) {
            Some(k) => found.push(k),
            None => problems.push(Difference::Unlisted {
                name: p.contract_name().to_string(),
                bus: p.bus,
                access: p.access,
                ty: p.ty,
                dim: p.dim,
                from_state: p.from_state,
                differs: contract
                    .iter()
                    .filter(|s| s.name == p.contract_name())
                    .flat_map(|s| differences(s, p))
                    .collect(),
            }),
        }
    }
    for s in contract.iter().filter(|s| s.when.is_none()) {
        if !ports.iter().any(|p| matches(s, p)) {
            problems.push(Difference::Undeclared { name: s.name, verb: s.verb() });
        }
    }
    if problems.is_empty() { Ok(found) } else { Err(problems) }
}

/// The check `#[cohort::plugin]` makes after a part's `build` returns: what the part declared
/// since `mark` against the contract it was registered with ([`compare`]). A
/// [`crate::build::BuildContext`] checks; the outline schedules and formations are built from
/// declares no signals, so it has nothing to check.
pub trait ContractScope {
    /// Where the part's declarations begin.
    fn mark(&self) -> usize;
    /// Compares the declarations since `mark` with the contract of the plugin `plugin` of kind
    /// `kind`; a [`crate::error::BuildError::Contract`] lists every difference.
    fn check(
        &self,
        mark: usize,
        kind: Kind,
        plugin: &'static str,
        contract: &'static [SignalUse],
    ) -> Result<(), crate::error::BuildError>;
}

impl ContractScope for crate::schedule::Outline<'_> {
    fn mark(&self) -> usize {
        0
    }
    fn check(
        &self,
        _: usize,
        _: Kind,
        _: &'static str,
        _: &'static [SignalUse],
    ) -> Result<(), crate::error::BuildError> {
        Ok(())
    }
}

/// A contract entry seen in a network: the plugin's kind, its name, and the entry's index in its
/// contract.
pub type Seen = (Kind, &'static str, usize);

/// Checks every part of an assembled network against its plugin's contract (a part built inside
/// another, [`crate::build::BuildContext::build_wrapped`], against its own plugin's), as
/// [`compare`] does. A plugin registered with `#[cohort::plugin]` has been checked so when it was
/// built; this also covers those registered with [`crate::register_plugin!`], and says which
/// entries of which contracts the network exercises. Returns the entries seen (so that a test can
/// check that every conditional entry is seen in some network), or every discrepancy, one per
/// line.
pub fn verify(loaded: &crate::spec::LoadedSpec, net: &crate::model::Model) -> Result<Vec<Seen>, String> {
    use crate::build::Part;
    let registry = crate::registry::plugins();
    let mut problems = Vec::new();
    let mut seen = Vec::new();
    let mut check = |node: &str, part: Part, plugin: &str, ports: &[&crate::build::Port]| {
        let Some(kind) = kind_of(part) else { return };
        let Some(described) = registry.iter().find(|d| d.kind == kind && d.name == plugin) else {
            problems.push(format!("{node}.{part}: `{plugin}` is not registered"));
            return;
        };
        let Some(contract) = described.contract else {
            problems.push(format!("{node}.{part}: `{plugin}` declares no contract"));
            return;
        };
        match compare(contract, ports) {
            Ok(found) => seen.extend(found.into_iter().map(|k| (kind, described.name, k))),
            Err(differences) => {
                // the uses that are in the contract are seen all the same
                seen.extend(
                    ports
                        .iter()
                        .filter_map(|p| contract.iter().position(|s| matches(s, p)))
                        .map(|k| (kind, described.name, k)),
                );
                for d in differences {
                    match d {
                        Difference::Undeclared { name, verb } => problems.push(format!(
                            "{node}.{part}: `{plugin}`'s contract says it always {verb} `{name}`, but it did not declare it"
                        )),
                        Difference::Unlisted { .. } => problems.push(format!("{node}.{part}: `{plugin}` {d}")),
                    }
                }
            }
        }
    };
    let n = net.agent_count();
    let mut kinds_done = std::collections::HashSet::new();
    for i in 0..n {
        let ports = net.ports(i);
        if !kinds_done.insert((ports.as_ptr() as usize, ports.len())) {
            continue;
        }
        for &(part, plugin) in net.part_names(i) {
            // a part built inside another (`BuildContext::build_wrapped`) answers to its own contract
            let mut plugins = vec![None];
            for p in ports.iter().filter(|p| p.part == part) {
                if !plugins.contains(&p.wrapped) {
                    plugins.push(p.wrapped);
                }
            }
            for wrapped in plugins {
                let of_plugin: Vec<&crate::build::Port> =
                    ports.iter().filter(|p| p.part == part && p.wrapped == wrapped).collect();
                check(&net.agent_names()[i], part, wrapped.unwrap_or(plugin), &of_plugin);
            }
        }
    }
    for (r, name) in net.reference_names().iter().enumerate() {
        let Some(spec) = loaded.spec.references.get(name) else { continue };
        let of_part: Vec<&crate::build::Port> = net.ports(n + r).iter().collect();
        check(name, Part::Reference, spec.typetag_name(), &of_part);
    }
    if problems.is_empty() { Ok(seen) } else { Err(problems.join("\n")) }
}

impl ContractScope for crate::build::BuildContext<'_> {
    fn mark(&self) -> usize {
        self.port_mark()
    }

    fn check(
        &self,
        mark: usize,
        kind: Kind,
        plugin: &'static str,
        contract: &'static [SignalUse],
    ) -> Result<(), crate::error::BuildError> {
        compare(contract, &self.own_ports_since(mark))
            .map(|_| ())
            .map_err(|differences| crate::error::BuildError::Contract { plugin, kind, differences })
    }
}
