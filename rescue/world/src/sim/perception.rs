//! Perception: what one observer (an agent, any human, or a centre building) sees of the world
//! in one step, as a plain [`Observation`] that can be put in a radio message. The command
//! centre's world is built from nothing else, so this is the only door from the true
//! [`World`] to what the agents and the centre believe.
//!
//! What is seen, after RCRS's `LineOfSightPerception` (see `shared/maps/FORMAT.md`, section 3):
//!
//! - areas whose centroid lies within `perception.los.max-distance` (30 m) of the observer and
//!   is in sight, plus always the observer's own area and its neighbours (the room it is in and
//!   the doors out of it);
//! - buildings give fieryness, temperature (rounded to a whole °C) and brokenness; roads give
//!   their blockades (id, repair cost, position), those not yet cleared;
//! - humans give their area, the ambulance carrying them, buriedness, and hp and damage rounded
//!   to `perception.los.precision.hp` and `.damage` as RCRS rounds them (to the nearest
//!   multiple, halves up: hp below 500 shows as 0, as it does to RCRS agents);
//! - the observer's own state is exact, with stamina, water and whom it carries;
//! - buried civilians still conscious (hp ≥ `civilian.conscious.threshold`) call for help with
//!   `civilian.help.probability` each step, heard within the voice channel's range (30 m
//!   without one) through walls: the listener learns who called, not where.
//!
//! Simplifications against RCRS, each for speed or because this simulator has no finer state:
//!
//! - Line of sight is one straight segment from the observer's position to the target's, not
//!   72 rays: a target is in sight when the segment crosses no wall (a building side without a
//!   neighbour) of a building other than the observer's own area and, for an area, the target
//!   itself (its front is what one sees). Roads and blockades never block the view. A building
//!   is thus seen whole or not at all, where RCRS sees the buildings its rays hit.
//! - Positions are area centroids: humans stand at their area's centroid (this simulator moves
//!   them from area to area), and a human is in sight when the segment to that point crosses no
//!   wall but the observer's own area's, so a civilian inside a building is seen only from
//!   inside it, through its door (from a neighbouring area) or through a line that happens to
//!   pass through its entrance: as in RCRS, buildings must be searched.
//! - A help call is not a voice message on the radio: it is heard whole or not at all, with
//!   no noise and no limit per step; the draw is a hash of the call seed, the time and the
//!   civilian, so every listener hears the same calls and perceiving changes no randomness of
//!   the world.
//! - Others' stamina, direction and position history, refuges' beds and blockades' outlines
//!   are not reported.
//!
//! [`Sight`] holds the walls of the map in a form that is quick to test; build it once per
//! city and take a [`Scene`] of each step's world to perceive from many observers.

use super::city::City;
use super::world::{HumanKind, World};
use crate::map::{AreaIdx, Point};
use crate::settings::ChannelKind;

/// What one observer saw at one time. Lists are sorted (areas by index, humans by id), so equal
/// sights give equal observations.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Observation {
    /// The step it was seen at.
    pub time: u32,
    /// The area it was seen from.
    pub from: AreaIdx,
    /// The observer's own state when the observer is a human.
    pub own: Option<OwnState>,
    pub buildings: Vec<SeenBuilding>,
    pub roads: Vec<SeenRoad>,
    /// Other humans in sight.
    pub humans: Vec<SeenHuman>,
    /// Civilians heard calling for help.
    pub calls: Vec<HelpCall>,
}

impl Observation {
    /// Nothing seen, at `time` from `from`.
    pub fn empty(time: u32, from: AreaIdx) -> Observation {
        Observation {
            time,
            from,
            own: None,
            buildings: Vec::new(),
            roads: Vec::new(),
            humans: Vec::new(),
            calls: Vec::new(),
        }
    }
}

/// A human's own state, exact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct OwnState {
    /// Entity id.
    pub id: u32,
    pub kind: HumanKind,
    pub area: AreaIdx,
    pub hp: u32,
    pub damage: u32,
    pub buriedness: u32,
    pub stamina: u32,
    /// Fire brigades' water (0 for others).
    pub water: u32,
    /// Entity id of the human it carries.
    pub carrying: Option<u32>,
}

