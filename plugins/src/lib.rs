//! # cohort-plugins
//!
//! The parts of the paper *Range observer-based formation control for heterogeneous spatial
//! underactuated vehicle networks* as cohort plugins. Each is registered with typetag under the
//! name a RON spec uses:
//!
//! | kind | name | what | equations |
//! |---|---|---|---|
//! | plant | `SpatialVehicle` | 6-DOF underactuated vehicle, thrust along body x, y or z; rigid body or reduced model | (2)–(7) |
//! | sensor | `Attitude`, `AngularRate`, `BodyVelocity` | on-board attitude, gyro, body velocity | |
//! | edge sensor | `Bearing` | bearing σ_ij of j in i's body frame | (12), (15) |
//! | edge sensor | `RelativePosition` | exact relative position (a leader's reference) | (11) |
//! | observer | `RangeObserver` | finite-time sliding-mode range observer | (16)–(20) |
//! | protocol | `SlotineLiFormation` | generalized Slotine–Li law for position and the independent angle | (44), (45) |
//! | inner loop | `AttitudeCascade` | attitude resolution and sliding-mode attitude tracking | (26)–(34), (46), (47) |
//! | reference | `Circle`, `Constant` | leader references | |
//! | reference | `Helix` | a circle climbing at a constant vertical speed | |
//! | reference | `FigureEight` | a horizontal lemniscate of Gerono | |
//! | reference | `Waypoints` | waypoints joined by minimum-jerk (quintic) segments | |
//! | schedule | `Periodic`, `Fixed` | graph schedules | |
//! | formation | `Offsets` | desired offsets per agent | |
//!
//! A program that loads specs naming these plugins must link this crate, for instance with
//! `use cohort_plugins as _;`, or typetag never sees their registrations.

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
