//! The command centre's world: what the centre believes, built only from the reports its agents
//! get through the radio and from what it sees itself, never from the true [`World`] but
//! through [`perception`](rescue_world::sim::perception). Per entity it keeps the last known values, the
//! step they were seen at (`known_at`), who saw them and a revision number, so that a goal
//! reasoner can mirror it into rule-engine instances each step and copy only what changed
//! ([`CentreWorld::changed_since`]).
//!
//! Merging is by time: an observation replaces what is known of an entity when it is newer;
//! at the same step an exact value (an agent's own state) beats a rounded one (another's view
//! of it), and otherwise the first stays. Reports that arrive late therefore never overwrite
//! fresher knowledge. Entries naming an area the map does not have, or of the wrong kind, are
//! ignored and counted ([`CentreWorld::rejected`]): the map itself is the centre's from the
//! start (RCRS agents and centres get it at connection); what changes on it is not.
//!
//! Blocked roads are judged from the known debris with the simulator's own rule
//! (`Params::impassable_share` of the road's area), a value that is part of the static map.
//! A human whose rounded hp is 0 counts as dead, as RCRS agents must take it (hp below 500
//! rounds to 0).

use rescue_world::map::AreaIdx;
use rescue_world::sim::perception::{Observation, OwnState, SeenBlockade, SeenBuilding, SeenHuman};
use rescue_world::sim::radio::{self, Message};
use rescue_world::sim::world::{fieryness, HumanKind};
use rescue_world::sim::City;
use std::collections::BTreeMap;

/// A value as the centre knows it.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Known<T> {
    pub value: T,
    /// The step it was observed at.
    pub known_at: u32,
    /// The entity id of the observer (the centre's own for what it saw itself).
    pub by: u32,
    /// The centre's revision when it was stored (see [`CentreWorld::revision`]).
    pub revision: u64,
}

/// A building's last known state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct BuildingKnown {
    pub fieryness: u8,
    /// °C, rounded.
    pub temperature: u32,
    pub brokenness: u8,
}

/// A road's last known blockades (none: known clear).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct RoadKnown {
    pub blockades: Vec<SeenBlockade>,
}

impl RoadKnown {
    /// m² of debris known on the road.
    pub fn debris(&self) -> u64 {
        self.blockades.iter().map(|b| u64::from(b.repair_cost)).sum()
    }
}

/// A human's last known state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct HumanKnown {
    pub kind: HumanKind,
    pub area: AreaIdx,
    /// Entity id of the ambulance carrying it.
    pub carried_by: Option<u32>,
    pub hp: u32,
    pub damage: u32,
    pub buriedness: u32,
    /// Exact hp and damage (the human's own report), not rounded by another's perception.
    pub exact: bool,
}

impl HumanKnown {
    /// Alive as far as the centre can tell: rounded hp 0 counts as dead.
    pub fn alive(&self) -> bool {
        self.hp > 0
    }
}

