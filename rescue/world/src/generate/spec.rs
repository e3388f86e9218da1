//! What to generate: the counts of a city, its special buildings and people, and the
//! published presets.

use crate::map::Aftershock;
use crate::settings::Settings;

/// The largest counts accepted (memory, not the method, is the limit).
pub const MAX_BUILDINGS: usize = 1_000_000;
pub const MAX_ROADS: usize = 4_000_000;
pub const MAX_HUMANS: usize = 10_000_000;

/// Agent shares of fire brigades, police forces and ambulance teams, in percent (about the
/// proportions of RCRS competition scenarios).
pub const AGENT_SHARES: [u32; 3] = [40, 30, 30];

/// The chance, in percent, that a generated agent starts inside a plain building or gas
/// station by default.
pub const AGENTS_INSIDE: u32 = 15;

/// The presets' names.
pub const PRESETS: [&str; 2] = ["kobe", "montreal"];

/// What to generate. Buildings include the refuges, centres and gas stations.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    pub buildings: usize,
    pub roads: usize,
    pub civilians: usize,
    /// Split into fire brigades, police forces and ambulance teams by [`AGENT_SHARES`].
    pub agents: usize,
    /// The chance, in percent, that an agent starts inside a plain building or gas station.
    pub agents_inside: u32,
    pub seed: u64,
    pub refuges: usize,
    pub fire_stations: usize,
    pub police_offices: usize,
    pub ambulance_centres: usize,
    pub gas_stations: usize,
    pub hydrants: usize,
    /// Buildings burning at time 0.
    pub fires: usize,
    pub aftershocks: Vec<Aftershock>,
    /// Floors go from 1 to this (taller near the middle of the city).
    pub max_floor: u32,
    /// Refuges' `refillCapacity` (their beds follow their size).
    pub refill_capacity: u32,
}

impl Spec {
    /// The counts, with the special buildings scaled to them: one refuge per 120 buildings (at
    /// least one from 10 buildings), one centre of each service from 40 buildings, one gas
    /// station per 150 buildings, one hydrant per 40 roads, no fires, floors up to 3 (5 from
    /// 10,000 buildings), [`AGENTS_INSIDE`] percent of agents inside buildings.
    pub fn new(buildings: usize, roads: usize, civilians: usize, agents: usize, seed: u64) -> Spec {
        let centres = usize::from(buildings >= 40);
        Spec {
            buildings,
            roads,
            civilians,
            agents,
            agents_inside: AGENTS_INSIDE,
            seed,
            refuges: if buildings >= 10 { (buildings / 120).max(1) } else { 0 },
            fire_stations: centres,
            police_offices: centres,
            ambulance_centres: centres,
            gas_stations: buildings / 150,
            hydrants: roads / 40,
            fires: 0,
            aftershocks: Vec::new(),
            max_floor: if buildings >= 10_000 { 5 } else { 3 },
            refill_capacity: 1000,
        }
    }

    /// A published scenario size with special buildings chosen here (the RCRS files' own
    /// choices are not reproduced): `kobe` 757 buildings, 1602 roads, 200 civilians, 90 agents,
    /// 7 refuges, one centre of each service, 5 gas stations, 40 hydrants, 5 fires; `montreal`
    /// 927 buildings, 3059 roads, 100 civilians, 36 agents, 6 refuges, one centre of each,
    /// 6 gas stations, 60 hydrants, 4 fires. Seed 1.
    pub fn preset(name: &str) -> Option<Spec> {
        let (b, r, c, a, refuges, gas, hydrants, fires) = match name {
            "kobe" => (757, 1602, 200, 90, 7, 5, 40, 5),
            "montreal" => (927, 3059, 100, 36, 6, 6, 60, 4),
            _ => return None,
        };
        Some(Spec {
            refuges,
            fire_stations: 1,
            police_offices: 1,
            ambulance_centres: 1,
            gas_stations: gas,
            hydrants,
            fires,
            ..Spec::new(b, r, c, a, 1)
        })
    }

    /// Fire brigades, police forces and ambulance teams: [`AGENT_SHARES`] of the agents,
    /// rounded by largest remainder (ties to the earlier service), so they add up.
    pub fn agent_split(&self) -> [usize; 3] {
        let total: u64 = AGENT_SHARES.iter().map(|&s| u64::from(s)).sum();
        let a = self.agents as u64;
        let mut split = AGENT_SHARES.map(|s| (a * u64::from(s) / total) as usize);
        let mut left = self.agents - split.iter().sum::<usize>();
        let mut order = [0, 1, 2];
        order.sort_by_key(|&i| std::cmp::Reverse(a * u64::from(AGENT_SHARES[i]) % total));
        for i in order {
            if left > 0 {
                split[i] += 1;
                left -= 1;
            }
        }
        split
    }

    /// Refuges, centres and gas stations together.
    pub fn special_buildings(&self) -> usize {
        self.refuges + self.fire_stations + self.police_offices + self.ambulance_centres + self.gas_stations
    }

    /// The settings to write with the city: the defaults, with `random.seed` the city's seed and
    /// the floor cap the city's.
    pub fn settings(&self) -> Settings {
        let defaults = Settings::default();
        let gis = crate::settings::Gis { max_floor: self.max_floor, ..defaults.gis.clone() };
        Settings { random_seed: Some(self.seed), gis, ..defaults }
    }
}
