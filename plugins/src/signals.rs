//! The names of the signals the paper's plugins exchange (see `cohort::signal`).
//!
//! Frames: *inertial* is the earth-fixed frame {I} (z up in the paper's scenario); *body* is the
//! frame {B_i} of the agent that holds the signal. Angles are roll φ, pitch θ, yaw ψ (ZYX, (3)).

/// Message: inertial velocity ξ̇_j, m/s (state-derived).
pub const VELOCITY: &str = "velocity";
/// Message: inertial acceleration ξ̈_j, m/s² (input-derived: the sender's actual acceleration).
pub const ACCELERATION: &str = "acceleration";
/// Message: inertial jerk ξ⃛_j, m/s³ (published only when a receiver needs exact derivatives).
pub const JERK: &str = "jerk";
/// Message: ν_j, the acceleration an agent's protocol commands (its virtual input (25)), published for
/// the neighbours of a `SlotineLiFormation` with `feedforward: Commanded`, m/s², inertial.
pub const COMMANDED_ACCELERATION: &str = "commanded_acceleration";
/// Which Euler angle an agent controls independently (0 roll, 1 pitch, 2 yaw), published by a
/// formation law with `angle_neighbors: SameAngle`.
pub const INDEPENDENT_ANGLE: &str = "independent_angle";
/// Message: a reference's position and its time derivatives, orders 0 to 6, 3 numbers each
/// (m, m/s, m/s², …): what an integrator chain of any order follows.
pub const POSITION_DERIVATIVES: &str = "position_derivatives";
/// Message: an integrator chain's x, ẋ, …, x^(m−1), n numbers each (state-derived).
pub const CHAIN_STATE: &str = "chain_state";
/// Message: an integrator chain's x^(m) = u, n numbers (input-derived).
pub const CHAIN_TOP: &str = "chain_top";
/// Agent bus: an integrator chain's input u = x^(m), n numbers.
pub const CHAIN_INPUT: &str = "chain_input";
/// Message: Euler angles η_j, rad (state-derived).
pub const EULER: &str = "euler";
/// Message: Euler angle rates η̇_j, rad/s (state-derived).
pub const EULER_RATE: &str = "euler_rate";
/// Message: Euler angle accelerations η̈_j, rad/s² (input-derived).
pub const EULER_ACCELERATION: &str = "euler_acceleration";

/// Agent bus: Euler angles η_i, rad (attitude sensor).
pub const ATTITUDE_EULER: &str = "euler";
/// Agent bus: the sines and cosines of the measured η_i (attitude sensor), for every law that
/// needs R(η_i) or T(η_i) of (3)–(4): computed once per evaluation.
pub const ATTITUDE_TRIG: &str = "attitude_trig";
/// Agent bus: a vehicle's true η_i with its sines and cosines, computed once per evaluation by
/// the vehicle for its own equations of motion; an ideal attitude sensor copies them.
pub const VEHICLE_ATTITUDE: &str = "vehicle_attitude";
/// Agent bus: rotation R(η_i), body to inertial (attitude sensor).
pub const ROTATION: &str = "rotation";
/// Agent bus: angular velocity ω_i in the body frame, rad/s (gyro).
pub const ANGULAR_RATE: &str = "angular_rate";
/// Agent bus: velocity ν_i in the body frame, m/s.
pub const BODY_VELOCITY: &str = "body_velocity";
/// Agent bus: the virtual input ν_i of (25): the desired inertial acceleration, m/s².
pub const VIRTUAL_ACCELERATION: &str = "virtual_acceleration";
/// Agent bus: (A, B) with ν̇_i = A − B ξ̈_i, for the exact derivative of the desired attitude.
pub const VIRTUAL_ACCELERATION_RATE: &str = "virtual_acceleration_rate";
/// Agent bus: τ̃ for the independently controlled angle, from (45), rad/s².
pub const INDEPENDENT_ANGLE_ACCELERATION: &str = "independent_angle_acceleration";
/// Agent bus: the vehicle's physical inputs (F, τ_φ, τ_θ, τ_ψ): thrust along the thrust axis in
/// N and body torques in N m.
pub const ACTUATION: &str = "actuation";
/// Agent bus: the desired attitude η_d of (26)–(34), rad.
pub const DESIRED_ATTITUDE: &str = "desired_attitude";
/// Agent bus: η̇_d as the inner loop uses it (filtered or exact), rad/s.
pub const DESIRED_ATTITUDE_RATE: &str = "desired_attitude_rate";
/// Agent bus: the new inputs τ̃ = η̈ of (7) the inner loop commands, rad/s².
pub const EULER_ACCELERATION_COMMAND: &str = "euler_acceleration_command";
/// Agent bus: 1 when an arcsin argument of the attitude resolution had to be clipped to [−1, 1].
pub const ATTITUDE_CLIPPED: &str = "attitude_clipped";
/// Agent bus: the arcsin argument of the attitude resolution before clipping ((27), (30) or
/// (33)); the summary reports its largest magnitude.
pub const ASIN_ARGUMENT: &str = "asin_argument";

