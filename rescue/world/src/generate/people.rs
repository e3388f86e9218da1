//! The scenario of a generated city: which buildings are refuges, centres and gas stations,
//! which roads are hydrants, what burns at the start, and where the humans stand.
//!
//! Special buildings and fires are distinct buildings drawn at random (fires only in plain
//! buildings); hydrants are distinct road pieces and intersections (entrance pieces only if
//! more hydrants are asked for than there are such roads). A refuge has one bed per 10 m² of
//! its ground floor, 10 to 500. Civilians stand 85% in buildings that are not refuges or
//! centres (several may share one) and the rest on roads. An agent starts inside a plain
//! building or gas station with the chance `Spec::agents_inside` (real scenarios place some agents in
//! buildings, where a collapse can bury them), else in a centre of its own service one time in
//! four when there is one, else on a road.

use super::layout::stream;
use super::place::RoadKind;
use super::spec::Spec;
use crate::map::{AreaIdx, BuildingKind, Map, Scenario};
use splitmix::SplitMix64;

/// Moves `n` elements drawn at random without repeats to the front of `pool` and returns them.
fn pick<'a>(rng: &mut SplitMix64, pool: &'a mut [u32], n: usize) -> &'a [u32] {
    let n = n.min(pool.len());
    for k in 0..n {
        let j = k + rng.below((pool.len() - k) as u64) as usize;
        pool.swap(k, j);
    }
    &pool[..n]
}

/// One element at random (`pool` non-empty).
fn any(rng: &mut SplitMix64, pool: &[u32]) -> AreaIdx {
    AreaIdx(pool[rng.below(pool.len() as u64) as usize])
}

/// Sets building kinds and hydrants on `map` and returns the rest of the scenario. Buildings
/// are the map's first `spec.buildings` areas, then come the roads, of the given kinds. The
/// counts have been checked against the map.
pub(crate) fn populate(spec: &Spec, map: &mut Map, roads: &[RoadKind]) -> Scenario {
    let mut rng = stream(spec.seed, &[4]);
    let b = spec.buildings;
    let mut pool: Vec<u32> = (0..b as u32).collect();
    let kinds = [
        (spec.refuges, BuildingKind::Refuge { bed_capacity: 0, refill_capacity: spec.refill_capacity }),
        (spec.fire_stations, BuildingKind::FireStation),
        (spec.police_offices, BuildingKind::PoliceOffice),
        (spec.ambulance_centres, BuildingKind::AmbulanceCentre),
        (spec.gas_stations, BuildingKind::GasStation),
    ];
    let special: usize = kinds.iter().map(|(n, _)| n).sum();
    let chosen = pick(&mut rng, &mut pool, special + spec.fires).to_vec();
    let mut at = 0;
    for (n, kind) in kinds {
        for &i in &chosen[at..at + n] {
            let idx = AreaIdx(i);
            let ground = map.area(idx).ground_area;
            let Some(building) = map.building_mut(idx) else { continue };
            building.kind = match kind {
                BuildingKind::Refuge { refill_capacity, .. } => {
                    BuildingKind::Refuge { bed_capacity: (ground / 10).clamp(10, 500), refill_capacity }
                }
                other => other,
            };
            if kind == BuildingKind::GasStation {
                // As the scenario reader (and RCRS) does for gas stations.
                building.importance = 5;
            }
        }
        at += n;
    }
    let mut scenario =
        Scenario { fires: chosen[special..].iter().map(|&i| AreaIdx(i)).collect(), ..Scenario::default() };

    let road = |j: usize| (b + j) as u32;
    let mut streets: Vec<u32> = (0..roads.len()).filter(|&j| roads[j] != RoadKind::Entrance).map(road).collect();
    let mut entrances: Vec<u32> = (0..roads.len()).filter(|&j| roads[j] == RoadKind::Entrance).map(road).collect();
    let mut hydrants = pick(&mut rng, &mut streets, spec.hydrants).to_vec();
    hydrants.extend_from_slice(pick(&mut rng, &mut entrances, spec.hydrants - hydrants.len()));
    for &h in &hydrants {
        map.set_hydrant(AreaIdx(h), true);
    }

    let of_kind = |map: &Map, want: fn(BuildingKind) -> bool| -> Vec<u32> {
        map.buildings().filter(|(_, _, b)| want(b.kind)).map(|(i, _, _)| i.0).collect()
    };
    let hosts = of_kind(map, |k| matches!(k, BuildingKind::Plain | BuildingKind::GasStation));
    let inside = if hosts.is_empty() { 0 } else { (spec.civilians * 85 + 50) / 100 };
    for i in 0..spec.civilians {
        let pool = if i < inside { &hosts } else { &streets };
        scenario.civilians.push(any(&mut rng, pool));
    }
    let [fire, police, ambulance] = spec.agent_split();
    let services = [
        (fire, of_kind(map, |k| k == BuildingKind::FireStation)),
        (police, of_kind(map, |k| k == BuildingKind::PoliceOffice)),
        (ambulance, of_kind(map, |k| k == BuildingKind::AmbulanceCentre)),
    ];
    let mut placed = [Vec::new(), Vec::new(), Vec::new()];
    for ((count, centres), agents) in services.iter().zip(&mut placed) {
        for _ in 0..*count {
            // No draw without agents inside: such a city is the one it was before the share.
            let inside = spec.agents_inside > 0 && !hosts.is_empty() && rng.below(100) < u64::from(spec.agents_inside);
            let pool = if inside {
                &hosts
            } else if !centres.is_empty() && rng.below(4) == 0 {
                centres
            } else {
                &streets
            };
            agents.push(any(&mut rng, pool));
        }
    }
    let [fire_brigades, police_forces, ambulance_teams] = placed;
    scenario.fire_brigades = fire_brigades;
    scenario.police_forces = police_forces;
    scenario.ambulance_teams = ambulance_teams;

    // As the reader keeps them: by time, the last one of a time winning.
    let mut shocks = spec.aftershocks.clone();
    shocks.sort_by_key(|a| a.time);
    shocks.reverse();
    shocks.dedup_by_key(|a| a.time);
    shocks.reverse();
    scenario.aftershocks = shocks;
    scenario
}
