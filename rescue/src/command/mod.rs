//! The command centre: goals expanded into plans ([`planner`]) through PDDL ([`pddl`]), by the
//! built-in planner or an external one ([`external`]).

pub mod external;
pub mod pddl;
pub mod planner;
