//! A simple built-in policy, so that a simulation shows rescue work without a command centre:
//! every agent sees the whole world and goes for the nearest job of its kind along passable
//! paths. Ambulance teams dig out the nearest buried human, agent or civilian, and carry hurt
//! civilians to the nearest refuge (teams that meet at one victim dig together); fire brigades
//! pour water on the nearest fire, and refill at a refuge or hydrant when empty; police forces
//! clear the nearest blocked road, and once none is, the nearest with debris. The goal
//! reasoner of the command centre replaces it.
//!
//! "Nearest" comes from one search per kind of job and step, from all the jobs outwards
//! ([`Field`]), so the policy costs the same for 10 agents or 1,000.

use super::actions::{Action, Command};
use super::city::City;
use super::route::Field;
use super::world::{fieryness, Human, HumanKind, World};
use crate::map::AreaIdx;
use std::cell::OnceCell;
use std::collections::HashMap;

/// The built-in policy. It keeps nothing between steps: its commands are a function of the
/// world, so a run with it is a function of the seed.
#[derive(Debug, Clone, Default)]
pub struct Policy;

/// What the agents' choices look at, gathered once per step; each field is searched the first
/// time an agent needs it.
struct Jobs<'c> {
    city: &'c City,
    blocked: Vec<bool>,
    /// Civilians who need an ambulance, by area (indices into the humans, in order).
    in_need: HashMap<AreaIdx, Vec<usize>>,
    burning: Vec<AreaIdx>,
    /// The roads to clear, in area order: the blocked ones while there are any, then those
    /// with debris.
    debris: Vec<AreaIdx>,
    fields: [OnceCell<Field>; 5],
}

#[derive(Clone, Copy)]
enum Job {
    Victims = 0,
    Refuges = 1,
    Water = 2,
    Fires = 3,
    Debris = 4,
}

impl Jobs<'_> {
    /// The nearest job of this kind from `here`.
    fn nearest(&self, job: Job, here: AreaIdx) -> Option<AreaIdx> {
        let field = self.fields[job as usize].get_or_init(|| {
            let mut targets: Vec<AreaIdx> = match job {
                Job::Victims => self.in_need.keys().copied().collect(),
                Job::Refuges => self.city.refuges.clone(),
                Job::Water => self.city.refuges.iter().chain(&self.city.hydrants).copied().collect(),
                Job::Fires => self.burning.clone(),
                Job::Debris => self.debris.clone(),
            };
            // Ties between equally near jobs go to the first in area order, whatever the
            // order jobs were found in.
            targets.sort_unstable();
            Field::new(self.city, &self.blocked, &targets)
        });
        field.nearest(here).map(|(a, _)| a)
    }
}

impl Policy {
    /// One command for every agent that can act.
    pub fn commands(&self, city: &City, world: &World) -> Vec<Command> {
        let mut in_need: HashMap<AreaIdx, Vec<usize>> = HashMap::new();
        for (i, h) in world.humans.iter().enumerate() {
            if needs_help(city, h) {
                in_need.entry(h.area).or_default().push(i);
            }
        }
        let blocked = world.blocked_areas(city);
        // Debris that leaves a lane stops no one: the blocked roads come first.
        let mut debris: Vec<AreaIdx> = world.roads_with_debris();
        if debris.iter().any(|r| blocked[r.index()]) {
            debris.retain(|r| blocked[r.index()]);
        }
        debris.sort_unstable();
        let jobs = Jobs {
            city,
            blocked,
            in_need,
            burning: city
                .buildings
                .iter()
                .zip(&world.buildings)
                .filter(|(_, b)| fieryness::on_fire(b.fieryness))
                .map(|(c, _)| c.area)
                .collect(),
            debris,
            fields: Default::default(),
        };
        let mut out = Vec::new();
        for agent in world.humans.iter().filter(|h| h.kind.is_agent() && h.can_act()) {
            let action = match agent.kind {
                HumanKind::AmbulanceTeam => ambulance(city, world, &jobs, agent),
                HumanKind::FireBrigade => brigade(city, &jobs, agent),
                HumanKind::PoliceForce => police(city, &jobs, agent),
                HumanKind::Civilian => None,
            };
            out.push(Command { agent: agent.id, action: action.unwrap_or(Action::Rest) });
        }
        out
    }
}

/// A human an ambulance should go to: a buried one, agent or civilian, or a civilian hurt,
/// alive, not aboard and not in a refuge. An unhurt civilian needs no one: RCRS's civilians
/// walk to a refuge by themselves while they are neither hurt nor buried.
fn needs_help(city: &City, h: &Human) -> bool {
    h.alive()
        && h.carried_by.is_none()
        && (h.buriedness > 0 || (h.kind == HumanKind::Civilian && h.damage > 0 && !city.is_refuge(h.area)))
}

fn ambulance(city: &City, world: &World, jobs: &Jobs, agent: &Human) -> Option<Action> {
    let here = agent.area;
    if agent.carrying.is_some() {
        if city.is_refuge(here) {
            return Some(Action::Unload);
        }
        return jobs.nearest(Job::Refuges, here).map(|to| Action::Move { to });
    }
    if let Some(&v) = jobs.in_need.get(&here).and_then(|v| v.first()) {
        let victim = &world.humans[v];
        return Some(if victim.buriedness > 0 {
            Action::Rescue { human: victim.id }
        } else {
            Action::Load { human: victim.id }
        });
    }
    jobs.nearest(Job::Victims, here).map(|to| Action::Move { to })
}

fn brigade(city: &City, jobs: &Jobs, agent: &Human) -> Option<Action> {
    let here = agent.area;
    let fire = &city.settings.fire;
    let at_water = city.is_refuge(here) || city.is_hydrant(here);
    if agent.water == 0 || (agent.water < fire.tank_maximum && at_water) {
        if at_water {
            return Some(Action::Rest);
        }
        return jobs.nearest(Job::Water, here).map(|to| Action::Move { to });
    }
    let target = jobs.nearest(Job::Fires, here)?;
    let reach = super::city::distance(city.position(here), city.position(target));
    if reach <= f64::from(fire.extinguish_max_distance) {
        return Some(Action::Extinguish { building: target, water: fire.extinguish_max_sum });
    }
    Some(Action::Move { to: target })
}

fn police(city: &City, jobs: &Jobs, agent: &Human) -> Option<Action> {
    let here = agent.area;
    let on = |r: &AreaIdx| jobs.debris.binary_search(r).is_ok();
    if let Some(road) = std::iter::once(here).chain(city.map.neighbours(here).iter().copied()).find(|r| on(r)) {
        return Some(Action::Clear { road });
    }
    jobs.nearest(Job::Debris, here).map(|to| Action::Move { to })
}
