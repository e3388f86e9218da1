//! The earthquake: buildings collapse, bury and injure the people inside, and drop debris on
//! the roads beside them. After RCRS's collapse and misc simulators, with `collapse.cfg` and
//! `misc.cfg` values:
//!
//! - each building draws a damage class by its material (`collapse.<material>.p-<class>`) and
//!   a brokenness from the class's mean and deviation, clamped to 0..=100; an aftershock draws
//!   again with the probabilities of damage scaled by its intensity and keeps the worse;
//! - a human inside is buried with the probability `misc.buriedness.<material>.<degree>.rate`
//!   and then gets `...value` buriedness, where the degree groups brokenness as RCRS's misc
//!   simulator does (none 0, partial 1–25, half 26–50, all 51–100); collapse injuries and,
//!   when buried, burial injuries are drawn with `misc.injury.<cause>.<material>.<degree>.<severity>`;
//! - debris: a collapsing wall falls up to floors × `collapse.floor-height` × an extent drawn
//!   from `collapse.wall-extent` × brokenness; its debris, the fall times the wall's length
//!   halved (m²), is shared among the roads whose outlines come within the fall of the
//!   building's, by how deep it lies on each, as a blockade at the road's point nearest the
//!   building (RCRS cuts blockade polygons from the fallen walls; this keeps their size and
//!   place, not their shape).

use super::city::{distance, City};
use super::world::{Blockade, Cause, HumanKind, World};
use crate::map::{Area, AreaIdx, Point};
use splitmix::SplitMix64;
use std::collections::HashMap;

/// Collapses buildings with an earthquake of this intensity (1 for the main shock).
pub fn earthquake(city: &City, world: &mut World, intensity: f64) {
    let s = &city.settings;
    // Debris already on each road, kept up to date as walls fall.
    let mut on_road: HashMap<AreaIdx, u32> = HashMap::new();
    for b in &world.blockades {
        *on_road.entry(b.road).or_default() += b.repair_cost;
    }
    for slot in 0..world.buildings.len() {
        let c = &city.buildings[slot];
        let mut p = s.collapse.degree_probability[c.material];
        // An aftershock of intensity k moves probability from "none" to the damage classes.
        let damage: f64 = p[1..].iter().sum();
        let scale = (intensity.max(0.0) * damage).min(1.0) / damage.max(f64::MIN_POSITIVE);
        for x in &mut p[1..] {
            *x *= scale;
        }
        p[0] = 1.0 - p[1..].iter().sum::<f64>();
        let class = pick(&mut world.rng, &p);
        if class == 0 {
            continue;
        }
        let (mean, sd) = s.collapse.degree_damage[class - 1];
        let drawn = (mean + sd * normal(&mut world.rng)).round().clamp(0.0, 100.0) as u8;
        let b = &mut world.buildings[slot];
        if drawn <= b.brokenness {
            continue;
        }
        b.brokenness = drawn;
        bury(city, world, slot as u32, drawn);
        debris(city, world, &mut on_road, slot as u32, drawn);
    }
    world.blockades.sort_by_key(|b| (b.road, b.id));
}

/// RCRS's grouping of brokenness for the misc simulator: 0 none, 1 partial, 2 half, 3 all.
pub fn degree(brokenness: u8) -> usize {
    match brokenness {
        0 => 0,
        1..=25 => 1,
        26..=50 => 2,
        _ => 3,
    }
}

/// Buries and injures the humans inside a building that collapsed to `brokenness`.
fn bury(city: &City, world: &mut World, slot: u32, brokenness: u8) {
    let m = &city.settings.misc;
    let c = &city.buildings[slot as usize];
    let (material, d) = (c.material, degree(brokenness));
    for i in 0..world.humans.len() {
        let h = &world.humans[i];
        if h.area != c.area || !h.alive() || h.carried_by.is_some() {
            continue;
        }
        let kind = h.kind;
        if world.rng.unit() < m.buriedness_rate[material][d] {
            let value = m.buriedness[material][d];
            world.humans[i].buriedness = world.humans[i].buriedness.max(value);
            injure(city, world, i, kind, Cause::Bury, material, d);
        }
        injure(city, world, i, kind, Cause::Collapse, material, d);
    }
}

/// Draws an injury of `cause` and adds its damage.
fn injure(city: &City, world: &mut World, i: usize, kind: HumanKind, cause: Cause, material: usize, d: usize) {
    let m = &city.settings.misc;
    let injury = match cause {
        Cause::Collapse => &m.collapse,
        Cause::Bury => &m.bury,
        Cause::Fire => &m.fire,
    };
    let probabilities = injury.probability[material][d];
    let roll = world.rng.unit();
    // Critical first: the severities' probabilities are separate chances, most severe wins.
    let mut acc = 0.0;
    let mut severity = None;
    for s in (0..3).rev() {
        acc += probabilities[s];
        if roll < acc {
            severity = Some(s);
            break;
        }
    }
    let Some(s) = severity else { return };
    let factor = multiplier(injury.multiplier, kind);
    world.humans[i].injuries[cause as usize] += injury.damage[s] * factor;
}

