//! The agents' commands and what they do to the world: move, extinguish, clear, rescue
//! (unbury), load, unload and rest. A command that the rules of RCRS would not carry out (a
//! buried agent's, one out of range, one of the wrong kind of agent) changes nothing and is
//! reported with its reason, as the kernel drops it.

use super::city::{distance, City};
use super::route;
use super::world::{HumanKind, World};
use crate::map::AreaIdx;

/// What an agent does in one step.
#[derive(Debug, Clone, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "action")]
pub enum Action {
    /// Walk towards an area along the shortest passable path, as far as one step goes.
    Move {
        to: AreaIdx,
    },
    /// Pour water on a building within reach (fire brigades).
    Extinguish {
        building: AreaIdx,
        water: u32,
    },
    /// Clear debris of a road the agent stands on or next to (police forces).
    Clear {
        road: AreaIdx,
    },
    /// Dig out a buried human in the same area: buriedness goes down by one (ambulance teams).
    Rescue {
        human: u32,
    },
    /// Take an unburied civilian in the same area aboard (ambulance teams).
    Load {
        human: u32,
    },
    /// Set down the civilian aboard, here (ambulance teams).
    Unload,
    Rest,
}

/// An action for the agent with this entity id.
#[derive(Debug, Clone, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Command {
    pub agent: u32,
    #[serde(flatten)]
    pub action: Action,
}

/// A command that changed nothing, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refusal {
    pub command: Command,
    pub reason: RefusalReason,
}

impl Refusal {
    /// The agent itself cannot act (dead or buried), whatever it is told.
    pub fn agent_unable(&self) -> bool {
        matches!(self.reason, RefusalReason::AgentUnable(_))
    }
}

/// Why the simulator carried out no part of a command. The text is the one the run's report
/// and the centre's goal history show.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RefusalReason {
    #[error("no agent has id {0}")]
    NoSuchAgent(u32),
    #[error("{0} is a civilian")]
    Civilian(u32),
    #[error("one command per agent per step: the first counts")]
    SecondCommand,
    #[error("the kernel ignores commands of the first {0} steps (kernel.agents.ignoreuntil)")]
    IgnoredUntil(u32),
    #[error("the agent is {0}")]
    AgentUnable(Inability),
    #[error("only a {} can do that, not a {}", .wanted.name(), .actual.name())]
    WrongKind { wanted: HumanKind, actual: HumanKind },
    #[error("no area {0}")]
    NoSuchArea(u32),
    #[error("the target is not a building")]
    NotABuilding,
    /// `distance` in millimetres, `reach` in metres.
    #[error("the building is {:.0} m away, beyond the {reach} m a hose reaches", .distance / 1e3)]
    OutOfReach { distance: f64, reach: u32 },
    #[error("the tank is empty")]
    TankEmpty,
    #[error("no debris within reach on that road")]
    NoDebrisInReach,
    #[error("no human has id {0}")]
    NoSuchHuman(u32),
    #[error("{0} is not here")]
    NotHere(u32),
    #[error("{0} is dead")]
    TargetDead(u32),
    #[error("{0} is not buried")]
    NotBuried(u32),
    #[error("the ambulance already carries someone")]
    AlreadyCarrying,
    #[error("{0} is not a civilian")]
    NotACivilian(u32),
    #[error("{0} is still buried")]
    StillBuried(u32),
    #[error("{0} is already aboard an ambulance")]
    AlreadyAboard(u32),
    #[error("the ambulance carries nobody")]
    CarriesNobody,
    #[error("no path leads there")]
    NoPath,
}

// A distance is never NaN, so equality is total.
impl Eq for RefusalReason {}

/// Why an agent cannot act at all.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inability {
    Dead,
    Buried,
}

impl std::fmt::Display for Inability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Inability::Dead => "dead",
            Inability::Buried => "buried",
        })
    }
}

/// Water poured on each building slot this step, for the fire model.
pub type Water = Vec<(u32, f64)>;

