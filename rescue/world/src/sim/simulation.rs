//! A running simulation: the city, the world now, and every step so far.

use super::actions::{Command, Refusal};
use super::city::City;
use super::history::{History, RestoreError};
use super::score::{self, Score};
use super::stats::{stats, Stats};
use super::step::advance;
use super::world::World;
use super::{collapse, fire};
use std::sync::Arc;

/// A running simulation: the city, the world now, and every step so far.
#[derive(Debug, Clone)]
pub struct Simulation {
    city: Arc<City>,
    world: World,
    history: History,
}

impl Simulation {
    /// The world at time 0: the earthquake has struck (collapses, burials, debris) and the
    /// scenario's fires burn.
    pub fn new(city: City, seed: u64) -> Simulation {
        let city = Arc::new(city);
        let mut world = World::new(&city, seed);
        collapse::earthquake(&city, &mut world, 1.0);
        for &area in &city.scenario.fires {
            if let Some(slot) = city.slot(area) {
                fire::ignite(&city, &mut world, slot);
            }
        }
        let history = History::new(&world, city.params.keyframe_interval);
        Simulation { city, world, history }
    }

    /// The same city from another world (a situation arranged by hand, a world restored
    /// from elsewhere); history starts again from it.
    pub fn with_world(self, world: World) -> Simulation {
        let history = History::new(&world, self.city.params.keyframe_interval);
        Simulation { city: self.city, world, history }
    }

    pub fn city(&self) -> &City {
        &self.city
    }

    /// Shared, for threads that read the city while the simulation runs.
    pub fn shared_city(&self) -> Arc<City> {
        Arc::clone(&self.city)
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn history(&self) -> &History {
        &self.history
    }

    /// One step with these commands; gives the commands that changed nothing, with reasons.
    pub fn step(&mut self, commands: &[Command]) -> Vec<Refusal> {
        let refusals = advance(&self.city, &mut self.world, commands);
        self.history.record(commands, &self.world);
        refusals
    }

    /// The world at a past time, exactly as it was.
    pub fn restore(&self, t: u32) -> Result<World, RestoreError> {
        self.history.restore(&self.city, t)
    }

    /// Goes back to time `t`, forgetting the steps after it.
    pub fn rewind(&mut self, t: u32) -> Result<(), RestoreError> {
        self.world = self.restore(t)?;
        self.history.truncate(t);
        Ok(())
    }

    pub fn score(&self) -> Score {
        score::score(&self.city, &self.world)
    }

    pub fn stats(&self) -> Stats {
        stats(&self.city, &self.world)
    }
}
