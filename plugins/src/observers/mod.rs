//! Observers.

mod excitation_monitor;
mod range_observer;

pub use excitation_monitor::{ExcitationMonitor, ExcitationMonitorSpec};
pub use range_observer::{InitialRange, RangeObserver, RangeObserverSpec};
