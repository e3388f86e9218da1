//! The changing state of a simulation: each building's fire and damage, the blockades on the
//! roads, the humans, the time and the random generator. A `World` is a plain value: cloning
//! it is a snapshot, and [`World::digest`] fingerprints it for determinism checks.

use super::city::{BuildingSlot, City};
use crate::map::{AreaIdx, Point};
use splitmix::SplitMix64;

/// RCRS's full health.
pub const FULL_HP: u32 = 10_000;

/// One building's fire and damage.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildingState {
    /// °C.
    pub temperature: f64,
    /// Energy left to burn.
    pub fuel: f64,
    /// Whether it is on fire (hot enough, with fuel left).
    pub burning: bool,
    /// Water it received, in all.
    pub water: f64,
    /// 0..=100, from collapses.
    pub brokenness: u8,
    /// 0..=8 as RCRS counts it (see [`fieryness`]).
    pub fieryness: u8,
}

/// The fieryness levels of RCRS (`StandardEntityConstants.Fieryness`).
pub mod fieryness {
    pub const UNBURNT: u8 = 0;
    pub const HEATING: u8 = 1;
    pub const BURNING: u8 = 2;
    pub const INFERNO: u8 = 3;
    pub const WATER_DAMAGE: u8 = 4;
    pub const MINOR_DAMAGE: u8 = 5;
    pub const MODERATE_DAMAGE: u8 = 6;
    pub const SEVERE_DAMAGE: u8 = 7;
    pub const BURNT_OUT: u8 = 8;

    /// Levels 1 to 3: on fire.
    pub fn on_fire(level: u8) -> bool {
        (HEATING..=INFERNO).contains(&level)
    }
}

/// Debris on a road.
#[derive(Debug, Clone, PartialEq)]
pub struct Blockade {
    /// Entity id.
    pub id: u32,
    pub road: AreaIdx,
    /// m² left to clear; 0 when cleared.
    pub repair_cost: u32,
    /// Where it lies, mm.
    pub position: Point,
}

/// The kinds of humans.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HumanKind {
    Civilian,
    FireBrigade,
    PoliceForce,
    AmbulanceTeam,
}

impl HumanKind {
    pub fn is_agent(self) -> bool {
        self != HumanKind::Civilian
    }

    pub fn name(self) -> &'static str {
        match self {
            HumanKind::Civilian => "civilian",
            HumanKind::FireBrigade => "fire brigade",
            HumanKind::PoliceForce => "police force",
            HumanKind::AmbulanceTeam => "ambulance team",
        }
    }
}

/// The three causes of injury, as `misc.cfg` names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cause {
    Collapse = 0,
    Bury = 1,
    Fire = 2,
}

/// A civilian or an agent.
#[derive(Debug, Clone, PartialEq)]
pub struct Human {
    /// Entity id.
    pub id: u32,
    pub kind: HumanKind,
    /// The area it is in (an ambulance's area while carried).
    pub area: AreaIdx,
    /// The ambulance carrying it (an index into [`World::humans`]).
    pub carried_by: Option<u32>,
    /// The human this ambulance carries.
    pub carrying: Option<u32>,
    pub hp: u32,
    /// HP lost per step: the sum of [`Human::injuries`], rounded.
    pub damage: u32,
    /// The damage of each [`Cause`], growing as `misc.cfg`'s k and l say.
    pub injuries: [f64; 3],
    pub buriedness: u32,
    pub stamina: u32,
    /// Fire brigades' water.
    pub water: u32,
    /// mm walked in all.
    pub travel: u64,
    /// Holds a bed in the refuge it is in.
    pub in_bed: bool,
}

impl Human {
    pub fn alive(&self) -> bool {
        self.hp > 0
    }

    /// Able to act this step: alive and not buried.
    pub fn can_act(&self) -> bool {
        self.alive() && self.buriedness == 0
    }
}