/// A building in sight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct SeenBuilding {
    pub area: AreaIdx,
    /// 0..=8 (see [`fieryness`](super::fieryness)).
    pub fieryness: u8,
    /// °C, rounded.
    pub temperature: u32,
    /// 0..=100.
    pub brokenness: u8,
}

/// A road in sight with its uncleared blockades (none: the road is clear).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct SeenRoad {
    pub area: AreaIdx,
    pub blockades: Vec<SeenBlockade>,
}

/// Debris on a road in sight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct SeenBlockade {
    /// Entity id.
    pub id: u32,
    /// m² left to clear.
    pub repair_cost: u32,
    /// Where it lies, mm.
    pub x: i32,
    pub y: i32,
}

/// Another human in sight; hp and damage rounded as RCRS rounds them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct SeenHuman {
    /// Entity id.
    pub id: u32,
    pub kind: HumanKind,
    pub area: AreaIdx,
    /// Entity id of the ambulance carrying it.
    pub carried_by: Option<u32>,
    pub hp: u32,
    pub damage: u32,
    pub buriedness: u32,
}

/// A civilian heard calling for help, somewhere within voice range of the listener.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct HelpCall {
    /// Entity id.
    pub civilian: u32,
}

/// RCRS's rounding of perceived hp and damage (`LineOfSightPerception.round`): to the nearest
/// multiple of `precision`, halves up. Precision 0 or 1 is exact.
pub fn round_to(value: u32, precision: u32) -> u32 {
    if precision <= 1 {
        return value;
    }
    let remainder = value % precision;
    let down = value - remainder;
    if remainder >= precision / 2 {
        down.saturating_add(precision)
    } else {
        down
    }
}

/// A building's temperature as reported: whole °C (RCRS's property is an integer).
pub fn seen_temperature(celsius: f64) -> u32 {
    celsius.round().max(0.0) as u32
}

/// An axis-aligned box, mm.
#[derive(Debug, Clone, Copy)]
struct Bbox {
    min: Point,
    max: Point,
}

impl Bbox {
    fn of_segment(a: Point, b: Point) -> Bbox {
        Bbox { min: Point { x: a.x.min(b.x), y: a.y.min(b.y) }, max: Point { x: a.x.max(b.x), y: a.y.max(b.y) } }
    }

    fn overlaps(&self, o: &Bbox) -> bool {
        self.min.x <= o.max.x && o.min.x <= self.max.x && self.min.y <= o.max.y && o.min.y <= self.max.y
    }
}

/// The map's walls, indexed for sight lines, and the perception settings. Built once per city.
#[derive(Debug, Clone)]
pub struct Sight {
    max_distance: f64,
    /// How far from an observer a building's centroid may lie and its walls still come within
    /// `max_distance`: the view distance plus the largest building's reach.
    blocker_reach: i64,
    voice_range: f64,
    hp_precision: u32,
    damage_precision: u32,
    help_probability: f64,
    conscious_threshold: u32,
    /// Mixed into the help-call draws.
    pub call_seed: u64,
    /// The walls of area `a` are `walls[wall_start[a]..wall_start[a + 1]]` (none for roads).
    wall_start: Vec<u32>,
    walls: Vec<(Point, Point)>,
    /// Each building's bounding box (roads' are unused).
    boxes: Vec<Bbox>,
}

