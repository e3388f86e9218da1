//! The live knowledge base that the rest of the system links: knowledge acquisition, edits and
//! their journal, saving and loading, explanations, and instances in columnar tables decided by
//! compiled rules.
//!
//! ```
//! use framescript::kb::Value;
//! use framescript_runtime::{live::LiveKb, Knowledge};
//!
//! let text = "
//! building ako object with
//!     fieryness:
//!         range [unburnt, burning]
//!     goal:
//!         range [none, douse]
//!         if_needed
//!             if true then none because building0
//! ";
//! let mut kb = LiveKb::new(Knowledge::parse("buildings.fs", text).unwrap()).unwrap();
//! let burning = Value::Atom("burning".into());
//! kb.create("b1", &["building"], &[("fieryness", burning.clone())]).unwrap();
//! assert_eq!(kb.get("b1", "goal").unwrap(), Some(Value::Atom("none".into())));
//!
//! // The trainer says b1 should be doused, because it burns.
//! let proposal = kb.correct("b1", "goal", &[], Value::Atom("douse".into())).unwrap();
//! let pick = proposal.find("fieryness == burning").unwrap();
//! let update = kb.apply(&proposal, &[pick], None).unwrap();
//! assert_eq!(update.rule_text, "if this fieryness == burning then douse because case_building_1");
//! kb.commit(update).unwrap();
//!
//! kb.create("b2", &["building"], &[("fieryness", burning)]).unwrap();
//! assert_eq!(kb.get("b2", "goal").unwrap(), Some(Value::Atom("douse".into())));
//! ```

pub mod acquire;
pub mod edit;
pub mod explain;
pub mod goals;
pub mod knowledge;
pub mod live;
pub mod reacquire;
pub mod session;
pub mod store;
pub mod tree;

pub use acquire::{AcquireError, Proposal, Target, Update};
pub use edit::{Edit, Placement};
pub use knowledge::{Knowledge, Rejected};
