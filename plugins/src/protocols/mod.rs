//! Consensus protocols.

mod generalized_slotine_li;
pub mod hurwitz;
mod slotine_li_formation;

pub use generalized_slotine_li::{GeneralizedSlotineLi, GeneralizedSlotineLiSpec};
pub use slotine_li_formation::{Angle, SlotineLiFormation, SlotineLiFormationSpec};
