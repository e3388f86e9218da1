//! Every step of a run, kept so that any past step can be restored exactly: a full copy of the
//! world every few steps (a keyframe), the commands of every step, and the fingerprint of the
//! world after every step. A step between keyframes is restored by replaying the commands from
//! the keyframe before it (the simulation is a function of the world and the commands), and
//! the fingerprint proves the replay exact.

use super::actions::Command;
use super::city::City;
use super::world::World;

#[derive(Debug, Clone, Default)]
pub struct History {
    /// Worlds at times 0, k, 2k, ...
    keyframes: Vec<World>,
    interval: u32,
    /// The commands of step t (from time t to t + 1) at index t.
    commands: Vec<Vec<Command>>,
    /// The fingerprint of the world at time t at index t.
    digests: Vec<u64>,
}

/// Why a step cannot be restored.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RestoreError {
    #[error("step {asked} has not happened yet: the run is at step {now}")]
    Future { asked: u32, now: u32 },
    #[error("replaying to step {0} gave another world than the one recorded")]
    Diverged(u32),
}

impl History {
    /// A history starting with the world at time 0.
    pub fn new(start: &World, interval: u32) -> History {
        History {
            keyframes: vec![start.clone()],
            interval: interval.max(1),
            commands: Vec::new(),
            digests: vec![start.digest()],
        }
    }

    /// Records a step: its commands and the world they led to.
    pub fn record(&mut self, commands: &[Command], after: &World) {
        self.commands.push(commands.to_vec());
        self.digests.push(after.digest());
        if after.time % self.interval == 0 {
            self.keyframes.push(after.clone());
        }
    }

    /// The last time recorded.
    pub fn now(&self) -> u32 {
        self.commands.len() as u32
    }

    /// The commands of step `t` (from time t to t + 1).
    pub fn commands(&self, t: u32) -> Option<&[Command]> {
        self.commands.get(t as usize).map(Vec::as_slice)
    }

    /// The fingerprint of the world at time `t`.
    pub fn digest(&self, t: u32) -> Option<u64> {
        self.digests.get(t as usize).copied()
    }

    /// The world at time `t`, exactly as it was.
    pub fn restore(&self, city: &City, t: u32) -> Result<World, RestoreError> {
        if t > self.now() {
            return Err(RestoreError::Future { asked: t, now: self.now() });
        }
        let k = ((t / self.interval) as usize).min(self.keyframes.len() - 1);
        let mut world = self.keyframes[k].clone();
        while world.time < t {
            let commands = &self.commands[world.time as usize];
            super::step::advance(city, &mut world, commands);
        }
        if Some(world.digest()) != self.digest(t) {
            return Err(RestoreError::Diverged(t));
        }
        Ok(world)
    }

    /// Forgets every step after `t` (the trainer rewound and goes on from there).
    pub fn truncate(&mut self, t: u32) {
        self.commands.truncate(t as usize);
        self.digests.truncate(t as usize + 1);
        self.keyframes.truncate((t / self.interval) as usize + 1);
    }

    /// Bytes held, roughly: the keyframes' buildings, blockades and humans, and the commands.
    pub fn bytes(&self) -> usize {
        let world = |w: &World| {
            w.buildings.len() * std::mem::size_of::<super::world::BuildingState>()
                + w.blockades.len() * std::mem::size_of::<super::world::Blockade>()
                + w.humans.len() * std::mem::size_of::<super::world::Human>()
        };
        self.keyframes.iter().map(world).sum::<usize>()
            + self.commands.iter().map(|c| c.len() * std::mem::size_of::<Command>()).sum::<usize>()
            + self.digests.len() * 8
    }
}
