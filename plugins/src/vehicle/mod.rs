//! The spatial underactuated vehicle of Section 2.2: kinematics (2)–(4) and dynamics (5)–(7).

pub mod euler;
mod immersion;
mod params;
mod spatial_vehicle;

pub use spatial_vehicle::{Axis, SpatialVehicle, SpatialVehicleSpec, VehicleModel, VehicleParams};
