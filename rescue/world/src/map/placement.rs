//! Building floors and materials from the config, as the kernel sets them when it creates the
//! buildings (`GMLWorldModelCreator.readMapData`): file values are capped at
//! `gis.map.max-floor` / `gis.map.max-building-code`, then, when the config's random placement
//! is on, drawn per building from the configured weights. Loading keeps the file's values; this
//! is a separate, explicit step so that a caller chooses when (and with which seed) the map
//! changes. Draws use [`SplitMix64`], one floor draw then one code draw per building in map
//! order, so a seed always gives the same city here — but not the same city as a Java RCRS run.

use super::model::Map;
use crate::settings::Gis;
use splitmix::SplitMix64;

impl Map {
    /// Applies the config's floor and building-code placement with the given seed (usually
    /// `settings.random_seed`). Idempotent for a given seed and file values.
    pub fn apply_placement(&mut self, gis: &Gis, seed: u64) {
        let mut rng = SplitMix64::new(seed);
        for area in &mut self.areas {
            let Some(building) = area.building_mut() else { continue };
            building.floors = building.floors.min(gis.max_floor);
            building.code = building.code.min(gis.max_building_code);
            if let Some(rates) = &gis.floor_rates {
                if let Some(i) = rng.weighted(rates) {
                    building.floors = i as u32 + 1;
                }
            }
            if let Some(rates) = &gis.code_rates {
                if let Some(i) = rng.weighted(rates) {
                    building.code = i as u32;
                }
            }
        }
    }
}