impl Sight {
    pub fn new(city: &City) -> Sight {
        let p = &city.settings.perception;
        let voice_range = city
            .settings
            .comms
            .channels
            .iter()
            .find_map(|c| match c.kind {
                ChannelKind::Voice { range, .. } => Some(range),
                ChannelKind::Radio { .. } => None,
            })
            .unwrap_or(30_000);
        let mut wall_start = Vec::with_capacity(city.map.areas().len() + 1);
        let mut walls = Vec::new();
        let mut boxes = Vec::with_capacity(city.map.areas().len());
        let mut widest = 0i64;
        for area in city.map.areas() {
            wall_start.push(walls.len() as u32);
            let mut b = Bbox { min: area.centroid, max: area.centroid };
            for e in &area.edges {
                b = Bbox {
                    min: Point { x: b.min.x.min(e.start.x), y: b.min.y.min(e.start.y) },
                    max: Point { x: b.max.x.max(e.start.x), y: b.max.y.max(e.start.y) },
                };
                if area.is_building() && e.neighbour.is_none() {
                    walls.push((e.start, e.end));
                }
            }
            if area.is_building() {
                let c = area.centroid;
                let reach = [b.min.x, b.max.x]
                    .iter()
                    .flat_map(|&x| {
                        [b.min.y, b.max.y].map(|y| (i64::from(x) - i64::from(c.x), i64::from(y) - i64::from(c.y)))
                    })
                    .map(|(dx, dy)| ((dx * dx + dy * dy) as f64).sqrt().ceil() as i64)
                    .max()
                    .unwrap_or(0);
                widest = widest.max(reach);
            }
            boxes.push(b);
        }
        wall_start.push(walls.len() as u32);
        Sight {
            max_distance: f64::from(p.max_distance),
            blocker_reach: i64::from(p.max_distance) + widest,
            voice_range: f64::from(voice_range),
            hp_precision: p.hp_precision,
            damage_precision: p.damage_precision,
            help_probability: city.settings.civilian.help_probability,
            conscious_threshold: city.settings.civilian.conscious_threshold,
            call_seed: 0,
            wall_start,
            walls,
            boxes,
        }
    }

    /// The world of one step, ready to be perceived from many observers.
    pub fn scene<'a>(&'a self, city: &'a City, world: &'a World) -> Scene<'a> {
        // Humans and blockades by area, so an observer looks only at the areas it sees.
        let n = city.map.areas().len();
        let humans = Buckets::new(n, world.humans.iter().map(|h| h.area));
        let blockades = Buckets::new(n, world.blockades.iter().map(|b| b.road));
        Scene { sight: self, city, world, humans, blockades }
    }

    /// Whether the segment `p`–`q` crosses a wall of a building in `blockers` other than `skip_a`
    /// and `skip_b`.
    fn blocked(&self, p: Point, q: Point, blockers: &[AreaIdx], skip_a: AreaIdx, skip_b: AreaIdx) -> bool {
        let line = Bbox::of_segment(p, q);
        for &b in blockers {
            if b == skip_a || b == skip_b || !line.overlaps(&self.boxes[b.index()]) {
                continue;
            }
            let (from, to) = (self.wall_start[b.index()] as usize, self.wall_start[b.index() + 1] as usize);
            for &(a, c) in &self.walls[from..to] {
                if line.overlaps(&Bbox::of_segment(a, c)) && segments_meet(p, q, a, c) {
                    return true;
                }
            }
        }
        false
    }
}

/// Indices of items grouped by area (a counting sort, stable: each group in item order).
#[derive(Debug, Clone)]
struct Buckets {
    /// The items of area `a` are `members[start[a]..start[a + 1]]`.
    start: Vec<u32>,
    members: Vec<u32>,
}

impl Buckets {
    /// Items out of range of the `areas` are left out.
    fn new(areas: usize, of: impl Iterator<Item = AreaIdx> + Clone) -> Buckets {
        let mut start = vec![0u32; areas + 1];
        for a in of.clone() {
            if let Some(s) = start.get_mut(a.index() + 1) {
                *s += 1;
            }
        }
        for i in 0..areas {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut members = vec![0u32; start[areas] as usize];
        for (i, a) in of.enumerate() {
            if a.index() < areas {
                members[fill[a.index()] as usize] = i as u32;
                fill[a.index()] += 1;
            }
        }
        Buckets { start, members }
    }

    fn of(&self, a: AreaIdx) -> &[u32] {
        &self.members[self.start[a.index()] as usize..self.start[a.index() + 1] as usize]
    }
}

/// One step's world seen through a [`Sight`].
#[derive(Debug)]
pub struct Scene<'a> {
    sight: &'a Sight,
    city: &'a City,
    world: &'a World,
    /// Indices into `world.humans` and `world.blockades`, by area.
    humans: Buckets,
    blockades: Buckets,
}

