//! Observers.

mod bearing_predictor;
mod excitation_monitor;
mod pseudo_linear_kalman;
mod range_estimate;
mod range_observer;
mod spherical_kalman;

pub use bearing_predictor::{BearingPredictor, BearingPredictorSpec};
pub use excitation_monitor::{ExcitationMonitor, ExcitationMonitorSpec};
pub use pseudo_linear_kalman::{PseudoLinearKalman, PseudoLinearKalmanSpec};
pub use range_estimate::{InitialRange, RangeOutputs};
pub use range_observer::{RangeObserver, RangeObserverSpec};
pub use spherical_kalman::{SphericalKalman, SphericalKalmanSpec};
