//! Consensus protocols.

mod slotine_li_formation;

pub use slotine_li_formation::{Angle, SlotineLiFormation, SlotineLiFormationSpec};
