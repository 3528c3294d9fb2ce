//! Consensus protocols.

mod command_offset;
mod consensus_law;
mod generalized_slotine_li;
pub mod hurwitz;
mod pre_excitation;
mod sliding_law;
mod slotine_li_formation;
mod wrapped_law;

pub use command_offset::{CommandOffset, CommandOffsetSpec};
pub use consensus_law::ConsensusLaw;
pub use generalized_slotine_li::{GeneralizedSlotineLi, GeneralizedSlotineLiSpec};
pub use pre_excitation::{PhaseEnd, PreExcitation, PreExcitationSpec};
pub use sliding_law::SlidingLaw;
pub use slotine_li_formation::{Angle, AngleNeighbors, SlotineLiFormation, SlotineLiFormationSpec};
