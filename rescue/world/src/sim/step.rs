//! One step of the world: the agents' commands, then fire, then health, then what happens by
//! chance (ignitions, aftershocks).

use super::actions::{self, Command, Refusal};
use super::city::City;
use super::world::World;
use super::{collapse, fire, humans};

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
