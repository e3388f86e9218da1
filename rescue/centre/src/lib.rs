//! The command centre: what it knows of the world from its agents' reports ([`known`], fed by
//! [`uplink`], the reports shared out over a channel by [`report`]), the goals the rescue rules formulate over it ([`formulate`], in the vocabulary of
//! [`goal`]), ordered by the rules' goal order ([`order`]), assigned to agents and expanded into
//! plans ([`plan`]), one of them committed to and the others kept ([`commit`]), and dispatched as one command per agent a step ([`centre`]). Goals whose
//! plans kept failing are kept aside until their target or the roads change (`withheld`).

mod assign;
pub mod centre;
pub mod commit;
pub mod formulate;
pub mod goal;
pub mod known;
pub mod order;
pub mod plan;
pub mod report;
pub mod uplink;
mod withheld;

pub use centre::Centre;
pub use known::CentreWorld;
pub use uplink::Uplink;
