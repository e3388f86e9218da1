//! The score of a step, after the classic RoboCup Rescue formula: (P + S/S₀) × √(B/B₀), with P
//! the civilians alive, S their HP and S₀ their HP at the start, B the buildings' floor area
//! weighted by their fieryness (`score.cfg`: unburnt 1, heating 0.66, burning 0.33, inferno 0,
//! water damage 0.9, put out 0.75/0.5/0.25, burnt out 0) and B₀ the whole floor area. RCRS's
//! RSL21 score function weighs the same three things; this is the published form.

use super::city::City;
use super::world::{HumanKind, World, FULL_HP};

/// A step's score and what it is made of.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Score {
    pub civilians_alive: u32,
    /// S / S₀.
    pub health: f64,
    /// B / B₀.
    pub buildings: f64,
    pub total: f64,
}

pub fn score(city: &City, world: &World) -> Score {
    let civilians = world.humans.iter().filter(|h| h.kind == HumanKind::Civilian);
    let (mut alive, mut hp, mut count) = (0u32, 0u64, 0u64);
    for h in civilians {
        count += 1;
        hp += u64::from(h.hp);
        alive += u32::from(h.alive());
    }
    let health = if count == 0 { 1.0 } else { hp as f64 / (count * u64::from(FULL_HP)) as f64 };
    let (mut weighted, mut whole) = (0.0, 0.0);
    for (c, b) in city.buildings.iter().zip(&world.buildings) {
        whole += c.total_area;
        weighted += c.total_area * city.params.fieryness_weight[b.fieryness as usize];
    }
    let buildings = if whole > 0.0 { weighted / whole } else { 1.0 };
    Score { civilians_alive: alive, health, buildings, total: (f64::from(alive) + health) * buildings.sqrt() }
}
