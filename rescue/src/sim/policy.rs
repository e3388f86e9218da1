//! A simple built-in policy, so that a simulation shows rescue work without a command centre:
//! every agent sees the whole world and goes for the nearest job of its kind. Ambulance teams
//! dig out the nearest buried civilian no other team has taken, load it and carry it to the
//! nearest refuge; fire brigades pour water on the nearest fire, and refill at a refuge or
//! hydrant when empty; police forces clear the nearest blocked road. The goal reasoner of the
//! command centre replaces it.

use super::actions::{Action, Command};
use super::city::{distance, City};
use super::route;
use super::world::{fieryness, Human, HumanKind, World};
use crate::map::AreaIdx;
use std::collections::HashSet;

/// The built-in policy. It keeps nothing between steps: its commands are a function of the
/// world, so a run with it is a function of the seed.
#[derive(Debug, Clone, Default)]
pub struct Policy;

impl Policy {
    /// One command for every agent that can act.
    pub fn commands(&self, city: &City, world: &World) -> Vec<Command> {
        let blocked = world.blocked_areas(city);
        let mut taken: Vec<u32> = Vec::new();
        let mut out = Vec::new();
        for (i, agent) in world.humans.iter().enumerate() {
            if !agent.kind.is_agent() || !agent.can_act() {
                continue;
            }
            let action = match agent.kind {
                HumanKind::AmbulanceTeam => ambulance(city, world, &blocked, i, &mut taken),
                HumanKind::FireBrigade => brigade(city, world, &blocked, agent),
                HumanKind::PoliceForce => police(city, world, &blocked, agent),
                HumanKind::Civilian => None,
            };
            out.push(Command { agent: agent.id, action: action.unwrap_or(Action::Rest) });
        }
        out
    }
}

/// The candidate nearest to the agent along passable paths.
fn nearest(city: &City, blocked: &[bool], from: AreaIdx, candidates: impl Iterator<Item = AreaIdx>) -> Option<AreaIdx> {
    let targets: HashSet<AreaIdx> = candidates.collect();
    if targets.is_empty() {
        return None;
    }
    route::nearest(city, blocked, from, |a| targets.contains(&a)).map(|(a, _)| a)
}

fn ambulance(city: &City, world: &World, blocked: &[bool], i: usize, taken: &mut Vec<u32>) -> Option<Action> {
    let agent = &world.humans[i];
    let here = agent.area;
    if agent.carrying.is_some() {
        if city.is_refuge(here) {
            return Some(Action::Unload);
        }
        let refuge = nearest(city, blocked, here, city.refuges.iter().copied())?;
        return Some(Action::Move { to: refuge });
    }
    let needs_help = |h: &Human| {
        h.kind == HumanKind::Civilian
            && h.alive()
            && h.carried_by.is_none()
            && !(city.is_refuge(h.area))
            && (h.buriedness > 0 || city.slot(h.area).is_some() || h.damage > 0)
    };
    if let Some(v) = world.humans.iter().find(|h| h.area == here && needs_help(h)) {
        taken.push(v.id);
        return Some(if v.buriedness > 0 { Action::Rescue { human: v.id } } else { Action::Load { human: v.id } });
    }
    let open = world.humans.iter().filter(|h| needs_help(h) && !taken.contains(&h.id));
    let to = nearest(city, blocked, here, open.map(|h| h.area))?;
    if let Some(v) = world.humans.iter().find(|h| h.area == to && needs_help(h)) {
        taken.push(v.id);
    }
    Some(Action::Move { to })
}

fn brigade(city: &City, world: &World, blocked: &[bool], agent: &Human) -> Option<Action> {
    let here = agent.area;
    let fire = &city.settings.fire;
    if agent.water == 0 || (agent.water < fire.tank_maximum && (city.is_refuge(here) || city.is_hydrant(here))) {
        if city.is_refuge(here) || city.is_hydrant(here) {
            return Some(Action::Rest);
        }
        let water = city.refuges.iter().chain(&city.hydrants).copied();
        return nearest(city, blocked, here, water).map(|to| Action::Move { to });
    }
    let burning = city
        .buildings
        .iter()
        .zip(&world.buildings)
        .filter(|(_, b)| fieryness::on_fire(b.fieryness))
        .map(|(c, _)| c.area);
    let pos = city.position(here);
    let target = burning.min_by_key(|&a| (distance(pos, city.position(a)) as u64, a))?;
    if distance(pos, city.position(target)) <= f64::from(fire.extinguish_max_distance) {
        return Some(Action::Extinguish { building: target, water: fire.extinguish_max_sum });
    }
    route::path(city, blocked, here, target).map(|_| Action::Move { to: target })
}

fn police(city: &City, world: &World, blocked: &[bool], agent: &Human) -> Option<Action> {
    let here = agent.area;
    let roads = world.roads_with_debris();
    if let Some(&road) = roads.iter().find(|&&r| r == here || city.map.neighbours(here).contains(&r)) {
        return Some(Action::Clear { road });
    }
    nearest(city, blocked, here, roads.into_iter()).map(|to| Action::Move { to })
}
