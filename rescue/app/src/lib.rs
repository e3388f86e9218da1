//! The rescue application: a run of the simulator with the command centre ([`run`]), the
//! simulated expert at the trainer's place ([`expert`]) and the published experiment
//! ([`paper`]), a run a
//! trainer can rewind ([`rewind`]), what the trainer's interface shows ([`view`]) and its web
//! server ([`web`]). The `rescue` command is `src/bin/rescue.rs`.

pub mod expert;
pub mod paper;
pub mod pddl_plan;
pub mod record;
pub mod rewind;
pub mod run;
pub mod view;
pub mod web;
