//! Small plugins with known solutions, written the way a user of cohort writes their own: a
//! scalar integrator, a sensor of it, a consensus law with a feed-forward of the neighbours'
//! rate, a low-pass agent observer, and a probe that logs what the protocol saw.
#![allow(dead_code)]

use std::cell::RefCell;

use cohort::prelude::*;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// ẋ = u: state x, input `u` (agent bus); publishes `x` (state) and `x_dot` (input-derived).
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ToyIntegratorSpec {
    /// x(0).
    pub x0: f64,
    /// Publish no `x_dot`.
    #[serde(default)]
    pub quiet: bool,
}

pub struct ToyIntegrator {
    x0: f64,
    u: Signal<f64, AgentBus>,
    x: Signal<f64, MessageBus>,
    x_dot: Option<Signal<f64, MessageBus>>,
}

#[typetag::serde(name = "ToyIntegrator")]
impl PlantSpec for ToyIntegratorSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Plant>, BuildError> {
        Ok(Box::new(ToyIntegrator {
            x0: self.x0,
            u: ctx.read("u")?,
            x: ctx.publish_state("x")?,
            x_dot: if self.quiet { None } else { Some(ctx.publish("x_dot")?) },
        }))
    }
}

cohort::register_plugin!(Plant, "ToyIntegrator", ToyIntegratorSpec);

impl Plant for ToyIntegrator {
    fn state_dim(&self) -> usize {
        1
    }
    fn initial_state(&self, _init: &InitialCondition, x: &mut [f64]) -> Result<(), BuildError> {
        x[0] = self.x0;
        Ok(())
    }
    fn body(&self, x: &[f64]) -> BodyState {
        BodyState { position: Vector3::new(x[0], 0.0, 0.0), rotation: Matrix3::identity(), ..Default::default() }
    }
    fn publish_state(&self, x: &[f64], _body: &BodyState, message: &mut MessageBus) {
        self.x.set(message, x[0]);
    }
    fn derivative(&self, _t: f64, _x: &[f64], bus: &AgentBus, dx: &mut [f64], message: &mut MessageBus) {
        let u = self.u.get(bus);
        dx[0] = u;
        if let Some(x_dot) = self.x_dot {
            x_dot.set(message, u);
        }
    }
}

/// Writes the integrator's x on the agent bus as `x`.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ToyPositionSpec {}

pub struct ToyPosition {
    x: Signal<f64, AgentBus>,
}

#[typetag::serde(name = "ToyPosition")]
impl SensorSpec for ToyPositionSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Sensor>, BuildError> {
        Ok(Box::new(ToyPosition { x: ctx.write("x")? }))
    }
}

cohort::register_plugin!(Sensor, "ToyPosition", ToyPositionSpec);

impl Sensor for ToyPosition {
    fn measure(&self, _t: f64, body: &BodyState, bus: &mut AgentBus) {
        self.x.set(bus, body.position.x);
    }
}

thread_local! {
    /// (t, Σ a_ij) at every evaluation of a [`ToyConsensus`] with `probe: true`.
    pub static PROBE: RefCell<Vec<(f64, f64)>> = const { RefCell::new(Vec::new()) };
}

/// u_i = −damping x_i + (1/Ξ) Σ a_ij [(x_j − x_i) + feedforward ẋ_j] (no term without neighbours).
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ToyConsensusSpec {
    /// The gain of −x_i, 1/s.
    pub damping: f64,
    /// The gain of the neighbours' ẋ_j.
    pub feedforward: f64,
    /// Log (t, Ξ) of every evaluation (for the engine's tests).
    #[serde(default)]
    pub probe: bool,
}

pub struct ToyConsensus {
    damping: f64,
    feedforward: f64,
    probe: bool,
    own: Signal<f64, AgentBus>,
    x: Signal<f64, MessageBus>,
    x_dot: Signal<f64, MessageBus>,
    u: Signal<f64, AgentBus>,
}

#[typetag::serde(name = "ToyConsensus")]
impl ProtocolSpec for ToyConsensusSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Protocol>, BuildError> {
        Ok(Box::new(ToyConsensus {
            damping: self.damping,
            feedforward: self.feedforward,
            probe: self.probe,
            own: ctx.read("x")?,
            x: ctx.subscribe("x")?,
            x_dot: ctx.subscribe("x_dot")?,
            u: ctx.write("u")?,
        }))
    }
}

cohort::register_plugin!(Protocol, "ToyConsensus", ToyConsensusSpec);

impl Protocol for ToyConsensus {
    fn state_dim(&self) -> usize {
        0
    }
    fn init(&self, _t: f64, _bus: &AgentBus, _z: &mut [f64]) {}
    fn evaluate(&self, io: &mut ProtocolIo<'_>, _z: &[f64], _dz: &mut [f64]) {
        let x = self.own.get(io.agent_bus);
        let total = io.neighbors.total_weight();
        let mut u = -self.damping * x;
        if total > 0.0 {
            let sum: f64 = io
                .neighbors
                .iter()
                .map(|n| n.weight * (n.message.get(self.x) - x + self.feedforward * n.message.get(self.x_dot)))
                .sum();
            u += sum / total;
        }
        if self.probe {
            PROBE.with(|p| p.borrow_mut().push((io.t, total)));
        }
        self.u.set(io.agent_bus, u);
    }
}

