//! A run under the trainer's control: stepped, paused between steps, and rewound to any past
//! step, with the world and what the centre knew restored exactly as they were then, so that
//! a correction is made against the decisions of that moment and the run goes on from it with
//! the corrected rules.
//!
//! The simulator keeps its own history ([`Simulation::rewind`](rescue_world::sim::Simulation::rewind));
//! the centre's knowledge, the radio (its queue and its noise's generator) and the centre's
//! checkpoint (its agents' tasks) are kept here, one copy before each step; the goals book is
//! cut back ([`Centre::rewind`]).

use crate::run::{StepLine, System};
use rescue_centre::centre::{CentreError, Checkpoint};
use rescue_centre::known::CentreWorld;
use rescue_centre::uplink::UplinkStats;
use rescue_world::sim::radio::RadioCheckpoint;

/// The run and what is needed to go back in it.
pub struct RewindableRun {
    pub system: System,
    /// Before step t: what the centre knew, the radio, the counts of reports, the centre's
    /// checkpoint.
    before: Vec<(CentreWorld, RadioCheckpoint, UplinkStats, Checkpoint)>,
}

/// Why a rewind could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RewindError {
    #[error("step {0} has not been run yet (the run is at step {1})")]
    Future(u32, u32),
    #[error("step {0} is before the first step kept, {1}")]
    Past(u32, u32),
    #[error("{0}")]
    World(#[from] rescue_world::sim::RestoreError),
    #[error(transparent)]
    Centre(#[from] CentreError),
}

impl RewindableRun {
    pub fn new(system: System) -> RewindableRun {
        RewindableRun { system, before: Vec::new() }
    }

    /// The step the run is at: the next one to be run.
    pub fn time(&self) -> u32 {
        self.system.sim.world().time
    }

    /// Runs one step. A step that fails (the rules cannot hold what the centre heard) leaves
    /// the run at its start: the world has not moved, the reports are put back, and the
    /// centre is as it was, so the trainer can load other rules and step again.
    pub fn step(&mut self) -> Result<StepLine, CentreError> {
        let u = &self.system.uplink;
        let kept = (u.centre.clone(), u.radio.checkpoint(), u.stats, self.system.centre.checkpoint());
        match self.system.step() {
            Ok(line) => {
                self.before.push(kept);
                Ok(line)
            }
            Err(e) => {
                let time = self.time();
                let s = &mut self.system;
                let (known, radio, checkpoint);
                (known, radio, s.uplink.stats, checkpoint) = kept;
                s.uplink.centre = known;
                s.uplink.radio.rewind(radio);
                s.centre.rewind(s.sim.city(), &s.uplink.centre, time, checkpoint)?;
                Err(e)
            }
        }
    }

    /// Goes back to the start of step `time`: the world as it was, what the centre knew when
    /// it decided step `time - 1`, and the goals as they stood then. The next step runs step
    /// `time` again, with the rules as they are now.
    pub fn rewind(&mut self, time: u32) -> Result<(), RewindError> {
        let now = self.time();
        if time > now {
            return Err(RewindError::Future(time, now));
        }
        let start = self.before.first().map_or(now, |_| now - self.before.len() as u32);
        if time < start {
            return Err(RewindError::Past(time, start));
        }
        if time == now {
            return Ok(());
        }
        let (known, radio, stats, checkpoint) = self.before[(time - start) as usize].clone();
        let s = &mut self.system;
        // The centre first: it changes nothing unless its rules hold what it knew then. The
        // world's history is replayed only to a step it recorded, and is checked as it goes.
        s.centre.rewind(s.sim.city(), &known, time, checkpoint)?;
        s.sim.rewind(time)?;
        self.before.truncate((time - start) as usize);
        s.uplink.centre = known;
        s.uplink.radio.rewind(radio);
        s.uplink.stats = stats;
        Ok(())
    }
}