/// Carries out one step's commands: first every command that acts where the agent stands, in
/// the order of the humans, then the moves. Gives the water poured and the refusals.
pub fn apply(city: &City, world: &mut World, commands: &[Command]) -> (Water, Vec<Refusal>) {
    let mut refusals = Vec::new();
    let mut water = Vec::new();
    let mut chosen: Vec<Option<&Command>> = vec![None; world.humans.len()];
    for c in commands {
        let refuse = |reason: RefusalReason| Refusal { command: c.clone(), reason };
        let Some(i) = world.human_index(c.agent) else {
            refusals.push(refuse(RefusalReason::NoSuchAgent(c.agent)));
            continue;
        };
        if world.humans[i].kind == HumanKind::Civilian {
            refusals.push(refuse(RefusalReason::Civilian(c.agent)));
        } else if chosen[i].is_some() {
            refusals.push(refuse(RefusalReason::SecondCommand));
        } else if world.time < city.settings.kernel.ignore_until {
            refusals.push(refuse(RefusalReason::IgnoredUntil(city.settings.kernel.ignore_until)));
        } else if !world.humans[i].alive() {
            refusals.push(refuse(RefusalReason::AgentUnable(Inability::Dead)));
        } else if world.humans[i].buriedness > 0 {
            refusals.push(refuse(RefusalReason::AgentUnable(Inability::Buried)));
        } else {
            chosen[i] = Some(c);
        }
    }
    for (i, c) in chosen.iter().enumerate() {
        let Some(c) = c else { continue };
        if matches!(c.action, Action::Move { .. }) {
            continue;
        }
        if let Err(reason) = act(city, world, i, &c.action, &mut water) {
            refusals.push(Refusal { command: (*c).clone(), reason });
        }
    }
    let blocked = world.blocked_areas(city);
    for (i, c) in chosen.iter().enumerate() {
        let Some(c @ Command { action: Action::Move { to }, .. }) = c else { continue };
        if let Err(reason) = walk(city, world, &blocked, i, *to) {
            refusals.push(Refusal { command: (*c).clone(), reason });
        }
    }
    (water, refusals)
}

