//! The disaster simulator: a city after an earthquake, step by step, deterministic for a seed.
//! [`City`] is what does not change (the map, the config, derived tables), [`World`] what
//! does; a step applies the agents' commands ([`actions`]), then fire ([`fire`]), then health
//! ([`humans`]), then random ignitions and aftershocks, and is recorded in [`History`].

pub mod actions;
pub mod centre;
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
pub mod world;

pub use actions::{Action, Command, Refusal};
pub use centre::{CentreWorld, Uplink};
pub use city::City;
pub use history::{History, RestoreError};
pub use params::Params;
pub use perception::{perceive, Observation, Sight};
pub use policy::Policy;
pub use radio::{Message, Radio};
pub use score::Score;
pub use world::{fieryness, BuildingState, Human, HumanKind, World};

use std::sync::Arc;

/// A running simulation: the city, the world now, and every step so far.
#[derive(Debug, Clone)]
pub struct Simulation {
    city: Arc<City>,
    world: World,
    history: History,
}

/// What a step did, in numbers.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Stats {
    pub time: u32,
    /// Buildings on fire (fieryness 1 to 3).
    pub fires: u32,
    /// Living humans still buried.
    pub buried: u32,
    /// Roads that cannot be walked through (see [`World::blocked_areas`]).
    pub blocked_roads: u32,
    /// Roads with any debris left.
    pub roads_with_debris: u32,
    pub civilians_alive: u32,
    /// Civilians alive in a refuge.
    pub civilians_in_refuges: u32,
    pub score: f64,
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

/// The numbers of a world.
pub fn stats(city: &City, world: &World) -> Stats {
    let alive_civilians = world.humans.iter().filter(|h| h.kind == HumanKind::Civilian && h.alive());
    Stats {
        time: world.time,
        fires: world.buildings.iter().filter(|b| fieryness::on_fire(b.fieryness)).count() as u32,
        buried: world.humans.iter().filter(|h| h.alive() && h.buriedness > 0).count() as u32,
        blocked_roads: world.blocked_areas(city).iter().filter(|&&b| b).count() as u32,
        roads_with_debris: world.roads_with_debris().len() as u32,
        civilians_alive: alive_civilians.clone().count() as u32,
        civilians_in_refuges: alive_civilians.filter(|h| h.carried_by.is_none() && city.is_refuge(h.area)).count()
            as u32,
        score: score::score(city, world).total,
    }
}

/// One step of the world: commands, fire, health, then what happens by chance.
pub(crate) fn advance(city: &City, world: &mut World, commands: &[Command]) -> Vec<Refusal> {
    let (water, refusals) = actions::apply(city, world, commands);
    fire::step(city, world, &water);
    humans::step(city, world);
    for _ in 0..poisson(&mut world.rng, city.settings.ignition.random_lambda) {
        let unburnt: Vec<u32> = (0..world.buildings.len() as u32)
            .filter(|&s| city.buildings[s as usize].flammable && world.buildings[s as usize].fieryness == 0)
            .collect();
        if !unburnt.is_empty() {
            let pick = unburnt[world.rng.below(unburnt.len() as u64) as usize];
            fire::ignite(city, world, pick);
        }
    }
    world.time += 1;
    let now = world.time;
    for shock in city.scenario.aftershocks.iter().filter(|a| a.time == now) {
        collapse::earthquake(city, world, shock.intensity);
    }
    refusals
}

/// A Poisson draw (Knuth's method; the means here are small).
fn poisson(rng: &mut splitmix::SplitMix64, mean: f64) -> u32 {
    if mean <= 0.0 || !mean.is_finite() {
        return 0;
    }
    let limit = (-mean.min(50.0)).exp();
    let (mut k, mut p) = (0, rng.unit());
    while p > limit {
        k += 1;
        p *= rng.unit();
    }
    k
}
