//! The command centre: goals formulated by the compiled rescue rules over the centre's world
//! ([`formulate`]), ordered by their goal order ([`order`]), expanded into plans
//! ([`planner`]) through PDDL ([`pddl`]), by the built-in planner or an external one
//! ([`external`]); the centre's step puts them together ([`centre`]), [`run`] runs it with the
//! simulator, [`trainer`] and [`paper`] train it by script, and [`view`] is what a trainer
//! sees of it. The conclusions the centre does not formulate again for now are kept in
//! `withheld`.

pub mod centre;
pub mod external;
pub mod formulate;
pub mod order;
pub mod paper;
pub mod pddl;
pub mod planner;
pub mod run;
pub mod trainer;
pub mod training;
pub mod view;
mod withheld;