fn act(city: &City, world: &mut World, i: usize, action: &Action, water: &mut Water) -> Result<(), RefusalReason> {
    let agent = &world.humans[i];
    let kind = agent.kind;
    let need = |wanted: HumanKind| {
        if kind == wanted {
            Ok(())
        } else {
            Err(RefusalReason::WrongKind { wanted, actual: kind })
        }
    };
    let here = agent.area;
    match *action {
        Action::Rest | Action::Move { .. } => Ok(()),
        Action::Extinguish { building, water: amount } => {
            need(HumanKind::FireBrigade)?;
            let slot = city.slot(valid(city, building)?).ok_or(RefusalReason::NotABuilding)?;
            let reach = distance(city.position(here), city.position(building));
            let max = city.settings.fire.extinguish_max_distance;
            if reach > f64::from(max) {
                return Err(RefusalReason::OutOfReach { distance: reach, reach: max / 1000 });
            }
            let poured = amount.min(world.humans[i].water).min(city.settings.fire.extinguish_max_sum);
            if poured == 0 {
                return Err(RefusalReason::TankEmpty);
            }
            world.humans[i].water -= poured;
            water.push((slot, f64::from(poured)));
            Ok(())
        }
        Action::Clear { road } => {
            need(HumanKind::PoliceForce)?;
            let road = valid(city, road)?;
            let near = road == here || city.map.neighbours(here).contains(&road);
            let reach = f64::from(city.settings.clear.repair_distance);
            let pos = city.position(here);
            let mut rate = city.settings.clear.repair_rate;
            let mut found = false;
            let on_road = world.blockades_on(road);
            for b in world.blockades[on_road].iter_mut().filter(|b| b.repair_cost > 0) {
                if !near && distance(pos, b.position) > reach {
                    continue;
                }
                found = true;
                let cleared = rate.min(b.repair_cost);
                b.repair_cost -= cleared;
                rate -= cleared;
                if rate == 0 {
                    break;
                }
            }
            if found {
                Ok(())
            } else {
                Err(RefusalReason::NoDebrisInReach)
            }
        }
        Action::Rescue { human } => {
            need(HumanKind::AmbulanceTeam)?;
            let t = target(world, human, here)?;
            let victim = &mut world.humans[t];
            if victim.buriedness == 0 {
                return Err(RefusalReason::NotBuried(human));
            }
            victim.buriedness -= 1;
            Ok(())
        }
        Action::Load { human } => {
            need(HumanKind::AmbulanceTeam)?;
            if world.humans[i].carrying.is_some() {
                return Err(RefusalReason::AlreadyCarrying);
            }
            let t = target(world, human, here)?;
            let victim = &world.humans[t];
            if victim.kind != HumanKind::Civilian {
                return Err(RefusalReason::NotACivilian(human));
            }
            if victim.buriedness > 0 {
                return Err(RefusalReason::StillBuried(human));
            }
            if victim.carried_by.is_some() {
                return Err(RefusalReason::AlreadyAboard(human));
            }
            world.humans[t].carried_by = Some(i as u32);
            world.humans[t].in_bed = false;
            world.humans[i].carrying = Some(t as u32);
            Ok(())
        }
        Action::Unload => {
            need(HumanKind::AmbulanceTeam)?;
            let t = world.humans[i].carrying.take().ok_or(RefusalReason::CarriesNobody)?;
            world.humans[t as usize].carried_by = None;
            world.humans[t as usize].area = here;
            Ok(())
        }
    }
}

/// An area of this map.
fn valid(city: &City, area: AreaIdx) -> Result<AreaIdx, RefusalReason> {
    if area.index() < city.map.areas().len() {
        Ok(area)
    } else {
        Err(RefusalReason::NoSuchArea(area.0))
    }
}

/// The human with entity id `id`, in area `here` and alive.
fn target(world: &World, id: u32, here: AreaIdx) -> Result<usize, RefusalReason> {
    let t = world.human_index(id).ok_or(RefusalReason::NoSuchHuman(id))?;
    let h = &world.humans[t];
    if h.area != here {
        return Err(RefusalReason::NotHere(id));
    }
    if !h.alive() {
        return Err(RefusalReason::TargetDead(id));
    }
    Ok(t)
}

/// Walks agent `i` towards `to` as far as one step goes, with whoever it carries.
fn walk(city: &City, world: &mut World, blocked: &[bool], i: usize, to: AreaIdx) -> Result<(), RefusalReason> {
    let to = valid(city, to)?;
    let from = world.humans[i].area;
    // With debris in every way, the agent walks the shortest way regardless, into the first
    // blocked road, where the debris stops it, as RCRS's traffic simulator stops agents at
    // blockades.
    let path = match route::path(city, blocked, from, to) {
        Some(path) => path,
        None => {
            let open = vec![false; blocked.len()];
            let mut path = route::path(city, &open, from, to).ok_or(RefusalReason::NoPath)?;
            if let Some(stop) = path.iter().position(|a| blocked[a.index()]) {
                path.truncate(stop + 1);
            }
            path
        }
    };
    let mut budget = u64::from(city.params.move_distance);
    let (mut at, mut walked) = (from, 0u64);
    for next in path {
        let length = route::length(city, at, &[next]);
        // A link longer than a whole step is still walked, in one step.
        if length > budget && at != from {
            break;
        }
        let length = length.min(budget);
        budget -= length;
        walked += length;
        at = next;
    }
    let agent = &mut world.humans[i];
    agent.area = at;
    agent.travel += walked;
    if let Some(c) = agent.carrying {
        world.humans[c as usize].area = at;
    }
    Ok(())
}
