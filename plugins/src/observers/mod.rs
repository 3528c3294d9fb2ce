//! Observers.

mod range_observer;

pub use range_observer::{InitialRange, RangeObserver, RangeObserverSpec};
