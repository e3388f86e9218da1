//! The live knowledge base that the rest of the system links: knowledge acquisition, edits and
//! their journal, saving and loading, explanations.

pub mod acquire;
pub mod edit;
pub mod explain;
pub mod knowledge;
pub mod live;
pub mod session;
pub mod store;

pub use acquire::{AcquireError, Proposal, Target, Update};
pub use edit::{Edit, Placement};
pub use knowledge::{Knowledge, Rejected};
