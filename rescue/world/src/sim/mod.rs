//! The disaster simulator: a city after an earthquake, step by step, deterministic for a seed.
//! [`City`] is what does not change (the map, the config, derived tables), [`World`] what
//! does; a step applies the agents' commands ([`actions`]), then fire ([`fire`]), then health
//! ([`humans`]), then random ignitions and aftershocks, and is recorded in [`History`].

pub mod actions;
pub mod city;
pub mod collapse;
pub mod fire;
pub mod history;
pub mod humans;
pub mod params;
pub mod perception;
pub mod policy;
pub mod radio;
pub mod report;
pub mod route;
pub mod score;
mod simulation;
mod stats;
mod step;
pub mod world;

pub use actions::{Action, Command, Inability, Refusal, RefusalReason};
pub use city::City;
pub use history::{History, RestoreError};
pub use params::Params;
pub use perception::{perceive, Observation, Sight};
pub use policy::Policy;
pub use radio::{Message, Radio};
pub use score::Score;
pub use simulation::Simulation;
pub use stats::{stats, Stats};
pub use world::{fieryness, BuildingState, Human, HumanKind, World};