/// Agent bus: 1 while an actuator limit holds the vehicle's inputs back (a thrust or torque
/// bound, or the thrust rate), else 0.
pub const ACTUATOR_SATURATED: &str = "actuator_saturated";
/// Agent bus: 1 while a pre-excitation phase replaces the formation law, else 0.
pub const PRE_EXCITATION: &str = "pre_excitation";
/// Agent bus: how far the inner loop's demand is beyond the actuator limits: the thrust beyond
/// its bounds (N), the largest torque beyond its bound over the axes (N m), and the thrust still
/// to come while the rate limit holds it back (N).
pub const ACTUATOR_EXCESS: &str = "actuator_excess";

/// Edge bus: the bearing σ_ij of (12), a unit vector in i's body frame.
pub const BEARING: &str = "bearing";
/// Edge bus: σ̇_ij of (15), in i's body frame, 1/s.
pub const BEARING_RATE: &str = "bearing_rate";
/// Edge bus: when the bearing on the bus was taken, s (a sampled camera's, `Noisy`'s
/// `<signal>_taken`).
pub const BEARING_TAKEN: &str = "bearing_taken";
/// Edge bus: a bearing predictor's σ̂_ij between frames, a unit vector in i's body frame.
pub const PREDICTED_BEARING: &str = "predicted_bearing";
/// Edge bus: dσ̂_ij/dt of a bearing predictor, in i's body frame, 1/s.
pub const PREDICTED_BEARING_RATE: &str = "predicted_bearing_rate";
/// Edge bus: the relative position ζ_ij = R(η_i)ᵀ(ξ_j − ξ_i) of (11), or its estimate ζ̂_ij of
/// (20), in i's body frame, m.
pub const RELATIVE_POSITION: &str = "relative_position";
/// Edge bus: dζ_ij/dt (or dζ̂_ij/dt), the time derivative of the body-frame coordinates, m/s.
pub const RELATIVE_POSITION_RATE: &str = "relative_position_rate";
/// Edge bus: the range estimate r̂_ij of (19), m.
pub const RANGE_ESTIMATE: &str = "range_estimate";
/// Edge bus: the standard deviation of a filter's range estimate, m.
pub const RANGE_STD: &str = "range_std";
/// Edge bus: the covariance of a filter's `relative_position`, m², the receiver's body frame.
pub const RELATIVE_POSITION_COVARIANCE: &str = "relative_position_covariance";
/// Edge bus: ∫ΦᵀΦ dt of a range observer's excitation monitor, 1/s.
pub const EXCITATION: &str = "excitation";
/// Edge bus: ΦᵀΦ over the monitor's forgetting window, 1/s.
pub const EXCITATION_WINDOW: &str = "excitation_window";
/// Edge bus: γ × the (weighted) time excited, the range error the excitation is sure to have removed so far, m.
pub const EXCITATION_CAPACITY: &str = "excitation_capacity";
