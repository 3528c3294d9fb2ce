//! Every plugin's signal contract (what it reads and writes, declared with its registration) is
//! what the plugin actually declares when it is built: checked on every shipped spec and on
//! variants that switch on the conditional signals, so that a contract cannot drift from `build`.

use crate::util;

use std::collections::BTreeSet;

use cohort::contract::{Seen, verify};
use cohort::prelude::*;
use cohort::registry::{Kind, plugins};

/// The networks the contracts are checked on: the shipped specs (the thrust-limit study's
/// cascade is wrapped in `ActuatorLimits`, the real-world one's sensors in `Noisy`, the
/// pre-excitation study's law in `PreExcitation`, each checked against its own contract; the
/// real world's `SphericalKalman`, and one fusing late frames; `BearingPredictor`'s `RangeObserver`;
/// `CommandOffset` with an `External` input), and variants
/// of the paper's that use the exact desired-attitude rate (jerk, rates), the other references and
/// the commanded feedforward of `SlotineLiFormation`.
fn networks() -> Vec<(String, LoadedSpec)> {
    let mut out = Vec::new();
    for name in [
        "paper_section5",
        "mixed_thrust_axes",
        "integrator_chains",
        "quadrotor_ring",
        "studies/thrust_limit",
        "paper_section5_real",
        "paper_section5_real_kalman",
        "studies/pre_excitation",
    ] {
        let path = util::root().join("specs").join(format!("{name}.ron"));
        out.push((name.to_string(), load_spec(&path).expect("a shipped spec loads")));
    }
    let circle =
        r#"{"Circle": (center: (0.0, 0.0, 10.0), radius: 1.0, angular_rate: 1.0, phase: 0.0, euler: (0.0, 0.0, 1.0))}"#;
    let variants = [
        ("exact rate", ("DirtyDerivative(time_constant: 0.01)", "Exact")),
        ("constant reference", (circle, r#"{"Constant": (position: (0.0, 0.0, 10.0))}"#)),
        ("waypoints", (circle, r#"{"Waypoints": (knots: [(0.0, (0.0, 0.0, 10.0)), (20.0, (5.0, 0.0, 10.0))])}"#)),
        ("commanded feedforward", ("k_2: 3.0)}", "k_2: 3.0, feedforward: Commanded)}")),
        ("same-angle consensus", ("k_2: 3.0)}", "k_2: 3.0, angle_neighbors: SameAngle)}")),
    ];
    for (name, replacement) in variants {
        out.push((name.to_string(), util::parse(&util::paper_variant(&[replacement]))));
    }
    let filter = util::paper_variant(&[
        (r#"edge_sensors: [{"Bearing": ()}]"#, r#"edge_sensors: [{"Noisy": (sensor: {"Bearing": ()}, rate: 30.0)}]"#),
        (
            r#"{"RangeObserver": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)}"#,
            r#"{"PseudoLinearKalman": (bearing_std: 0.001, initial_range_std: 2.0)}"#,
        ),
    ]);
    out.push(("pseudo-linear filter".to_string(), util::parse(&filter)));
    // the paper's observer behind the bearing predictor, with the exact desired-attitude rate
    // (which reads the observer's `relative_position_rate`, so the observer asks for
    // `bearing_rate` and the predictor serves its own)
    let predicted = util::paper_variant(&[
        (r#"edge_sensors: [{"Bearing": ()}]"#, r#"edge_sensors: [{"Noisy": (sensor: {"Bearing": ()}, rate: 30.0)}]"#),
        (
            r#"{"RangeObserver": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)}"#,
            r#"{"BearingPredictor": (observer: {"RangeObserver": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)})}"#,
        ),
        ("DirtyDerivative(time_constant: 0.01)", "Exact"),
    ]);
    out.push(("bearing predictor, exact rate".to_string(), util::parse(&predicted)));
    // the filter fusing late frames at the time they were taken (it reads `bearing_taken`)
    let late = util::paper_variant(&[
        (
            r#"edge_sensors: [{"Bearing": ()}]"#,
            r#"edge_sensors: [{"Noisy": (sensor: {"Bearing": ()}, rate: 30.0, latency_frames: 1)}]"#,
        ),
        (
            r#"{"RangeObserver": (alpha: 5.0, gamma: 5.0, sign: Tanh(1000.0), initial_range: Desired)}"#,
            r#"{"SphericalKalman": (bearing_std: 0.001, initial_range_std: 3.0, velocity_noise: 1e-8, frame_buffer: 1)}"#,
        ),
    ]);
    out.push(("late frames".to_string(), util::parse(&late)));
    // an offset added to the law's command, from an input set from outside the run
    out.push(("command offset".to_string(), util::parse(&util::paper_with_command_offsets())));
    out
}

#[test]
fn every_contract_is_what_its_plugin_declares_when_built() {
    let mut seen: BTreeSet<Seen> = BTreeSet::new();
    for (name, loaded) in networks() {
        let net = Model::assemble(&loaded).unwrap_or_else(|e| panic!("{name} assembles: {e}"));
        let found = verify(&loaded, &net).unwrap_or_else(|e| panic!("{name}: contracts differ from the wiring:\n{e}"));
        seen.extend(found);
    }
    // every shipped plugin declares a contract, and every entry of every contract (conditional
    // ones included) is declared by some part in some network above
    let shipped: Vec<_> = plugins().into_iter().filter(|p| p.krate == "cohort_plugins").collect();
    assert_eq!(shipped.len(), 37, "the shipped plugins");
    let mut unseen = Vec::new();
    for p in &shipped {
        let contract = p.contract.unwrap_or_else(|| panic!("{} declares no contract", p.name));
        for (k, s) in contract.iter().enumerate() {
            if !seen.contains(&(p.kind, p.name, k)) {
                unseen.push(format!("{} {} `{}`", p.name, s.verb(), s.name));
            }
        }
    }
    assert!(unseen.is_empty(), "contract entries no network exercised: {unseen:?}");
    // schedules and formations exchange no signals
    for p in shipped.iter().filter(|p| matches!(p.kind, Kind::Schedule | Kind::Formation)) {
        assert_eq!(p.contract.map(<[_]>::len), Some(0), "{}", p.name);
    }
}

/// A sensor whose contract is wrong: it writes `angular_rate`, its contract says `body_rate`.
#[derive(Debug, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
struct MisdeclaredSpec {}

struct Misdeclared(Signal<nalgebra::Vector3<f64>, AgentBus>);

#[typetag::serde(name = "Misdeclared")]
impl SensorSpec for MisdeclaredSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Sensor>, BuildError> {
        Ok(Box::new(Misdeclared(ctx.write(cohort_plugins::signals::ANGULAR_RATE)?)))
    }
}

impl Sensor for Misdeclared {
    fn measure(&self, _t: f64, body: &BodyState, bus: &mut AgentBus) {
        self.0.set(bus, body.angular_velocity);
    }
}

const MISDECLARED_SIGNALS: &[SignalUse] =
    &[SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Agent, "body_rate", "rad/s, body frame")];
cohort::register_plugin!(Sensor, "Misdeclared", MisdeclaredSpec, contract: MISDECLARED_SIGNALS);

#[test]
fn a_contract_that_differs_from_the_wiring_is_reported() {
    let wrong = util::paper_variant(&[("{\"AngularRate\": ()}", "{\"Misdeclared\": ()}")]);
    let loaded = util::parse(&wrong);
    let net = Model::assemble(&loaded).unwrap();
    let err = verify(&loaded, &net).expect_err("the contract is wrong");
    assert!(
        err.contains("uav1.sensors[1]: `Misdeclared` declares a write of `angular_rate` on the agent bus (vector of 3 numbers), which its contract does not list as such"),
        "{err}"
    );
    assert!(
        err.contains("`Misdeclared`'s contract says it always writes `body_rate`, but it did not declare it"),
        "{err}"
    );
    // the toys of tests/suite/util register without a contract: verify says so, per part
    let fixed = r#"{"Fixed": (graph: (name: "G", receives: {"a1": ["a0"]}))}"#;
    let toy = util::parse(&util::toys::toy_spec(0.01, 1.0, &[("a0", 1.0, 0.5, 0.0), ("a1", 0.0, 0.0, 0.8)], fixed, ""));
    let net = Model::assemble(&toy).unwrap();
    let err = verify(&toy, &net).expect_err("the toys have no contract");
    assert!(err.contains("a0.plant: `ToyIntegrator` declares no contract"), "{err}");
}

#[test]
fn the_paper_laws_say_what_a_plant_must_publish() {
    let all = plugins();
    let subscribed = |name: &str| -> Vec<&str> {
        let p = all.iter().find(|p| p.name == name).unwrap();
        p.contract
            .unwrap()
            .iter()
            .filter(|s| s.bus == Bus::Message && s.access == Access::Read && s.when.is_none())
            .map(|s| s.name)
            .collect()
    };
    assert_eq!(
        subscribed("SlotineLiFormation"),
        ["velocity", "acceleration", "euler", "euler_rate", "euler_acceleration"]
    );
    assert_eq!(subscribed("RangeObserver"), ["velocity"]);
    // SpatialVehicle publishes all of them, velocity and the angles from its state
    let vehicle = all.iter().find(|p| p.name == "SpatialVehicle").unwrap().contract.unwrap();
    let from_state: Vec<&str> =
        vehicle.iter().filter(|s| s.bus == Bus::Message && s.from_state).map(|s| s.name).collect();
    assert_eq!(from_state, ["velocity", "euler", "euler_rate"]);
}

/// A sensor registered with `#[cohort::plugin]` whose contract is wrong: it writes
/// `angular_rate` (a vector) on the agent bus, its contract says a number on the edge bus.
#[derive(Debug, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
struct WrongContractSpec {}

#[cohort::plugin("WrongContract", contract = WRONG_CONTRACT_SIGNALS)]
impl SensorSpec for WrongContractSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Sensor>, BuildError> {
        Ok(Box::new(Misdeclared(ctx.write(cohort_plugins::signals::ANGULAR_RATE)?)))
    }
}

const WRONG_CONTRACT_SIGNALS: &[SignalUse] =
    &[SignalUse::write::<f64>(Bus::Edge, cohort_plugins::signals::ANGULAR_RATE, "rad/s, body frame")];

#[test]
fn a_plugin_whose_contract_differs_from_its_build_fails_the_assembly() {
    use cohort::contract::Difference;
    // the typed error, from the part's `build`
    let mut h = cohort::harness::Harness::new([0.0, 0.0, -9.81]);
    let err = WrongContractSpec {}.build(&mut h.context("uav1", Part::Sensor(1), None)).err().expect("rejected");
    let BuildError::Contract { plugin, kind, differences } = &err else { panic!("not a contract error: {err}") };
    assert_eq!((*plugin, *kind), ("WrongContract", Kind::Sensor));
    assert_eq!(
        differences,
        &[
            Difference::Unlisted {
                name: "angular_rate".into(),
                bus: Bus::Agent,
                access: Access::Write,
                ty: "vector",
                dim: 3,
                from_state: false,
                differs: vec![
                    "bus: edge in the contract, agent in build".into(),
                    "type: f64 in the contract, vector in build".into(),
                    "dim: 1 in the contract, 3 in build".into(),
                ],
            },
            Difference::Undeclared { name: "angular_rate", verb: "writes edge" },
        ]
    );
    // and the assembly of a spec that uses it says which part of which agent
    let wrong = util::paper_variant(&[("{\"AngularRate\": ()}", "{\"WrongContract\": ()}")]);
    let err = Model::assemble(&util::parse(&wrong)).err().expect("the assembly fails").to_string();
    // the quadrotor's `sensors:` line
    let line = wrong.lines().position(|l| l.contains("{\"WrongContract\": ()}")).expect("the sensor") + 1;
    assert_eq!(
        err,
        format!(
            "test.ron: templates `quadrotor`.sensors (WrongContract) (used by agents `uav1`, `uav2`, `uav3`, `uav4`): \
         `WrongContract` (sensors) does not do what its contract says: \
         it declares a write of `angular_rate` on the agent bus (vector of 3 numbers), which its contract does not list as such \
         (it lists `angular_rate` with another bus: edge in the contract, agent in build; another type: f64 in the contract, vector in build; \
         another dim: 1 in the contract, 3 in build); it does not declare `angular_rate`, which its contract says it always writes edge \
         (line {line}, column 13)"
        )
    );
}