/// An injury's factor for this kind of human (`misc.injury.<cause>.multiplier.<agent>`).
pub fn multiplier(m: [f64; 3], kind: HumanKind) -> f64 {
    match kind {
        HumanKind::Civilian => 1.0,
        HumanKind::AmbulanceTeam => m[0],
        HumanKind::PoliceForce => m[1],
        HumanKind::FireBrigade => m[2],
    }
}

/// Blockades on the roads the building's walls fall onto.
fn debris(city: &City, world: &mut World, on_road: &mut HashMap<AreaIdx, u32>, slot: u32, brokenness: u8) {
    let s = &city.settings.collapse;
    if !s.create_road_blockages {
        return;
    }
    let c = &city.buildings[slot as usize];
    let (lo, hi) = s.wall_extent;
    let extent = lo + (hi - lo) * world.rng.unit();
    let fall = f64::from(c.floors) * s.floor_height_m * 1000.0 * extent * f64::from(brokenness) / 100.0;
    if fall < 1.0 {
        return;
    }
    let here = city.position(c.area);
    let footprint = city.map.area(c.area);
    let side = f64::from(footprint.ground_area.max(1)).sqrt();
    let mut roads = Vec::new();
    let reach = city.extent(c.area) + fall;
    city.grid.near(here, (reach + city.widest) as i64, |a| {
        let area = city.map.area(a);
        // The exact gap only for roads whose outline may come within the fall.
        if area.is_road() && distance(here, area.centroid) - city.extent(a) <= reach {
            let gap = polygon_gap(footprint, area);
            if gap <= fall {
                roads.push((a, gap));
            }
        }
    });
    // One wall's debris, the fall (m) times the wall's length (m) halved, shared among the
    // roads it reaches by how deep it lies on each; no road holds more than its area.
    let debris = fall / 1000.0 * side / 2.0;
    let depth: f64 = roads.iter().map(|&(_, gap)| fall - gap).sum();
    for (road, gap) in roads {
        let there = on_road.entry(road).or_default();
        let room = city.map.area(road).ground_area.saturating_sub(*there);
        let cost = (debris * (fall - gap) / depth.max(1.0)).ceil().min(f64::from(room)) as u32;
        *there += cost;
        if cost == 0 {
            continue;
        }
        let id = world.next_id;
        world.next_id += 1;
        let position = nearest_point(city.map.area(road), here);
        world.blockades.push(Blockade { id, road, repair_cost: cost, position });
    }
}

/// The distance between two polygons' outlines, mm (0 where they touch).
fn polygon_gap(a: &Area, b: &Area) -> f64 {
    let mut best = f64::INFINITY;
    for (p, q) in [(a, b), (b, a)] {
        for v in p.polygon() {
            for e in &q.edges {
                best = best.min(segment_distance(v, e.start, e.end));
            }
        }
    }
    best
}

/// The point of an area's outline nearest to `p`.
fn nearest_point(area: &Area, p: Point) -> Point {
    let mut best = (f64::INFINITY, area.centroid);
    for e in &area.edges {
        let (d, q) = closest_on_segment(p, e.start, e.end);
        if d < best.0 {
            best = (d, q);
        }
    }
    best.1
}

fn segment_distance(p: Point, a: Point, b: Point) -> f64 {
    closest_on_segment(p, a, b).0
}

fn closest_on_segment(p: Point, a: Point, b: Point) -> (f64, Point) {
    let (px, py) = (f64::from(p.x), f64::from(p.y));
    let (ax, ay, bx, by) = (f64::from(a.x), f64::from(a.y), f64::from(b.x), f64::from(b.y));
    let (dx, dy) = (bx - ax, by - ay);
    let len = dx * dx + dy * dy;
    let t = if len == 0.0 { 0.0 } else { (((px - ax) * dx + (py - ay) * dy) / len).clamp(0.0, 1.0) };
    let q = Point { x: (ax + t * dx).round() as i32, y: (ay + t * dy).round() as i32 };
    (distance(p, q), q)
}

/// An index drawn with these probabilities (the last takes any rounding remainder).
fn pick(rng: &mut SplitMix64, p: &[f64]) -> usize {
    let roll = rng.unit();
    let mut acc = 0.0;
    for (i, &x) in p.iter().enumerate() {
        acc += x;
        if roll < acc {
            return i;
        }
    }
    p.len() - 1
}

/// A standard normal draw (Box–Muller).
pub fn normal(rng: &mut SplitMix64) -> f64 {
    let u = rng.unit().max(f64::MIN_POSITIVE);
    let v = rng.unit();
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}
