//! Health: injuries grow, humans lose their damage in HP every step and die at 0, fire hurts
//! those inside burning buildings, refuges heal and refill. After RCRS's misc simulator:
//!
//! - each cause's damage d grows by k·d² + l per step (`misc.injury.<cause>.k`, `.l`; the
//!   configs' small noise is left out), while the cause lasts: burial damage while buried,
//!   fire damage while the building burns (collapse injuries last until healed);
//! - a human in a building on fire gets a fire injury each step: slight while it heats,
//!   serious while it burns, critical in an inferno (`misc.injury.fire.<severity>`, times
//!   the agent's multiplier);
//! - in a refuge, an agent's damage is cleared at once; a civilian takes a free bed
//!   (`bedCapacity`) and heals, its damage halving each step; one without a bed waits, and
//!   keeps losing HP;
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
        for (cause, injury) in [(Cause::Collapse, &misc.collapse), (Cause::Bury, &misc.bury), (Cause::Fire, &misc.fire)]
        {
            let d = &mut h.injuries[cause as usize];
            let lasts = match cause {
                Cause::Collapse => true,
                Cause::Bury => h.buriedness > 0,
                Cause::Fire => fieryness::on_fire(level),
            };
            if *d > 0.0 && lasts {
                *d += injury.k * *d * *d + injury.l;
            }
        }
        let refuge = inside.is_some() && city.is_refuge(area);
        if refuge && kind.is_agent() {
            h.injuries = [0.0; 3];
        } else if refuge && h.buriedness == 0 {
            if !h.in_bed && beds_used[area.index()] < city.beds(area) {
                h.in_bed = true;
                beds_used[area.index()] += 1;
            }
            if h.in_bed {
                for d in &mut h.injuries {
                    *d = if *d < 1.0 { 0.0 } else { *d / 2.0 };
                }
            }
        } else {
            h.in_bed = false;
        }
        h.damage = h.injuries.iter().sum::<f64>().round().min(f64::from(u32::MAX)) as u32;
        h.hp = h.hp.saturating_sub(h.damage);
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