/// One entity of the centre's world, for mirroring.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Entity<'a> {
    Building(AreaIdx, &'a Known<BuildingKnown>),
    Road(AreaIdx, &'a Known<RoadKnown>),
    /// Any human seen, agents included, by entity id.
    Human(u32, &'a Known<HumanKnown>),
    /// An agent's own report of itself, by entity id.
    Agent(u32, &'a Known<OwnState>),
    /// A civilian heard calling for help, by entity id, with the area of the listener.
    Call(u32, &'a Known<AreaIdx>),
}

/// What the centre believes.
#[derive(Debug, Clone, PartialEq)]
pub struct CentreWorld {
    /// Per area index: `Some` slot for buildings, `None` for roads (the static map).
    is_building: Vec<bool>,
    buildings: Vec<Option<Known<BuildingKnown>>>,
    roads: Vec<Option<Known<RoadKnown>>>,
    humans: BTreeMap<u32, Known<HumanKnown>>,
    agents: BTreeMap<u32, Known<OwnState>>,
    calls: BTreeMap<u32, Known<AreaIdx>>,
    /// Per area index: whether a report came from it.
    visited: Vec<bool>,
    /// The areas reports came from, each once, with the revision of the first report.
    visits: Vec<(u64, AreaIdx)>,
    /// The latest step of anything merged.
    time: u32,
    revision: u64,
    merged: u64,
    rejected: u64,
}

impl CentreWorld {
    /// Knowing the map and nothing of what happens on it.
    pub fn new(city: &City) -> CentreWorld {
        let n = city.map.areas().len();
        CentreWorld {
            is_building: city.map.areas().iter().map(|a| a.is_building()).collect(),
            buildings: vec![None; n],
            roads: vec![None; n],
            humans: BTreeMap::new(),
            agents: BTreeMap::new(),
            calls: BTreeMap::new(),
            visited: vec![false; n],
            visits: Vec::new(),
            time: 0,
            revision: 0,
            merged: 0,
            rejected: 0,
        }
    }

    /// Takes in an observation by observer `by`, newer wins.
    pub fn merge(&mut self, by: u32, obs: &Observation) {
        self.revision += 1;
        self.merged += 1;
        self.time = self.time.max(obs.time);
        let t = obs.time;
        let stamp = Stamp { known_at: t, by, revision: self.revision };
        for &SeenBuilding { area, fieryness, temperature, brokenness } in &obs.buildings {
            if !self.is_building.get(area.index()).copied().unwrap_or(false) {
                self.rejected += 1;
                continue;
            }
            let slot = &mut self.buildings[area.index()];
            if slot.as_ref().is_none_or(|k| t > k.known_at) {
                *slot = Some(stamp.of(BuildingKnown { fieryness, temperature, brokenness }));
            }
        }
        for r in &obs.roads {
            if self.is_building.get(r.area.index()).copied().unwrap_or(true) {
                self.rejected += 1;
                continue;
            }
            let slot = &mut self.roads[r.area.index()];
            if slot.as_ref().is_none_or(|k| t > k.known_at) {
                *slot = Some(stamp.of(RoadKnown { blockades: r.blockades.clone() }));
            }
        }
        for &SeenHuman { id, kind, area, carried_by, hp, damage, buriedness } in &obs.humans {
            if area.index() >= self.is_building.len() {
                self.rejected += 1;
                continue;
            }
            let value = HumanKnown { kind, area, carried_by, hp, damage, buriedness, exact: false };
            store_human(&mut self.humans, id, stamp.of(value));
        }
        if let Some(own) = &obs.own {
            if own.area.index() < self.is_building.len() {
                let value = HumanKnown {
                    kind: own.kind,
                    area: own.area,
                    carried_by: None,
                    hp: own.hp,
                    damage: own.damage,
                    buriedness: own.buriedness,
                    exact: true,
                };
                store_human(&mut self.humans, own.id, stamp.of(value));
                let slot = self.agents.entry(own.id).or_insert_with(|| stamp.of(*own));
                if t > slot.known_at {
                    *slot = stamp.of(*own);
                }
            } else {
                self.rejected += 1;
            }
        }
        if let Some(v) = self.visited.get_mut(obs.from.index()) {
            if !*v {
                *v = true;
                self.visits.push((self.revision, obs.from));
            }
        }
        if obs.from.index() < self.is_building.len() {
            for c in &obs.calls {
                let slot = self.calls.entry(c.civilian).or_insert_with(|| stamp.of(obs.from));
                if t > slot.known_at {
                    *slot = stamp.of(obs.from);
                }
            }
        } else if !obs.calls.is_empty() {
            self.rejected += 1;
        }
    }

    /// Merges the reports among `delivered` that were sent to `to`; gives how many.
    pub fn receive(&mut self, to: u32, delivered: &[radio::Delivered]) -> usize {
        let mut n = 0;
        for d in delivered.iter().filter(|d| d.to == to) {
            if let Message::Report(obs) = &d.message {
                self.merge(d.from, obs);
                n += 1;
            }
        }
        n
    }

    /// The latest step of anything merged (0 before anything).
    pub fn time(&self) -> u32 {
        self.time
    }

    /// Goes up by one with every merge; each entry keeps the revision that stored it.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Observations merged.
    pub fn merged(&self) -> u64 {
        self.merged
    }

    /// Entries ignored because their area is not in the map or of the wrong kind.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    pub fn building(&self, area: AreaIdx) -> Option<&Known<BuildingKnown>> {
        self.buildings.get(area.index())?.as_ref()
    }

    pub fn road(&self, area: AreaIdx) -> Option<&Known<RoadKnown>> {
        self.roads.get(area.index())?.as_ref()
    }

    /// Whether a report came from `area`: an agent stood there, or the centre is there.
    pub fn visited(&self, area: AreaIdx) -> bool {
        self.visited.get(area.index()).copied().unwrap_or(false)
    }

    /// Areas first reported from after revision `revision`.
    pub fn visits_since(&self, revision: u64) -> impl Iterator<Item = AreaIdx> + '_ {
        let first = self.visits.partition_point(|&(r, _)| r <= revision);
        self.visits[first..].iter().map(|&(_, a)| a)
    }

    /// Whether `area` was searched: a report came from it or from an area next to it, so that
    /// whoever made it could see inside (perception shows the humans of one's own area and of
    /// its neighbours, `rescue_world::sim::perception`). An area seen only from afar is known
    /// but not searched.
    pub fn searched(&self, city: &City, area: AreaIdx) -> bool {
        self.visited(area) || city.map.neighbours(area).iter().any(|&b| self.visited(b))
    }

    /// A human by entity id (agents too, from others' sight or their own reports).
    pub fn human(&self, id: u32) -> Option<&Known<HumanKnown>> {
        self.humans.get(&id)
    }

    /// An agent's last own report, by entity id.
    pub fn agent(&self, id: u32) -> Option<&Known<OwnState>> {
        self.agents.get(&id)
    }

    /// Known buildings, by area.
    pub fn buildings(&self) -> impl Iterator<Item = (AreaIdx, &Known<BuildingKnown>)> {
        known(&self.buildings)
    }

    /// Known roads, by area.
    pub fn roads(&self) -> impl Iterator<Item = (AreaIdx, &Known<RoadKnown>)> {
        known(&self.roads)
    }

    /// Known humans, by entity id.
    pub fn humans(&self) -> impl Iterator<Item = (u32, &Known<HumanKnown>)> {
        self.humans.iter().map(|(&id, k)| (id, k))
    }

    /// Agents' own reports, by entity id.
    pub fn agents(&self) -> impl Iterator<Item = (u32, &Known<OwnState>)> {
        self.agents.iter().map(|(&id, k)| (id, k))
    }

    /// Civilians heard calling for help, by entity id, with where the listener stood.
    pub fn calls(&self) -> impl Iterator<Item = (u32, &Known<AreaIdx>)> {
        self.calls.iter().map(|(&id, k)| (id, k))
    }

    /// Buildings last known on fire (fieryness 1 to 3).
    pub fn fires(&self) -> Vec<AreaIdx> {
        self.buildings().filter(|(_, k)| fieryness::on_fire(k.value.fieryness)).map(|(a, _)| a).collect()
    }

    /// Humans last known alive and buried, by entity id.
    pub fn buried(&self) -> Vec<u32> {
        self.humans().filter(|(_, k)| k.value.alive() && k.value.buriedness > 0).map(|(id, _)| id).collect()
    }

    /// Civilians last known alive, not in a refuge and not aboard an ambulance, that need help:
    /// buried, hurt or inside a building (where fire and collapse can reach them).
    pub fn civilians_in_need(&self, city: &City) -> Vec<u32> {
        self.humans()
            .filter(|(_, k)| {
                let h = &k.value;
                h.kind == HumanKind::Civilian
                    && h.alive()
                    && h.carried_by.is_none()
                    && !city.is_refuge(h.area)
                    && (h.buriedness > 0 || h.damage > 0 || city.slot(h.area).is_some())
            })
            .map(|(id, _)| id)
            .collect()
    }

    /// Roads last known with debris.
    pub fn roads_with_debris(&self) -> Vec<AreaIdx> {
        self.roads().filter(|(_, k)| k.value.debris() > 0).map(|(a, _)| a).collect()
    }

    /// Roads last known impassable: debris over the simulator's share of the road's area
    /// (the rule of [`World::blocked_areas`]).
    pub fn blocked_roads(&self, city: &City) -> Vec<AreaIdx> {
        self.roads().filter(|(a, k)| city.impassable(*a, k.value.debris())).map(|(a, _)| a).collect()
    }

    /// Buildings never seen.
    pub fn unknown_buildings(&self) -> Vec<AreaIdx> {
        self.unknown(true)
    }

    /// Roads never seen.
    pub fn unknown_roads(&self) -> Vec<AreaIdx> {
        self.unknown(false)
    }

    fn unknown(&self, buildings: bool) -> Vec<AreaIdx> {
        (0..self.is_building.len())
            .filter(|&i| {
                self.is_building[i] == buildings
                    && if buildings { self.buildings[i].is_none() } else { self.roads[i].is_none() }
            })
            .map(|i| AreaIdx(i as u32))
            .collect()
    }

    /// Areas (buildings and roads) never seen or last seen before step `before`.
    pub fn stale_areas(&self, before: u32) -> Vec<AreaIdx> {
        (0..self.is_building.len())
            .filter(|&i| {
                let at = if self.is_building[i] {
                    self.buildings[i].as_ref().map(|k| k.known_at)
                } else {
                    self.roads[i].as_ref().map(|k| k.known_at)
                };
                at.is_none_or(|t| t < before)
            })
            .map(|i| AreaIdx(i as u32))
            .collect()
    }

    /// Every entity known, in a fixed order: buildings, roads, humans, agents, calls.
    pub fn entities(&self) -> impl Iterator<Item = Entity<'_>> {
        self.buildings()
            .map(|(a, k)| Entity::Building(a, k))
            .chain(self.roads().map(|(a, k)| Entity::Road(a, k)))
            .chain(self.humans().map(|(id, k)| Entity::Human(id, k)))
            .chain(self.agents().map(|(id, k)| Entity::Agent(id, k)))
            .chain(self.calls().map(|(id, k)| Entity::Call(id, k)))
    }

    /// The entities stored after revision `revision` (what to copy into a mirror that was
    /// up to date at that revision).
    pub fn changed_since(&self, revision: u64) -> impl Iterator<Item = Entity<'_>> {
        self.entities().filter(move |e| {
            let r = match e {
                Entity::Building(_, k) => k.revision,
                Entity::Road(_, k) => k.revision,
                Entity::Human(_, k) => k.revision,
                Entity::Agent(_, k) => k.revision,
                Entity::Call(_, k) => k.revision,
            };
            r > revision
        })
    }
}

/// When, by whom and at which revision a merge stores its values.
#[derive(Clone, Copy)]
struct Stamp {
    known_at: u32,
    by: u32,
    revision: u64,
}

impl Stamp {
    fn of<T>(self, value: T) -> Known<T> {
        Known { value, known_at: self.known_at, by: self.by, revision: self.revision }
    }
}

fn known<T>(slots: &[Option<Known<T>>]) -> impl Iterator<Item = (AreaIdx, &Known<T>)> {
    slots.iter().enumerate().filter_map(|(i, k)| k.as_ref().map(|k| (AreaIdx(i as u32), k)))
}

/// Newer wins; at the same step an exact value beats a rounded one.
fn store_human(humans: &mut BTreeMap<u32, Known<HumanKnown>>, id: u32, new: Known<HumanKnown>) {
    match humans.get_mut(&id) {
        None => {
            humans.insert(id, new);
        }
        Some(old) => {
            if new.known_at > old.known_at || (new.known_at == old.known_at && new.value.exact && !old.value.exact) {
                *old = new;
            }
        }
    }
}
