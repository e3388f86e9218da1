//! Reports on a radio channel whose bandwidth all its senders share, as RCRS counts it: the
//! reporters take turns ([`Turns`]) so that a step's reports fit the channel together, and each
//! report carries what its reporter has not told yet ([`Reporter`]), since a turn holds only a
//! few entries.

use rescue_world::map::AreaIdx;
use rescue_world::sim::perception::{Observation, SeenBuilding, SeenHuman, SeenRoad};
use rescue_world::sim::radio;
use std::collections::BTreeMap;

/// The smallest report frame worth a turn, bytes: the reporter's own state and a few entries.
pub const MIN_REPORT: usize = 64;

/// An entry told is told again after this many steps, for the case the radio lost it.
pub const RETELL_AFTER: u32 = 20;

/// Reporters taking turns on a channel: the reporter of rank `i` (0-based, among `reporters`)
/// reports at the steps `t` with `t % every == i % every`, so at most `ceil(reporters / every)`
/// reports share a step, each with `room` bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Turns {
    pub every: u32,
    pub room: usize,
}

impl Turns {
    /// Turns for `reporters` sharing `bytes` a step, each report costing `overhead` bytes on
    /// the channel beyond its frame: the fewest turns that give each report at least
    /// [`MIN_REPORT`] bytes of frame (or the whole channel, if it holds less). `room` is the
    /// frame's room, overhead taken off.
    pub fn new(reporters: usize, bytes: usize, overhead: usize) -> Turns {
        let reporters = reporters.max(1);
        let per_report = |every: usize| bytes / reporters.div_ceil(every);
        let mut every = 1;
        while every < reporters && per_report(every) < MIN_REPORT + overhead {
            every += 1;
        }
        Turns { every: every as u32, room: per_report(every).saturating_sub(overhead) }
    }

    /// Whether the reporter of `rank` reports at `time`.
    pub fn reports_at(&self, rank: usize, time: u32) -> bool {
        time % self.every == rank as u32 % self.every
    }
}

/// What one reporter has told, so that its next report leads with what it has not.
#[derive(Debug, Clone, Default)]
pub struct Reporter {
    buildings: BTreeMap<AreaIdx, (SeenBuilding, u32)>,
    roads: BTreeMap<AreaIdx, (SeenRoad, u32)>,
    humans: BTreeMap<u32, (SeenHuman, u32)>,
    calls: BTreeMap<u32, u32>,
}

impl Reporter {
    /// The report of `obs` that fits a frame of `room` bytes: the reporter's own state, then
    /// what it has not told, or told otherwise, or told [`RETELL_AFTER`] steps ago or more, in
    /// [`radio::fit`]'s order of urgency; and how many of those entries were left out. What it
    /// holds counts as told.
    pub fn report(&mut self, obs: &Observation, room: usize) -> (Observation, usize) {
        let t = obs.time;
        let fresh = |told: Option<&u32>| told.is_none_or(|&at| t >= at + RETELL_AFTER);
        let news = Observation {
            time: obs.time,
            from: obs.from,
            own: obs.own,
            buildings: obs
                .buildings
                .iter()
                .filter(|b| self.buildings.get(&b.area).is_none_or(|(v, at)| v != *b || fresh(Some(at))))
                .copied()
                .collect(),
            roads: obs
                .roads
                .iter()
                .filter(|r| self.roads.get(&r.area).is_none_or(|(v, at)| v != *r || fresh(Some(at))))
                .cloned()
                .collect(),
            humans: obs
                .humans
                .iter()
                .filter(|h| self.humans.get(&h.id).is_none_or(|(v, at)| v != *h || fresh(Some(at))))
                .copied()
                .collect(),
            calls: obs.calls.iter().filter(|c| fresh(self.calls.get(&c.civilian))).copied().collect(),
        };
        let (report, left_out) = radio::fit(&news, room);
        for b in &report.buildings {
            self.buildings.insert(b.area, (*b, t));
        }
        for r in &report.roads {
            self.roads.insert(r.area, (r.clone(), t));
        }
        for h in &report.humans {
            self.humans.insert(h.id, (*h, t));
        }
        for c in &report.calls {
            self.calls.insert(c.civilian, t);
        }
        (report, left_out)
    }
}