/// The changing state of a simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// Steps done.
    pub time: u32,
    /// In the order of [`City::buildings`].
    pub buildings: Vec<BuildingState>,
    /// In order of their road, then of their id (creation); cleared ones stay with a repair
    /// cost of 0, so ids stay put.
    pub blockades: Vec<Blockade>,
    /// Civilians first, then fire brigades, police forces and ambulance teams, each in
    /// scenario order.
    pub humans: Vec<Human>,
    pub rng: SplitMix64,
    /// The next fresh entity id.
    pub next_id: u32,
}

impl World {
    /// The world at time 0, before the earthquake: nothing burns or is broken, every human is
    /// healthy where the scenario puts it. Humans get entity ids above every area id, in
    /// order (RCRS may draw them at random; fixed ids keep runs comparable).
    pub fn new(city: &City, seed: u64) -> World {
        let buildings = city
            .buildings
            .iter()
            .map(|b| BuildingState {
                temperature: city.params.ambient,
                fuel: b.fuel,
                burning: false,
                water: 0.0,
                brokenness: 0,
                fieryness: fieryness::UNBURNT,
            })
            .collect();
        let mut next_id = city.map.max_area_id().unwrap_or(0) + 1;
        let s = &city.scenario;
        let mut humans = Vec::new();
        for (kind, areas) in [
            (HumanKind::Civilian, &s.civilians),
            (HumanKind::FireBrigade, &s.fire_brigades),
            (HumanKind::PoliceForce, &s.police_forces),
            (HumanKind::AmbulanceTeam, &s.ambulance_teams),
        ] {
            for &area in areas {
                humans.push(Human {
                    id: next_id,
                    kind,
                    area,
                    carried_by: None,
                    carrying: None,
                    hp: FULL_HP,
                    damage: 0,
                    injuries: [0.0; 3],
                    buriedness: 0,
                    stamina: FULL_HP,
                    water: if kind == HumanKind::FireBrigade { city.settings.fire.tank_maximum } else { 0 },
                    travel: 0,
                    in_bed: false,
                });
                next_id += 1;
            }
        }
        World { time: 0, buildings, blockades: Vec::new(), humans, rng: SplitMix64::new(seed), next_id }
    }

    pub fn building(&self, slot: BuildingSlot) -> &BuildingState {
        &self.buildings[slot as usize]
    }

    /// The index in [`World::humans`] of the human with this entity id. Humans get
    /// consecutive ids, so this is a subtraction, checked.
    pub fn human_index(&self, id: u32) -> Option<usize> {
        let first = self.humans.first()?.id;
        let i = id.checked_sub(first)? as usize;
        match self.humans.get(i) {
            Some(h) if h.id == id => Some(i),
            _ => self.humans.iter().position(|h| h.id == id),
        }
    }

    /// The blockades of a road (cleared ones too). Blockades are kept in order of their road
    /// (see [`World::blockades`]), so this is a binary search.
    pub fn blockades_on(&self, road: AreaIdx) -> std::ops::Range<usize> {
        let start = self.blockades.partition_point(|b| b.road < road);
        start..start + self.blockades[start..].partition_point(|b| b.road == road)
    }

    /// m² of debris left on a road.
    pub fn debris(&self, road: AreaIdx) -> u32 {
        self.blockades[self.blockades_on(road)].iter().map(|b| b.repair_cost).sum()
    }

    /// The roads with debris left, each once, in road order.
    pub fn roads_with_debris(&self) -> Vec<AreaIdx> {
        let mut seen = std::collections::HashSet::new();
        self.blockades.iter().filter(|b| b.repair_cost > 0 && seen.insert(b.road)).map(|b| b.road).collect()
    }

    /// A flag per area: a road that cannot be walked through, its debris covering
    /// `Params::impassable_share` of it or more (it can still be entered).
    pub fn blocked_areas(&self, city: &City) -> Vec<bool> {
        let mut debris = vec![0u64; city.map.areas().len()];
        for b in &self.blockades {
            debris[b.road.index()] += u64::from(b.repair_cost);
        }
        city.map.area_indices().zip(debris).map(|(a, d)| city.impassable(a, d)).collect()
    }