/// ż = (x − z)/τ with z(0) = 0, written as `x_filtered`.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ToyLowPassSpec {
    /// τ, s.
    pub time_constant: f64,
}

pub struct ToyLowPass {
    tau: f64,
    x: Signal<f64, AgentBus>,
    out: Signal<f64, AgentBus>,
}

#[typetag::serde(name = "ToyLowPass")]
impl AgentObserverSpec for ToyLowPassSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn AgentObserver>, BuildError> {
        ensure_positive("time_constant", self.time_constant)?;
        let out = ctx.write("x_filtered")?;
        ctx.record(Bus::Agent, "x_filtered", &["x_filtered"], Role::Trace)?;
        Ok(Box::new(ToyLowPass { tau: self.time_constant, x: ctx.read("x")?, out }))
    }
}

cohort::register_plugin!(AgentObserver, "ToyLowPass", ToyLowPassSpec);

impl AgentObserver for ToyLowPass {
    fn state_dim(&self) -> usize {
        1
    }
    fn init(&self, _t: f64, _bus: &AgentBus, z: &mut [f64]) {
        z[0] = 0.0;
    }
    fn evaluate(&self, _t: f64, bus: &mut AgentBus, z: &[f64], dz: &mut [f64]) {
        dz[0] = (self.x.get(bus) - z[0]) / self.tau;
        self.out.set(bus, z[0]);
    }
}

/// A spec of toy agents: `agents` is a list of (name, x0, damping, feedforward), `graphs` the
/// schedule's RON.
pub fn toy_spec(step: f64, duration: f64, agents: &[(&str, f64, f64, f64)], schedule: &str, extra: &str) -> String {
    let list: Vec<String> = agents
        .iter()
        .map(|(n, x0, d, c)| {
            format!(
                "(name: \"{n}\", plant: {{\"ToyIntegrator\": (x0: {x0:?})}}, sensors: [{{\"ToyPosition\": ()}}], \
                 protocol: {{\"ToyConsensus\": (damping: {d:?}, feedforward: {c:?}, probe: true)}} {extra})"
            )
        })
        .collect();
    format!(
        "(time: (step: {step:?}, duration: {duration:?}, sample_period: {step:?}), world: (gravity: (0.0, 0.0, 0.0)),\n\
         agents: [{}],\n topology: (schedule: {schedule}))",
        list.join(",\n")
    )
}

/// A body on a scripted path: p(τ) = center + amplitude ⊙ sin(ω τ) (component-wise), yaw
/// spinning at `spin` rad/s, with τ its one state (τ̇ = 1). Publishes `velocity`.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ScriptedMotionSpec {
    /// The centre of the path, m.
    pub center: [f64; 3],
    /// The amplitude of each coordinate, m.
    pub amplitude: [f64; 3],
    /// ω, rad/s.
    pub frequency: f64,
    /// The yaw rate, rad/s.
    pub spin: f64,
}

pub struct ScriptedMotion {
    center: Vector3<f64>,
    amplitude: Vector3<f64>,
    w: f64,
    spin: f64,
    velocity: Signal<Vector3<f64>, MessageBus>,
}

#[typetag::serde(name = "ScriptedMotion")]
impl PlantSpec for ScriptedMotionSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Plant>, BuildError> {
        Ok(Box::new(ScriptedMotion {
            center: Vector3::from(self.center),
            amplitude: Vector3::from(self.amplitude),
            w: self.frequency,
            spin: self.spin,
            velocity: ctx.publish_state("velocity")?,
        }))
    }
}

cohort::register_plugin!(Plant, "ScriptedMotion", ScriptedMotionSpec);

impl Plant for ScriptedMotion {
    fn state_dim(&self) -> usize {
        1
    }
    fn initial_state(&self, _init: &InitialCondition, x: &mut [f64]) -> Result<(), BuildError> {
        x[0] = 0.0;
        Ok(())
    }
    fn body(&self, x: &[f64]) -> BodyState {
        let tau = x[0];
        let yaw = self.spin * tau;
        BodyState {
            position: self.center + self.amplitude * (self.w * tau).sin(),
            rotation: *nalgebra::Rotation3::from_euler_angles(0.0, 0.0, yaw).matrix(),
            euler: Vector3::new(0.0, 0.0, yaw),
            velocity: self.amplitude * self.w * (self.w * tau).cos(),
            angular_velocity: Vector3::new(0.0, 0.0, self.spin),
        }
    }
    fn publish_state(&self, _x: &[f64], body: &BodyState, message: &mut MessageBus) {
        self.velocity.set(message, body.velocity);
    }
    fn derivative(&self, _t: f64, _x: &[f64], _bus: &AgentBus, dx: &mut [f64], _message: &mut MessageBus) {
        dx[0] = 1.0;
    }
}