impl Scene<'_> {
    /// What human `index` (into `world.humans`) sees, with its own state. Panics if there is no
    /// such human.
    pub fn human(&self, index: usize) -> Observation {
        let h = &self.world.humans[index];
        let own = OwnState {
            id: h.id,
            kind: h.kind,
            area: h.area,
            hp: h.hp,
            damage: h.damage,
            buriedness: h.buriedness,
            stamina: h.stamina,
            water: h.water,
            carrying: h.carrying.and_then(|c| self.world.humans.get(c as usize)).map(|c| c.id),
        };
        let mut obs = self.look(h.area, Some(index));
        obs.own = Some(own);
        obs
    }

    /// What can be seen from an area (a centre building looking around itself), without an
    /// observer's own state. Panics if the area is not in the map.
    pub fn area(&self, area: AreaIdx) -> Observation {
        self.look(area, None)
    }

    fn look(&self, home: AreaIdx, observer: Option<usize>) -> Observation {
        let (s, city, world) = (self.sight, self.city, self.world);
        let map = &city.map;
        let p = city.position(home);
        let near = map.neighbours(home);
        let mut blockers = Vec::new();
        let mut targets = Vec::new();
        city.grid.near(p, s.blocker_reach, |a| {
            if map.area(a).is_building() {
                blockers.push(a);
            }
            if a == home || near.contains(&a) || super::city::distance(p, city.position(a)) <= s.max_distance {
                targets.push(a);
            }
        });
        // Own area and neighbours are seen even when beyond the view distance (a long road).
        for &a in std::iter::once(&home).chain(near) {
            if !targets.contains(&a) {
                targets.push(a);
            }
        }
        targets.sort_unstable();
        targets.dedup();

        let mut obs = Observation::empty(world.time, home);
        for a in targets {
            let q = city.position(a);
            let close = a == home || near.contains(&a);
            // Seen inside (no wall at all on the way, or the room one is in or beside), else
            // perhaps seen from outside: no wall on the way but the target's own (its front).
            let (front, inside) = if close || !s.blocked(p, q, &blockers, home, home) {
                (true, true)
            } else {
                (map.area(a).is_building() && !s.blocked(p, q, &blockers, home, a), false)
            };
            if !front {
                continue;
            }
            match city.slot(a) {
                Some(slot) => {
                    let b = world.building(slot);
                    obs.buildings.push(SeenBuilding {
                        area: a,
                        fieryness: b.fieryness,
                        temperature: seen_temperature(b.temperature),
                        brokenness: b.brokenness,
                    });
                }
                None => {
                    let blockades = self
                        .blockades
                        .of(a)
                        .iter()
                        .map(|&i| &world.blockades[i as usize])
                        .filter(|b| b.repair_cost > 0)
                        .map(|b| SeenBlockade {
                            id: b.id,
                            repair_cost: b.repair_cost,
                            x: b.position.x,
                            y: b.position.y,
                        })
                        .collect();
                    obs.roads.push(SeenRoad { area: a, blockades });
                }
            }
            if inside {
                for &i in self.humans_in(a) {
                    if Some(i as usize) == observer {
                        continue;
                    }
                    let h = &world.humans[i as usize];
                    obs.humans.push(SeenHuman {
                        id: h.id,
                        kind: h.kind,
                        area: h.area,
                        carried_by: h.carried_by.and_then(|c| world.humans.get(c as usize)).map(|c| c.id),
                        hp: round_to(h.hp, s.hp_precision),
                        damage: round_to(h.damage, s.damage_precision),
                        buriedness: h.buriedness,
                    });
                }
            }
        }
        obs.humans.sort_unstable_by_key(|h| h.id);
        obs.calls = self.calls(p, observer);
        obs
    }

    /// The humans standing in an area.
    fn humans_in(&self, a: AreaIdx) -> &[u32] {
        self.humans.of(a)
    }

    /// Buried, conscious civilians within voice range of `p` who call this step.
    fn calls(&self, p: Point, observer: Option<usize>) -> Vec<HelpCall> {
        let (s, city, world) = (self.sight, self.city, self.world);
        if s.help_probability <= 0.0 {
            return Vec::new();
        }
        let mut calls = Vec::new();
        city.grid.near(p, s.voice_range.ceil() as i64, |a| {
            if super::city::distance(p, city.position(a)) > s.voice_range {
                return;
            }
            for &i in self.humans_in(a) {
                let h = &world.humans[i as usize];
                let calling = h.kind == HumanKind::Civilian
                    && Some(i as usize) != observer
                    && h.buriedness > 0
                    && h.hp >= s.conscious_threshold
                    && h.hp > 0
                    && draw(s.call_seed, world.time, h.id) < s.help_probability;
                if calling {
                    calls.push(HelpCall { civilian: h.id });
                }
            }
        });
        calls.sort_unstable_by_key(|c| c.civilian);
        calls
    }
}

