//! The simulator as text and JSON: one line per step for `rescue sim`, and the whole world at a
//! step for `rescue replay`. Entities are named by their entity ids (the GML ids of areas),
//! as RCRS tools name them.

use super::city::City;
use super::stats::{stats, Stats};
use super::world::{fieryness, World};
use std::fmt::Write;

/// The names of the fieryness levels 0..=8.
pub const FIERYNESS: [&str; 9] = [
    "unburnt",
    "heating",
    "burning",
    "inferno",
    "water damage",
    "minor damage",
    "moderate damage",
    "severe damage",
    "burnt out",
];

/// The column heads of [`step_line`].
pub fn step_header() -> String {
    format!(
        "{:>5} {:>6} {:>7} {:>8} {:>11} {:>9} {:>9}",
        "step", "fires", "buried", "blocked", "civilians", "refuges", "score"
    )
}

/// One step: fires, buried humans, impassable roads, civilians alive (of all), civilians in
/// refuges, and the score.
pub fn step_line(s: &Stats, civilians: usize) -> String {
    format!(
        "{:>5} {:>6} {:>7} {:>8} {:>11} {:>9} {:>9.3}",
        s.time,
        s.fires,
        s.buried,
        s.blocked_roads,
        format!("{}/{civilians}", s.civilians_alive),
        s.civilians_in_refuges,
        s.score
    )
}

/// The world at its time: the step's numbers, then every building that burns or burnt or is
/// broken, every blockade left, and every human.
pub fn world_text(city: &City, world: &World) -> String {
    let s = stats(city, world);
    let mut o = String::new();
    let civilians = world.humans.iter().filter(|h| !h.kind.is_agent()).count();
    let _ = writeln!(o, "time {}: {}", world.time, summary(&s, civilians));
    let _ = writeln!(o, "\nbuildings (burning, burnt or broken):");
    for (c, b) in city.buildings.iter().zip(&world.buildings) {
        if b.fieryness == fieryness::UNBURNT && b.brokenness == 0 {
            continue;
        }
        let _ = writeln!(
            o,
            "  {:>6}  {:<15}  {:>5.0} °C  brokenness {:>3}  fuel {:>3.0}%",
            city.map.area(c.area).id,
            FIERYNESS[b.fieryness as usize],
            b.temperature,
            b.brokenness,
            100.0 * b.fuel / c.fuel.max(f64::MIN_POSITIVE)
        );
    }
    let _ = writeln!(o, "\nblockades (debris left):");
    for b in world.blockades.iter().filter(|b| b.repair_cost > 0) {
        let _ = writeln!(o, "  {:>6}  on road {:>6}  {:>4} m²", b.id, city.map.area(b.road).id, b.repair_cost);
    }
    let _ = writeln!(o, "\nhumans:");
    for h in &world.humans {
        let mut state = format!(
            "  {:>6}  {:<14}  in {:>6}  hp {:>5}  damage {:>4}  buried {:>3}",
            h.id,
            h.kind.name(),
            city.map.area(h.area).id,
            h.hp,
            h.damage,
            h.buriedness
        );
        if h.kind == super::HumanKind::FireBrigade {
            let _ = write!(state, "  water {:>5}", h.water);
        }
        if let Some(by) = h.carried_by {
            let _ = write!(state, "  aboard {}", world.humans[by as usize].id);
        }
        if h.in_bed {
            state.push_str("  in a bed");
        }
        if !h.alive() {
            state.push_str("  dead");
        }
        let _ = writeln!(o, "{}", state.trim_end());
    }
    o
}

/// The numbers of a step in words.
pub fn summary(s: &Stats, civilians: usize) -> String {
    format!(
        "{} fires, {} buried, {} blocked roads, {}/{civilians} civilians alive, {} in refuges, score {:.3}",
        s.fires, s.buried, s.blocked_roads, s.civilians_alive, s.civilians_in_refuges, s.score
    )
}

/// The world at its time as one JSON value.
pub fn world_json(city: &City, world: &World) -> serde_json::Value {
    let buildings: Vec<serde_json::Value> = city
        .buildings
        .iter()
        .zip(&world.buildings)
        .map(|(c, b)| {
            serde_json::json!({
                "id": city.map.area(c.area).id,
                "fieryness": b.fieryness,
                "temperature": b.temperature,
                "brokenness": b.brokenness,
                "fuel": b.fuel / c.fuel.max(f64::MIN_POSITIVE),
            })
        })
        .collect();
    let blockades: Vec<serde_json::Value> = world
        .blockades
        .iter()
        .filter(|b| b.repair_cost > 0)
        .map(|b| serde_json::json!({"id": b.id, "road": city.map.area(b.road).id, "repair_cost": b.repair_cost}))
        .collect();
    let humans: Vec<serde_json::Value> = world
        .humans
        .iter()
        .map(|h| {
            serde_json::json!({
                "id": h.id,
                "kind": h.kind,
                "position": city.map.area(h.area).id,
                "hp": h.hp,
                "damage": h.damage,
                "buriedness": h.buriedness,
                "water": h.water,
                "aboard": h.carried_by.map(|by| world.humans[by as usize].id),
            })
        })
        .collect();
    serde_json::json!({
        "time": world.time,
        "stats": stats(city, world),
        "digest": format!("{:016x}", world.digest()),
        "buildings": buildings,
        "blockades": blockades,
        "humans": humans,
    })
}
