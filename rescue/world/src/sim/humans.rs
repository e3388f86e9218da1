//! Health: injuries grow, humans lose their damage in HP every step and die at 0, fire hurts
//! those inside burning buildings, refuges heal and refill. After RCRS's misc simulator:
//!
//! - each cause's damage d, once above 0, grows by k·d² + l + n every step until the human is
//!   in a refuge bed (`misc.injury.<cause>.k`, `.l`, and n the mean of `.noise`), whatever
//!   became of its cause: a civilian dug out still needs a refuge. The noise's spread (sd
//!   0.01) is left out; over 300 steps it moves a damage by about ±0.2;
//! - a human in a building on fire gets a fire injury each step: slight while it heats,
//!   serious while it burns, critical in an inferno (`misc.injury.fire.<severity>`, times
//!   the agent's multiplier);
//! - in a refuge, an agent's damage is cleared at once; an injured civilian takes a free bed
//!   (`bedCapacity`), where it loses no HP and each damage goes down by k·d² + l + 2n a step,
//!   until all are 0 and the bed is free again; one without a bed waits, and its injuries
//!   grow as outside;
//! - a fire brigade in a refuge refills `fire.tank.refill_rate` per step, on a hydrant
//!   `fire.tank.refill_hydrant_rate`, up to `fire.tank.maximum`.

use super::city::City;
use super::collapse::multiplier;
use super::world::{fieryness, Cause, HumanKind, World};

pub fn step(city: &City, world: &mut World) {
    let misc = &city.settings.misc;
    let mut beds_used = vec![0u32; city.map.areas().len()];
    for h in world.humans.iter().filter(|h| h.in_bed && h.alive()) {
        beds_used[h.area.index()] += 1;
    }
    for i in 0..world.humans.len() {
        let h = &world.humans[i];
        if !h.alive() {
            continue;
        }
        let (area, kind) = (h.area, h.kind);
        let inside = if h.carried_by.is_some() { None } else { city.slot(area) };
        let level = inside.map_or(fieryness::UNBURNT, |s| world.buildings[s as usize].fieryness);
        let h = &mut world.humans[i];
        if fieryness::on_fire(level) {
            let severity = (level - fieryness::HEATING) as usize;
            h.injuries[Cause::Fire as usize] += misc.fire.damage[severity] * multiplier(misc.fire.multiplier, kind);
        }
        let causes = [&misc.collapse, &misc.bury, &misc.fire];
        let refuge = inside.is_some() && city.is_refuge(area);
        let hurt = h.injuries.iter().any(|d| *d > 0.0);
        if refuge && kind.is_agent() {
            h.injuries = [0.0; 3];
        } else if !refuge || h.buriedness > 0 {
            h.in_bed = false;
        } else if hurt && !h.in_bed && beds_used[area.index()] < city.beds(area) {
            h.in_bed = true;
            beds_used[area.index()] += 1;
        }
        if h.in_bed {
            for (d, injury) in h.injuries.iter_mut().zip(causes) {
                if *d > 0.0 {
                    *d = (*d - injury.k * *d * *d - injury.l - 2.0 * injury.noise.0).max(0.0);
                }
            }
            h.damage = h.injuries.iter().sum::<f64>().round() as u32;
            if h.damage == 0 {
                h.injuries = [0.0; 3];
                h.in_bed = false;
                beds_used[area.index()] -= 1;
            }
        } else {
            for (d, injury) in h.injuries.iter_mut().zip(causes) {
                if *d > 0.0 {
                    *d += injury.k * *d * *d + injury.l + injury.noise.0;
                }
            }
            h.damage = h.injuries.iter().sum::<f64>().round().min(f64::from(u32::MAX)) as u32;
            h.hp = h.hp.saturating_sub(h.damage);
        }
        if h.hp == 0 {
            // The dead stay dead: they take no more damage and free their bed.
            h.damage = 0;
            h.injuries = [0.0; 3];
            h.in_bed = false;
        }
        if kind == HumanKind::FireBrigade && h.carried_by.is_none() {
            let rate = if refuge {
                city.settings.fire.refill_rate
            } else if city.is_hydrant(area) {
                city.settings.fire.refill_hydrant_rate
            } else {
                0
            };
            h.water = (h.water + rate).min(city.settings.fire.tank_maximum);
        }
    }
}