/// What `human` (an index into `world.humans`) sees this step. Builds a [`Sight`] for the
/// one call: to perceive every step, keep a `Sight` and use [`Sight::scene`].
pub fn perceive(city: &City, world: &World, human: usize) -> Observation {
    Sight::new(city).scene(city, world).human(human)
}

/// A uniform draw in `[0, 1)` fixed by its inputs (SplitMix64's mixing of their combination).
fn draw(seed: u64, time: u32, id: u32) -> f64 {
    let mut r =
        splitmix::SplitMix64::new(seed ^ (u64::from(time) << 32 | u64::from(id)).wrapping_mul(splitmix::GOLDEN_GAMMA));
    r.unit()
}

/// Twice the signed area of the triangle `a b c`: its sign says on which side of `a b` lies `c`.
/// In i128: coordinates span up to 2³¹ mm, so products need 64 bits and their difference more.
fn orient(a: Point, b: Point, c: Point) -> i128 {
    let (abx, aby) = (i128::from(b.x) - i128::from(a.x), i128::from(b.y) - i128::from(a.y));
    let (acx, acy) = (i128::from(c.x) - i128::from(a.x), i128::from(c.y) - i128::from(a.y));
    abx * acy - aby * acx
}

/// Whether `c`, collinear with `a b`, lies on the segment.
fn within(a: Point, b: Point, c: Point) -> bool {
    a.x.min(b.x) <= c.x && c.x <= a.x.max(b.x) && a.y.min(b.y) <= c.y && c.y <= a.y.max(b.y)
}

/// Whether segments `p q` and `a b` share a point (touching counts: a sight line grazing a
/// wall's corner is blocked).
fn segments_meet(p: Point, q: Point, a: Point, b: Point) -> bool {
    let (d1, d2) = (orient(a, b, p).signum(), orient(a, b, q).signum());
    let (d3, d4) = (orient(p, q, a).signum(), orient(p, q, b).signum());
    if d1 * d2 < 0 && d3 * d4 < 0 {
        return true;
    }
    (d1 == 0 && within(a, b, p))
        || (d2 == 0 && within(a, b, q))
        || (d3 == 0 && within(p, q, a))
        || (d4 == 0 && within(p, q, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(x: i32, y: i32) -> Point {
        Point { x, y }
    }

    #[test]
    fn rounding_as_rcrs() {
        assert_eq!(round_to(10_000, 1000), 10_000);
        assert_eq!(round_to(9_499, 1000), 9_000);
        assert_eq!(round_to(9_500, 1000), 10_000);
        assert_eq!(round_to(499, 1000), 0);
        assert_eq!(round_to(24, 50), 0);
        assert_eq!(round_to(25, 50), 50);
        assert_eq!(round_to(7, 1), 7);
        assert_eq!(round_to(7, 0), 7);
        assert_eq!(round_to(u32::MAX, 1 << 31), u32::MAX);
    }

    #[test]
    fn segments() {
        assert!(segments_meet(pt(0, 0), pt(10, 10), pt(0, 10), pt(10, 0)));
        assert!(!segments_meet(pt(0, 0), pt(10, 10), pt(0, 10), pt(4, 6)));
        // Touching a corner, and collinear overlap, block.
        assert!(segments_meet(pt(0, 0), pt(10, 0), pt(5, 0), pt(5, 5)));
        assert!(segments_meet(pt(0, 0), pt(10, 0), pt(8, 0), pt(20, 0)));
        assert!(!segments_meet(pt(0, 0), pt(10, 0), pt(11, 0), pt(20, 0)));
        // Far apart coordinates do not overflow.
        assert!(segments_meet(pt(0, 0), pt(i32::MAX, i32::MAX), pt(0, i32::MAX), pt(i32::MAX, 0)));
    }
}