    /// A fingerprint of the whole state (FNV-1a over every field), equal for equal worlds.
    pub fn digest(&self) -> u64 {
        let mut h = Fnv::default();
        h.u64(u64::from(self.time));
        for b in &self.buildings {
            h.f64(b.temperature);
            h.f64(b.fuel);
            h.u64(u64::from(b.burning));
            h.f64(b.water);
            h.u64(u64::from(b.brokenness) << 8 | u64::from(b.fieryness));
        }
        for b in &self.blockades {
            h.u64(u64::from(b.id) << 32 | u64::from(b.road.0));
            h.u64(u64::from(b.repair_cost));
        }
        for p in &self.humans {
            h.u64(u64::from(p.id) << 32 | u64::from(p.area.0));
            h.u64(p.carried_by.map_or(u64::MAX, u64::from));
            h.u64(p.carrying.map_or(u64::MAX, u64::from));
            h.u64(u64::from(p.hp) << 32 | u64::from(p.damage));
            for x in p.injuries {
                h.f64(x);
            }
            h.u64(u64::from(p.buriedness) << 32 | u64::from(p.water));
            h.u64(p.travel);
            h.u64(u64::from(p.in_bed));
        }
        h.u64(self.rng.clone().next_u64());
        h.0
    }

    /// The invariants every step keeps; the first broken one, described.
    pub fn check(&self, city: &City) -> Result<(), BrokenInvariant> {
        let max_water = city.settings.fire.tank_maximum;
        for (i, p) in self.humans.iter().enumerate() {
            if p.hp > FULL_HP {
                return Err(BrokenInvariant(format!("human {} has {} HP", p.id, p.hp)));
            }
            if p.water > max_water {
                return Err(BrokenInvariant(format!(
                    "fire brigade {} holds {} water, above the tank's {max_water}",
                    p.id, p.water
                )));
            }
            if p.area.index() >= city.map.areas().len() {
                return Err(BrokenInvariant(format!("human {} is in no area", p.id)));
            }
            if let Some(a) = p.carried_by {
                let Some(carrier) = self.humans.get(a as usize) else {
                    return Err(BrokenInvariant(format!("human {} is carried by nobody", p.id)));
                };
                if carrier.carrying != Some(i as u32) {
                    return Err(BrokenInvariant(format!(
                        "human {} is carried by {}, which carries someone else",
                        p.id, carrier.id
                    )));
                }
                if carrier.area != p.area {
                    return Err(BrokenInvariant(format!("human {} is in two places: its own and its carrier's", p.id)));
                }
            }
            if let Some(c) = p.carrying {
                if self.humans.get(c as usize).and_then(|c| c.carried_by) != Some(i as u32) {
                    return Err(BrokenInvariant(format!("ambulance {} carries a human that it does not hold", p.id)));
                }
            }
            if !p.alive() && p.damage != 0 {
                return Err(BrokenInvariant(format!("dead human {} still takes damage", p.id)));
            }
        }
        if !self.blockades.windows(2).all(|w| (w[0].road, w[0].id) < (w[1].road, w[1].id)) {
            return Err(BrokenInvariant("blockades are out of the order of their roads".into()));
        }
        for (slot, b) in self.buildings.iter().enumerate() {
            if b.fuel < 0.0 || b.fuel > city.buildings[slot].fuel + 1e-6 || !b.temperature.is_finite() {
                return Err(BrokenInvariant(format!(
                    "building {} has fuel {} and temperature {}",
                    slot, b.fuel, b.temperature
                )));
            }
            if b.fieryness > fieryness::BURNT_OUT || b.brokenness > 100 {
                return Err(BrokenInvariant(format!(
                    "building {slot} has fieryness {} and brokenness {}",
                    b.fieryness, b.brokenness
                )));
            }
        }
        Ok(())
    }
}

/// FNV-1a, 64 bits: a fast, stable hash for fingerprints (not for tables facing input).
#[derive(Debug)]
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn u64(&mut self, x: u64) {
        for byte in x.to_le_bytes() {
            self.0 ^= u64::from(byte);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
}

/// An invariant of the world that a step broke, described.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct BrokenInvariant(pub String);
