//! Fire: buildings heat up, ignite, burn their fuel, radiate onto their neighbours, cool
//! down, and are put out with water. A simplification of RCRS's fire simulator, which
//! models the air in 5 m cells and rays between walls; here each building is one body with a
//! heat capacity, and radiation goes from building to building by the gap between them. The
//! constants are RCRS's where it has them (see [`Params`](super::params::Params)):
//!
//! - a building ignites when its temperature reaches the ignition point of its material
//!   (`resq-fire.<material>_ignition`, 47 °C) and it has fuel left;
//! - burning, it consumes `burn_speed` of its initial fuel per step, and the energy heats it;
//! - it keeps `heat_kept` of its heat above the air from one step to the next: so a building
//!   burning at full speed settles near 780 °C whatever its size;
//! - it radiates `radiation` × (temperature − air) × floor area per step, shared among the
//!   buildings near it by the gap between them (full share within 6 m, falling with the
//!   square of the gap, none beyond 30 m); a small wooden house burning 7 m away ignites its
//!   neighbour after a few steps, one 10 m away does not on its own;
//! - each unit of water takes `water_cooling` energy; below the ignition point the fire is
//!   out, and the building may ignite again when it heats up again;
//! - refuges and centres do not burn (`resq-fire.<kind>_inflammable: false`);
//! - a gas station that catches fire explodes: every flammable building within
//!   `ignition.gas_station.explosion.range` ignites.
//!
//! Fieryness follows RCRS: on fire, 1, 2 or 3 while at least 66 %, 33 % or any of the fuel is
//! left; burnt out (8) when none is; put out, 5, 6 or 7 by the same shares, or 4 for a
//! building that got water without ever burning.

use super::city::{distance, City};
use super::world::{fieryness, World};
use crate::map::BuildingKind;

/// One step of fire, with the water poured on buildings this step (slot, units).
pub fn step(city: &City, world: &mut World, water: &[(u32, f64)]) {
    let p = &city.params;
    let n = world.buildings.len();
    // Radiation received, from the temperatures at the start of the step.
    let mut received = vec![0.0; n];
    for (slot, b) in world.buildings.iter().enumerate() {
        if !b.burning {
            continue;
        }
        let out = p.radiation * (b.temperature - p.ambient).max(0.0) * city.buildings[slot].total_area;
        for &(to, share) in &city.radiates_to[slot] {
            received[to as usize] += out * share;
        }
    }
    let mut poured = vec![0.0; n];
    for &(slot, w) in water {
        poured[slot as usize] += w;
    }
    let mut exploded = Vec::new();
    for (slot, b) in world.buildings.iter_mut().enumerate() {
        let c = &city.buildings[slot];
        if !c.flammable {
            b.water += poured[slot];
            continue;
        }
        let ignition = city.settings.fire.ignition_point[c.material];
        let mut heat = (b.temperature - p.ambient) * c.capacity * p.heat_kept + received[slot];
        if b.burning {
            let burnt = b.fuel.min(c.fuel * p.burn_speed[c.material]);
            b.fuel -= burnt;
            heat += burnt;
        }
        let cooling = poured[slot] * p.water_cooling;
        heat = (heat - cooling).max(0.0);
        b.water += poured[slot];
        b.temperature = p.ambient + heat / c.capacity;
        let was_burning = b.burning;
        b.burning = b.temperature >= ignition && b.fuel > 0.0;
        if b.burning && !was_burning && b.fuel == c.fuel && is_gas_station(city, slot) {
            exploded.push(slot);
        }
        b.fieryness = level(b.burning, b.fuel, c.fuel, b.water);
    }
    for slot in exploded {
        explode(city, world, slot);
    }
}

/// Sets a building on fire: hot enough to burn. Does nothing to one that cannot burn.
pub fn ignite(city: &City, world: &mut World, slot: u32) {
    let c = &city.buildings[slot as usize];
    let b = &mut world.buildings[slot as usize];
    if !c.flammable || b.fuel <= 0.0 {
        return;
    }
    let ignition = city.settings.fire.ignition_point[c.material];
    b.temperature = b.temperature.max(ignition + 10.0);
    b.burning = true;
    b.fieryness = level(true, b.fuel, c.fuel, b.water);
}

fn is_gas_station(city: &City, slot: usize) -> bool {
    let area = city.buildings[slot].area;
    matches!(city.map.area(area).building().map(|b| b.kind), Some(BuildingKind::GasStation))
}

/// A gas station's explosion: every building within range ignites.
fn explode(city: &City, world: &mut World, slot: usize) {
    let here = city.position(city.buildings[slot].area);
    let range = i64::from(city.settings.ignition.gas_station_explosion_range);
    let mut hit = Vec::new();
    city.grid.near(here, range, |a| {
        if let Some(s) = city.slot(a) {
            if distance(here, city.position(a)) <= range as f64 {
                hit.push(s);
            }
        }
    });
    for s in hit {
        ignite(city, world, s);
    }
}

/// The fieryness of a building in this state.
pub fn level(burning: bool, fuel: f64, initial: f64, water: f64) -> u8 {
    let left = if initial > 0.0 { fuel / initial } else { 0.0 };
    if fuel <= 0.0 && initial > 0.0 {
        return fieryness::BURNT_OUT;
    }
    let share = |high: u8, mid: u8, low: u8| {
        if left >= 0.66 {
            high
        } else if left >= 0.33 {
            mid
        } else {
            low
        }
    };
    if burning {
        share(fieryness::HEATING, fieryness::BURNING, fieryness::INFERNO)
    } else if fuel < initial {
        share(fieryness::MINOR_DAMAGE, fieryness::MODERATE_DAMAGE, fieryness::SEVERE_DAMAGE)
    } else if water > 0.0 {
        fieryness::WATER_DAMAGE
    } else {
        fieryness::UNBURNT
    }
}
