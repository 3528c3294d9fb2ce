//! The names of the signals this crate adds to those of the paper's plugins
//! (`cohort_plugins::signals`).

/// Agent bus: the unicycle's inputs (v, ω): the forward speed along its heading, m/s, and its
/// turn rate, rad/s. Written by the protocol, read by the plant.
pub const UNICYCLE_INPUT: &str = "unicycle_input";

/// Message: the inertial velocity of a kinematic vehicle (one whose velocity is its input, as a
/// unicycle's), m/s; input-derived, published by the plant from its inputs.
///
/// The paper's vehicles publish `velocity` from their state; a name is either state- or
/// input-derived in a whole network, so a kinematic vehicle's velocity needs a name of its own.
pub const KINEMATIC_VELOCITY: &str = "kinematic_velocity";

/// Agent bus: the force on a point mass, N, inertial. Written by its law, read by the plant.
pub const POINT_MASS_FORCE: &str = "point_mass_force";

/// Agent bus: the point mass's own inertial velocity, m/s, written exactly by the plant from its
/// state (`Plant::measure_state`) before any law runs.
pub const OWN_VELOCITY: &str = "own_velocity";
