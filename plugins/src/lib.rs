//! # cohort-plugins
//!
//! The parts of the paper *Range observer-based formation control for heterogeneous spatial
//! underactuated vehicle networks* as cohort plugins. Each is registered with `#[cohort::plugin]` under the
//! name a RON spec uses:
//!
//! | kind | name | what | equations |
//! |---|---|---|---|
//! | plant | `SpatialVehicle` | 6-DOF underactuated vehicle, thrust along body x, y or z; rigid body or reduced model | (2)–(7) |
//! | plant | `IntegratorChain` | m-th order integrator chain x^(m) = u in R^n (Theorem 1's agent) | |
//! | sensor | `Attitude`, `AngularRate`, `BodyVelocity` | on-board attitude, gyro, body velocity | |
//! | edge sensor | `Bearing` | bearing σ_ij of j in i's body frame | (12), (15) |
//! | edge sensor | `RelativePosition` | exact relative position (a leader's reference) | (11) |
//! | observer | `RangeObserver` | finite-time sliding-mode range observer, with an optional excitation monitor | (16)–(20), Remark 1 |
//! | protocol | `SlotineLiFormation` | generalized Slotine–Li law for position and the independent angle | (44), (45) |
//! | protocol | `GeneralizedSlotineLi` | generalized Slotine–Li law for integrator chains of any order | (40), (41) |
//! | protocol | `PreExcitation` | a sway that excites the range observers before another law takes over | Remark 1 |
//! | inner loop | `AttitudeCascade` | attitude resolution and sliding-mode attitude tracking | (26)–(34), (46), (47) |
//! | inner loop | `ActuatorLimits` | thrust, torque and thrust-rate limits on another inner loop's output | |
//! | reference | `Circle`, `Constant` | leader references | |
//! | reference | `Helix` | a circle climbing at a constant vertical speed | |
//! | reference | `FigureEight` | a horizontal lemniscate of Gerono | |
//! | reference | `Waypoints` | waypoints joined by minimum-jerk (quintic) segments | |
//! | schedule | `Periodic`, `Fixed`, `Scripted` | graph schedules known in advance | |
//! | schedule | `RandomSwitching` | seeded random graphs, each with a spanning tree from the leaders | |
//! | schedule | `RangeLimited` | an edge while two agents are within range, with hysteresis | |
//! | formation | `Offsets` | desired offsets per agent | |
//! | formation | `Line`, `Grid`, `Ring`, `Pyramid` | generated offsets (`Pyramid` is the paper's) | |
//! | formation | `Rotating`, `Breathing` | time-varying offsets, fed forward with their derivatives | |
//!
//! A program that loads specs naming these plugins must link this crate, for instance with
//! `use cohort_plugins as _;`, or their registrations are not linked.

pub mod capabilities;
pub mod chains;
pub mod formations;
pub mod inner_loops;
pub mod observers;
pub mod protocols;
pub mod references;
pub mod schedules;
pub mod sensors;
pub mod sign;
pub mod signals;
pub mod vehicle;
