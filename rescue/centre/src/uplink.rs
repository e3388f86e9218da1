//! The agents' reports to the centre: [`Uplink`] runs the reporting loop of one step. Every
//! living agent perceives, fits its observation to the bandwidth it has left ([`radio::fit`]) and
//! sends it to the centre on the first radio channel; the centre looks around its building, if
//! it has one; the radio delivers; the centre merges what arrived into what it knows
//! ([`CentreWorld`]). When the channel's bandwidth is shared by all its senders
//! ([`Budget::PerChannel`], as in RCRS), the agents take turns and report what they have not
//! told yet ([`crate::report`]). Everything is deterministic for the radio's seed.

use crate::known::CentreWorld;
use crate::report::{Reporter, Turns};
use rescue_world::map::AreaIdx;
use rescue_world::settings::ChannelKind;
use rescue_world::sim::perception::Sight;
use rescue_world::sim::radio::{self, Budget, Message, Radio};
use rescue_world::sim::world::World;
use rescue_world::sim::City;
use std::collections::BTreeMap;

/// Counts of the reporting loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct UplinkStats {
    /// Reports put on the radio.
    pub reports: u64,
    /// Reports the radio refused (no room left at all).
    pub refused: u64,
    /// Entries left out of reports to fit the bandwidth.
    pub trimmed: u64,
    /// Reports the centre merged (delivered intact).
    pub merged: u64,
}

/// The agents reporting to the centre over the radio, step by step.
#[derive(Debug, Clone)]
pub struct Uplink {
    pub sight: Sight,
    pub radio: Radio,
    pub centre: CentreWorld,
    /// The channel the agents report on: the first radio channel (none: no reports).
    pub channel: Option<usize>,
    /// The centre's entity id: its building's, or `u32::MAX` for a centre outside the map.
    pub centre_id: u32,
    /// The centre's building: the first fire station, police office or ambulance centre.
    pub home: Option<AreaIdx>,
    pub stats: UplinkStats,
    /// What each agent has told, by entity id, when the bandwidth is shared.
    reporters: BTreeMap<u32, Reporter>,
}

impl Uplink {
    /// The config's channels (or the default ones), noise seeded by `seed`.
    pub fn new(city: &City, seed: u64) -> Uplink {
        Uplink::with_radio(city, Radio::new(&city.settings, seed))
    }

    pub fn with_radio(city: &City, mut radio: Radio) -> Uplink {
        let home = city.map.buildings().find(|(_, _, b)| b.kind.is_centre()).map(|(a, _, _)| a);
        let centre_id = home.map_or(u32::MAX, |a| city.map.area(a).id);
        let channel = radio.first_radio_channel();
        if let Some(c) = channel {
            radio.subscribe(centre_id, c).unwrap_or_else(|_| unreachable!("the channel exists"));
        }
        Uplink {
            sight: Sight::new(city),
            radio,
            centre: CentreWorld::new(city),
            channel,
            centre_id,
            home,
            stats: UplinkStats::default(),
            reporters: BTreeMap::new(),
        }
    }

    /// One step of reports on the world as it is now (its `time`): every living agent
    /// perceives and reports, the centre looks around, the radio delivers, the centre merges.
    /// Gives how many reports the centre merged.
    pub fn step(&mut self, city: &City, world: &World) -> usize {
        let scene = self.sight.scene(city, world);
        if let Some(channel) = self.channel {
            let turns = self.turns(world, channel);
            for (i, h) in world.humans.iter().enumerate() {
                if !h.kind.is_agent() || !h.alive() {
                    continue;
                }
                let room = self.radio.room(h.id, channel);
                let (report, left_out) = match &turns {
                    None => radio::fit(&scene.human(i), room),
                    Some((turns, ranks)) => {
                        let Some(&rank) = ranks.get(&h.id) else { continue };
                        if !turns.reports_at(rank, world.time) {
                            continue;
                        }
                        self.reporters.entry(h.id).or_default().report(&scene.human(i), room.min(turns.room))
                    }
                };
                self.stats.trimmed += left_out as u64;
                match self.radio.send(h.id, channel, &Message::Report(report)) {
                    Ok(_) => self.stats.reports += 1,
                    Err(_) => self.stats.refused += 1,
                }
            }
        }
        if let Some(home) = self.home {
            self.centre.merge(self.centre_id, &scene.area(home));
        }
        let delivered = self.radio.deliver(world.time);
        let n = self.centre.receive(self.centre_id, &delivered);
        self.stats.merged += n as u64;
        n
    }

    /// With the channel's bandwidth shared, the agents' turns and their ranks by entity id
    /// (every agent of the world, alive or not, in the order of their ids).
    fn turns(&self, world: &World, channel: usize) -> Option<(Turns, BTreeMap<u32, usize>)> {
        if self.radio.budget() != Budget::PerChannel {
            return None;
        }
        let ChannelKind::Radio { bandwidth } = self.radio.channels()[channel].kind else { return None };
        let mut ids: Vec<u32> = world.humans.iter().filter(|h| h.kind.is_agent()).map(|h| h.id).collect();
        ids.sort_unstable();
        let turns = Turns::new(ids.len(), bandwidth as usize, 0);
        Some((turns, ids.into_iter().enumerate().map(|(rank, id)| (id, rank)).collect()))
    }
}
