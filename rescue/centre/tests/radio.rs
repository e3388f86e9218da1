//! Radio and the centre's world: drop and corruption rates match their probabilities within
//! 5 sigma over 20,000 messages, no corrupted message is ever delivered (every delivered
//! payload is the one sent), bandwidth and voice limits hold to the byte, and decoding any
//! bytes never panics. The centre's world after a run on the test city: with a perfect radio it
//! knows everything its agents saw, as fresh as they saw it; at 50% loss it knows less, and
//! nothing false (every known value is the truth at the step it was observed).

use proptest::prelude::*;
use rescue_centre::{CentreWorld, Uplink};
use rescue_world::map::{AreaIdx, Point};
use rescue_world::settings::ChannelKind;
use rescue_world::sim::perception::{
    round_to, seen_temperature, HelpCall, Observation, OwnState, SeenBlockade, SeenBuilding, SeenHuman, SeenRoad, Sight,
};
use rescue_world::sim::radio::fit;
use rescue_world::sim::radio::{
    crc32, decode, encode, frame, frame_len, unframe, Budget, ChannelSpec, Message, Noise, Radio, SendError,
};
use rescue_world::sim::{City, HumanKind, Params, Policy, Simulation, World};
use std::collections::BTreeMap;

fn test_city(scenario: &str) -> City {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
    let options = rescue_world::LoadOptions { scenario: Some(scenario.into()), ..Default::default() };
    City::from_loaded(rescue_world::load_with(dir, &options).expect("the test map"), Params::default())
}

fn radio_channel(bandwidth: u32) -> ChannelSpec {
    ChannelSpec { kind: ChannelKind::Radio { bandwidth }, input: Noise::NONE, output: Noise::NONE }
}

/// A payload that names its sender and step, padded to `len` bytes.
fn payload(from: u32, step: u32, len: usize) -> Vec<u8> {
    let mut v = Vec::with_capacity(len);
    v.extend_from_slice(&from.to_le_bytes());
    v.extend_from_slice(&step.to_le_bytes());
    v.extend((0..len.saturating_sub(8)).map(|i| (i as u32 ^ from ^ step) as u8));
    v
}

struct Counts {
    copies: u64,
    dropped: u64,
    corrupted: u64,
    delivered: u64,
}

/// 20 senders, 1000 steps, one message each per step, to one listener, with `noise` set; every
/// delivered payload is checked against what was sent.
fn run_noise(noise: Option<Noise>, channels: Vec<ChannelSpec>, channel: usize, seed: u64) -> Counts {
    let mut radio = Radio::with_channels(channels, seed);
    if let Some(n) = noise {
        radio.set_noise(n);
    }
    let centre = 1_000_000;
    radio.subscribe(centre, channel).unwrap();
    for who in 0..20 {
        radio.place(who, Point { x: 0, y: 0 });
    }
    radio.place(centre, Point { x: 0, y: 0 });
    let mut delivered = 0;
    for step in 0..1000 {
        for from in 0..20u32 {
            radio.send(from, channel, &Message::Raw(payload(from, step, 40))).unwrap();
        }
        for d in radio.deliver(step) {
            assert_eq!(d.to, centre);
            assert_eq!(d.step, step);
            // Never a corrupted message: the payload is exactly the one this sender sent now.
            assert_eq!(d.message, Message::Raw(payload(d.from, step, 40)));
            delivered += 1;
        }
    }
    let t = *radio.total();
    assert_eq!(t.sent, 20_000);
    assert_eq!(t.copies, 20_000);
    assert_eq!(t.copies, t.dropped + t.corrupted + t.delivered);
    assert_eq!(t.delivered, delivered);
    assert_eq!(t.undetected, 0);
    assert_eq!(radio.history().len(), 1000);
    Counts { copies: t.copies, dropped: t.dropped, corrupted: t.corrupted, delivered: t.delivered }
}

/// `k` of `n` is within 5 sigma of a binomial with probability `p`.
fn within_5_sigma(k: u64, n: u64, p: f64) -> bool {
    let (n, k) = (n as f64, k as f64);
    let sd = (n * p * (1.0 - p)).sqrt();
    (k - n * p).abs() <= 5.0 * sd.max(1e-9)
}

#[test]
fn drop_and_corruption_rates_match_their_probabilities() {
    for (seed, p, q) in [(1, 0.0, 0.0), (2, 0.05, 0.1), (3, 0.2, 0.3), (4, 0.5, 0.5), (5, 0.0, 1.0), (6, 1.0, 0.0)] {
        let c = run_noise(Some(Noise { drop: p, corrupt: q }), vec![radio_channel(1024)], 0, seed);
        assert!(within_5_sigma(c.dropped, c.copies, p), "p {p}: dropped {} of {}", c.dropped, c.copies);
        let arrived = c.copies - c.dropped;
        assert!(within_5_sigma(c.corrupted, arrived, q), "q {q}: corrupted {} of {arrived}", c.corrupted);
        if p == 0.0 {
            assert_eq!(c.dropped, 0);
        }
        if q == 0.0 {
            assert_eq!(c.corrupted, 0);
        }
        if q == 1.0 || p == 1.0 {
            assert_eq!(c.delivered, 0, "nothing corrupted is believed");
        }
    }
}

#[test]
fn the_configs_noise_is_read_as_rcrs_means_it() {
    // comms-05-medium: radio channel 1 loses 10% (input failure) and wipes 5% (output
    // dropout); voice channel 0 wipes 10% (input dropout).
    let city = test_city("scenario.xml");
    let radio = Radio::new(&city.settings, 0);
    let ch = radio.channels();
    assert_eq!(ch.len(), 4);
    assert_eq!(ch[1].kind, ChannelKind::Radio { bandwidth: 1024 });
    assert_eq!((ch[1].input, ch[1].output), (Noise { drop: 0.1, corrupt: 0.0 }, Noise { drop: 0.0, corrupt: 0.05 }));
    assert_eq!(ch[0].input, Noise { drop: 0.0, corrupt: 0.1 });
    assert_eq!(radio.first_radio_channel(), Some(1));
    let c = run_noise(None, ch.to_vec(), 1, 9);
    assert!(within_5_sigma(c.dropped, c.copies, 0.1), "dropped {}", c.dropped);
    assert!(within_5_sigma(c.corrupted, c.copies - c.dropped, 0.05), "corrupted {}", c.corrupted);
    let c = run_noise(None, ch.to_vec(), 0, 10);
    assert_eq!(c.dropped, 0);
    assert!(within_5_sigma(c.corrupted, c.copies, 0.1), "voice corrupted {}", c.corrupted);
    // Without channels in the config: comms-05-medium's first two.
    let default = Radio::new(&rescue_world::Settings::default(), 0);
    assert_eq!(default.channels(), &ch[..2]);
}

#[test]
fn more_loss_drops_a_superset() {
    let dropped_at = |p: f64| {
        let mut radio = Radio::with_channels(vec![radio_channel(1024)], 77);
        radio.set_noise(Noise { drop: p, corrupt: 0.0 });
        radio.subscribe(99, 0).unwrap();
        let mut lost = Vec::new();
        for step in 0..200 {
            for from in 0..5u32 {
                radio.send(from, 0, &Message::Raw(payload(from, step, 10))).unwrap();
            }
            let got: Vec<u32> = radio.deliver(step).iter().map(|d| d.from).collect();
            lost.extend((0..5u32).filter(|f| !got.contains(f)).map(|f| (step, f)));
        }
        lost
    };
    let (a, b) = (dropped_at(0.2), dropped_at(0.4));
    assert!(a.len() < b.len() && a.iter().all(|x| b.contains(x)));
}

#[test]
fn bandwidth_holds_to_the_byte() {
    let raw = |n: usize| Message::Raw(vec![0xAB; n]);
    assert_eq!(frame_len(&raw(95)), 101);
    assert_eq!(frame_len(&raw(8)), 14);
    assert_eq!(frame_len(&raw(0)), 6);
    for budget in [Budget::PerSender, Budget::PerChannel] {
        let mut radio = Radio::with_channels(vec![radio_channel(1024)], 1);
        radio.set_budget(budget);
        radio.subscribe(7, 0).unwrap();
        for step in 0..3 {
            for _ in 0..10 {
                assert_eq!(radio.send(1, 0, &raw(95)), Ok(101));
            }
            assert_eq!(radio.room(1, 0), 14);
            assert_eq!(radio.send(1, 0, &raw(95)), Err(SendError::OverBandwidth { size: 101, left: 14 }));
            assert_eq!(radio.send(1, 0, &raw(8)), Ok(14));
            assert_eq!(radio.send(1, 0, &raw(0)), Err(SendError::OverBandwidth { size: 6, left: 0 }));
            // Another sender: a budget of its own, or none left on the shared channel.
            let other = radio.send(2, 0, &raw(95));
            match budget {
                Budget::PerSender => assert_eq!(other, Ok(101)),
                Budget::PerChannel => assert_eq!(other, Err(SendError::OverBandwidth { size: 101, left: 0 })),
            }
            let delivered = radio.deliver(step);
            let s = radio.last_step();
            let extra = u64::from(budget == Budget::PerSender);
            assert_eq!((s.sent, s.over_bandwidth), (11 + extra, 2 + (1 - extra)));
            assert_eq!(s.bytes_sent, 1024 + 101 * extra);
            assert_eq!(delivered.len() as u64, 11 + extra);
            assert_eq!(s.bytes_delivered, s.bytes_sent);
            assert_eq!(radio.room(1, 0), 1024, "the budget is per step");
        }
        assert_eq!(radio.total().over_bandwidth, 3 * (2 + u64::from(budget == Budget::PerChannel)));
    }
}

#[test]
fn voice_has_a_range_a_size_and_a_count() {
    let voice = ChannelSpec {
        kind: ChannelKind::Voice { range: 30_000, message_size: 256, messages_max: 1 },
        input: Noise::NONE,
        output: Noise::NONE,
    };
    let mut radio = Radio::with_channels(vec![voice], 1);
    assert_eq!(radio.send(1, 0, &Message::Raw(vec![1])), Err(SendError::Unplaced));
    for (who, x) in [(1, 0), (2, 30_000), (3, 30_001), (4, -10)] {
        radio.place(who, Point { x, y: 0 });
        radio.subscribe(who, 0).unwrap();
    }
    let big = Message::Raw(vec![0; 251]);
    assert_eq!(frame_len(&big), 258);
    assert_eq!(radio.send(1, 0, &big), Err(SendError::Oversize { size: 258, max: 256 }));
    let fits = Message::Raw(vec![0; 249]);
    assert_eq!(radio.send(1, 0, &fits), Ok(256));
    assert_eq!(radio.send(1, 0, &fits), Err(SendError::TooMany { max: 1 }));
    assert_eq!(radio.room(1, 0), 0);
    let heard: Vec<u32> = radio.deliver(0).iter().map(|d| d.to).collect();
    assert_eq!(heard, vec![2, 4], "within 30 m, not the speaker");
    assert_eq!(radio.last_step().over_bandwidth, 2);
}

#[test]
fn a_report_survives_the_round_trip_and_damage_is_detected() {
    let sim = Simulation::new(test_city("scenario-2017.xml"), 4);
    let sight = Sight::new(sim.city());
    let scene = sight.scene(sim.city(), sim.world());
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    for (i, h) in sim.world().humans.iter().enumerate().filter(|(_, h)| h.kind.is_agent()) {
        let m = Message::Report(scene.human(i));
        assert_eq!(decode(&encode(&m)), Ok(m.clone()), "agent {}", h.id);
        let f = frame(&m);
        assert_eq!(unframe(&f), Ok(m.clone()));
        // Every one- and two-bit error of the frame is caught.
        let bits = f.len() * 8;
        for a in 0..bits {
            let mut g = f.clone();
            g[a / 8] ^= 1 << (a % 8);
            assert!(unframe(&g).is_err());
            for b in (a + 1..bits).step_by(7) {
                let mut g2 = g.clone();
                g2[b / 8] ^= 1 << (b % 8);
                assert!(unframe(&g2).is_err());
            }
        }
    }
}

#[test]
fn fitting_keeps_the_own_state_and_the_urgent_first() {
    let sim = Simulation::new(test_city("scenario-2017.xml"), 4);
    let sight = Sight::new(sim.city());
    let scene = sight.scene(sim.city(), sim.world());
    let i = sim.world().humans.iter().position(|h| h.kind.is_agent()).unwrap();
    let obs = scene.human(i);
    let full = frame_len(&Message::Report(obs.clone()));
    assert_eq!(rescue_world::sim::radio::report_frame_len(&obs), full);
    assert_eq!(fit(&obs, full), (obs.clone(), 0));
    let base = frame_len(&Message::Report(Observation { own: obs.own, ..Observation::empty(obs.time, obs.from) }));
    let (alone, _) = fit(&obs, base - 1);
    assert!(frame_len(&Message::Report(alone)) > base - 1, "below the own state it cannot fit: refused when sent");
    for room in (base..full).step_by(5) {
        let (small, left_out) = fit(&obs, room);
        assert!(frame_len(&Message::Report(small.clone())) <= room, "room {room}");
        assert!(left_out > 0);
        assert_eq!(small.own, obs.own);
        let entries = |o: &Observation| o.buildings.len() + o.roads.len() + o.humans.len() + o.calls.len();
        assert_eq!(entries(&small) + left_out, entries(&obs));
        assert!(small.buildings.iter().all(|b| obs.buildings.contains(b)));
        assert!(small.roads.iter().all(|r| obs.roads.contains(r)));
    }
}

fn observation() -> impl Strategy<Value = Observation> {
    let kind = prop_oneof![
        Just(HumanKind::Civilian),
        Just(HumanKind::FireBrigade),
        Just(HumanKind::PoliceForce),
        Just(HumanKind::AmbulanceTeam)
    ];
    let own = (any::<[u32; 7]>(), kind.clone(), proptest::option::of(any::<u32>())).prop_map(|(v, kind, carrying)| {
        OwnState {
            id: v[0],
            kind,
            area: AreaIdx(v[1]),
            hp: v[2],
            damage: v[3],
            buriedness: v[4],
            stamina: v[5],
            water: v[6],
            carrying,
        }
    });
    let building =
        (any::<u32>(), 0u8..=8, any::<u32>(), 0u8..=100).prop_map(|(a, fieryness, temperature, brokenness)| {
            SeenBuilding { area: AreaIdx(a), fieryness, temperature, brokenness }
        });
    let blockade =
        any::<(u32, u32, i32, i32)>().prop_map(|(id, repair_cost, x, y)| SeenBlockade { id, repair_cost, x, y });
    let road = (any::<u32>(), proptest::collection::vec(blockade, 0..4))
        .prop_map(|(a, blockades)| SeenRoad { area: AreaIdx(a), blockades });
    let human = (any::<[u32; 5]>(), kind, proptest::option::of(any::<u32>())).prop_map(|(v, kind, carried_by)| {
        SeenHuman { id: v[0], kind, area: AreaIdx(v[1]), carried_by, hp: v[2], damage: v[3], buriedness: v[4] }
    });
    (
        any::<(u32, u32)>(),
        proptest::option::of(own),
        proptest::collection::vec(building, 0..6),
        proptest::collection::vec(road, 0..6),
        proptest::collection::vec(human, 0..6),
        proptest::collection::vec(any::<u32>().prop_map(|civilian| HelpCall { civilian }), 0..3),
    )
        .prop_map(|((time, from), own, buildings, roads, humans, calls)| Observation {
            time,
            from: AreaIdx(from),
            own,
            buildings,
            roads,
            humans,
            calls,
        })
}

proptest! {
    #[test]
    fn any_observation_round_trips(o in observation()) {
        let m = Message::Report(o);
        prop_assert_eq!(decode(&encode(&m)), Ok(m.clone()));
        prop_assert_eq!(unframe(&frame(&m)), Ok(m));
    }

    #[test]
    fn decoding_any_bytes_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let _ = decode(&bytes);
        let _ = unframe(&bytes);
        // The same bytes with a valid checksum reach the decoder itself.
        let mut framed = bytes.clone();
        framed.extend_from_slice(&crc32(&bytes).to_le_bytes());
        let _ = unframe(&framed);
    }

    #[test]
    fn damaged_reports_never_decode_wrongly(o in observation(), flips in proptest::collection::vec(any::<u16>(), 1..4)) {
        let m = Message::Report(o);
        let mut f = frame(&m);
        let bits = f.len() * 8;
        let mut chosen: Vec<usize> = flips.iter().map(|&b| usize::from(b) % bits).collect();
        chosen.sort_unstable();
        chosen.dedup();
        for b in chosen {
            f[b / 8] ^= 1 << (b % 8);
        }
        // At most 3 distinct bits: CRC-32 catches them all.
        prop_assert!(unframe(&f).is_err());
        let _ = decode(&f[..f.len() - 4]);
    }
}

// ---------------------------------------------------------------------------------------------
// The centre's world

/// A run with the built-in policy, reporting every step; gives the centre's knowledge, the
/// worlds of every step, what every agent saw last of each entity, and the run's digests.
struct Run {
    uplink: Uplink,
    worlds: Vec<World>,
    /// Per area, and per human id, the last step any agent saw it at.
    last_seen_area: BTreeMap<AreaIdx, u32>,
    last_seen_human: BTreeMap<u32, u32>,
    digests: Vec<u64>,
    city: City,
}

fn run(noise: Noise, steps: u32, with_uplink: bool) -> Run {
    let mut sim = Simulation::new(test_city("scenario-2017.xml"), 6);
    let mut uplink = Uplink::new(sim.city(), 42);
    uplink.radio.set_noise(noise);
    let sight = Sight::new(sim.city());
    let (mut worlds, mut digests) = (Vec::new(), Vec::new());
    let (mut last_seen_area, mut last_seen_human) = (BTreeMap::new(), BTreeMap::new());
    for _ in 0..steps {
        let (city, world) = (sim.city(), sim.world());
        if with_uplink {
            uplink.step(city, world);
            let scene = sight.scene(city, world);
            for (i, h) in world.humans.iter().enumerate().filter(|(_, h)| h.kind.is_agent() && h.alive()) {
                let obs = scene.human(i);
                for a in obs.buildings.iter().map(|b| b.area).chain(obs.roads.iter().map(|r| r.area)) {
                    last_seen_area.insert(a, world.time);
                }
                for s in &obs.humans {
                    last_seen_human.insert(s.id, world.time);
                }
                last_seen_human.insert(h.id, world.time);
            }
        }
        worlds.push(world.clone());
        digests.push(world.digest());
        let commands = Policy.commands(sim.city(), sim.world());
        sim.step(&commands);
    }
    Run { uplink, worlds, last_seen_area, last_seen_human, digests, city: sim.city().clone() }
}

/// Every value the centre holds is the truth at the step it was observed, as perception shows it.
fn check_nothing_false(r: &Run) -> usize {
    let (city, c) = (&r.city, &r.uplink.centre);
    let mut checked = 0;
    for (a, k) in c.buildings() {
        let truth = r.worlds[k.known_at as usize].building(city.slot(a).unwrap());
        assert_eq!(k.value.fieryness, truth.fieryness, "building {} at {}", a.0, k.known_at);
        assert_eq!(k.value.brokenness, truth.brokenness);
        assert_eq!(k.value.temperature, seen_temperature(truth.temperature));
        checked += 1;
    }
    for (a, k) in c.roads() {
        let truth: Vec<SeenBlockade> = r.worlds[k.known_at as usize]
            .blockades
            .iter()
            .filter(|b| b.road == a && b.repair_cost > 0)
            .map(|b| SeenBlockade { id: b.id, repair_cost: b.repair_cost, x: b.position.x, y: b.position.y })
            .collect();
        assert_eq!(k.value.blockades, truth, "road {} at {}", a.0, k.known_at);
        checked += 1;
    }
    let p = &city.settings.perception;
    for (id, k) in c.humans() {
        let w = &r.worlds[k.known_at as usize];
        let truth = w.humans.iter().find(|h| h.id == id).expect("a real human");
        let v = &k.value;
        assert_eq!((v.kind, v.area, v.buriedness), (truth.kind, truth.area, truth.buriedness), "human {id}");
        let carrier = truth.carried_by.map(|c| w.humans[c as usize].id);
        if v.exact {
            assert_eq!((v.hp, v.damage), (truth.hp, truth.damage));
        } else {
            assert_eq!(
                (v.hp, v.damage),
                (round_to(truth.hp, p.hp_precision), round_to(truth.damage, p.damage_precision))
            );
            assert_eq!(v.carried_by, carrier);
        }
        checked += 1;
    }
    for (id, k) in c.agents() {
        let truth = r.worlds[k.known_at as usize].humans.iter().find(|h| h.id == id).unwrap();
        assert_eq!(
            (k.value.area, k.value.hp, k.value.damage, k.value.water),
            (truth.area, truth.hp, truth.damage, truth.water)
        );
        assert_eq!(k.by, id, "an agent's state comes from itself");
        checked += 1;
    }
    for (id, k) in c.calls() {
        let truth = r.worlds[k.known_at as usize].humans.iter().find(|h| h.id == id).unwrap();
        assert!(truth.kind == HumanKind::Civilian && truth.buriedness > 0, "call of {id}");
    }
    checked
}

/// Entries as fresh as the agents' last sight of them.
fn fresh(r: &Run) -> usize {
    let c = &r.uplink.centre;
    let areas = r
        .last_seen_area
        .iter()
        .filter(|(&a, &t)| c.building(a).map(|k| k.known_at).or(c.road(a).map(|k| k.known_at)) == Some(t));
    let humans = r.last_seen_human.iter().filter(|(&id, &t)| c.human(id).map(|k| k.known_at) == Some(t));
    areas.count() + humans.count()
}

#[test]
fn with_a_perfect_radio_the_centre_knows_what_its_agents_saw() {
    let r = run(Noise::NONE, 60, true);
    let (c, s) = (&r.uplink.centre, r.uplink.stats);
    assert_eq!(r.uplink.channel, Some(1));
    assert_eq!((s.refused, s.trimmed), (0, 0), "the test city's reports fit 1024 bytes");
    assert_eq!(s.merged, s.reports);
    assert_eq!(r.uplink.radio.total().delivered, s.reports);
    // Everything seen is known, as of the last time it was seen.
    assert_eq!(fresh(&r), r.last_seen_area.len() + r.last_seen_human.len());
    let known_areas = c.buildings().count() + c.roads().count();
    assert_eq!(known_areas, r.last_seen_area.len());
    assert_eq!(c.unknown_buildings().len() + c.unknown_roads().len() + known_areas, r.city.map.areas().len());
    assert!(check_nothing_false(&r) > 0);
    // The queries a goal reasoner asks.
    let last = r.worlds.last().unwrap();
    assert_eq!(c.agents().count(), last.humans.iter().filter(|h| h.kind.is_agent()).count());
    for (id, k) in c.agents() {
        assert_eq!(k.known_at, last.time, "agent {id} reported at the last step");
    }
    assert!(c.fires().iter().all(|&a| c.building(a).is_some()));
    assert!(!c.roads_with_debris().is_empty());
    let blocked = c.blocked_roads(&r.city);
    assert!(blocked.iter().all(|a| c.roads_with_debris().contains(a)));
    for id in c.buried() {
        assert!(c.human(id).unwrap().value.buriedness > 0);
    }
    // Mirroring: the entries of the last merge, and all of them before anything.
    assert_eq!(c.changed_since(0).count(), c.entities().count());
    let latest = c.changed_since(c.revision() - 1).count();
    assert!(latest > 0 && latest < c.entities().count());
}

#[test]
fn at_half_loss_the_centre_knows_less_and_nothing_false() {
    let perfect = run(Noise::NONE, 60, true);
    let lossy = run(Noise { drop: 0.5, corrupt: 0.2 }, 60, true);
    let t = lossy.uplink.radio.total();
    assert!(within_5_sigma(t.dropped, t.copies, 0.5), "{t:?}");
    assert!(t.corrupted > 0 && t.undetected == 0);
    assert_eq!(lossy.uplink.stats.merged, t.delivered);
    assert!(fresh(&lossy) < fresh(&perfect), "{} vs {}", fresh(&lossy), fresh(&perfect));
    let known = |r: &Run| r.uplink.centre.entities().count();
    assert!(known(&lossy) <= known(&perfect));
    assert!(check_nothing_false(&lossy) > 0);
    // Talking changes nothing in the world: the same digests with and without reports.
    let silent = run(Noise::NONE, 60, false);
    assert_eq!(silent.digests, lossy.digests);
    assert_eq!(silent.digests, perfect.digests);
    // And the whole loop is deterministic.
    let again = run(Noise { drop: 0.5, corrupt: 0.2 }, 60, true);
    assert_eq!(again.uplink.centre, lossy.uplink.centre);
}

#[test]
fn newer_wins_and_exact_beats_rounded() {
    let city = test_city("scenario.xml");
    let mut c = CentreWorld::new(&city);
    let road = city.map.roads().next().unwrap().0;
    let building = city.map.buildings().next().unwrap().0;
    let seen = |t: u32, fieryness: u8, hp: u32| {
        let mut o = Observation::empty(t, road);
        o.buildings.push(SeenBuilding { area: building, fieryness, temperature: 20, brokenness: 0 });
        o.humans.push(SeenHuman {
            id: 5000,
            kind: HumanKind::Civilian,
            area: road,
            carried_by: None,
            hp,
            damage: 0,
            buriedness: 0,
        });
        o
    };
    c.merge(1, &seen(5, 2, 9000));
    c.merge(2, &seen(3, 1, 8000)); // late: ignored
    assert_eq!((c.building(building).unwrap().value.fieryness, c.building(building).unwrap().known_at), (2, 5));
    assert_eq!(c.human(5000).unwrap().value.hp, 9000);
    // The same step, exactly: the human's own report wins.
    let mut own = Observation::empty(5, road);
    own.own = Some(OwnState {
        id: 5000,
        kind: HumanKind::Civilian,
        area: road,
        hp: 9_123,
        damage: 1,
        buriedness: 0,
        stamina: 10_000,
        water: 0,
        carrying: None,
    });
    c.merge(5000, &own);
    let h = c.human(5000).unwrap();
    assert_eq!((h.value.hp, h.value.exact, h.by), (9_123, true, 5000));
    c.merge(1, &seen(5, 2, 9000)); // rounded, same step: does not undo it
    assert_eq!(c.human(5000).unwrap().value.hp, 9_123);
    // Areas the map does not have, or of the wrong kind, are not believed.
    let mut bad = Observation::empty(9, road);
    bad.buildings.push(SeenBuilding { area: road, fieryness: 3, temperature: 900, brokenness: 0 });
    bad.buildings.push(SeenBuilding { area: AreaIdx(1_000_000), fieryness: 3, temperature: 900, brokenness: 0 });
    bad.roads.push(SeenRoad { area: building, blockades: Vec::new() });
    c.merge(1, &bad);
    assert_eq!(c.rejected(), 3);
    assert!(c.building(road).is_none() && c.road(building).is_none());
}

#[test]
fn buried_civilians_and_fires_reach_the_centre() {
    let sim = Simulation::new(test_city("scenario-2017.xml"), 6);
    let city = sim.city();
    let mut world = sim.world().clone();
    let ambulance = world.humans.iter().position(|h| h.kind == HumanKind::AmbulanceTeam).unwrap();
    let brigade = world.humans.iter().position(|h| h.kind == HumanKind::FireBrigade).unwrap();
    let civilians: Vec<usize> =
        (0..world.humans.len()).filter(|&i| world.humans[i].kind == HumanKind::Civilian).collect();
    let shelter = world.humans[civilians[0]].area;
    for &c in &civilians {
        world.humans[c].buriedness = 30;
    }
    world.humans[ambulance].area = shelter;
    // A fire in the fire brigade's sight.
    let fire = Sight::new(city).scene(city, &world).human(brigade).buildings[0].area;
    let slot = city.slot(fire).unwrap() as usize;
    (world.buildings[slot].fieryness, world.buildings[slot].temperature) = (2, 300.0);
    let mut uplink = Uplink::new(city, 3);
    uplink.radio.set_noise(Noise::NONE);
    for t in 0..40 {
        world.time = t;
        uplink.step(city, &world);
    }
    let c = &uplink.centre;
    let ids: Vec<u32> = civilians.iter().map(|&i| world.humans[i].id).collect();
    assert_eq!(c.buried(), ids, "the ambulance in their building sees them all");
    assert!(ids.iter().all(|id| c.civilians_in_need(city).contains(id)));
    assert!(c.calls().count() > 0, "and someone hears their calls");
    assert!(c.calls().all(|(id, _)| ids.contains(&id)));
    assert_eq!(c.fires(), vec![fire]);
    assert_eq!(c.building(fire).unwrap().value.temperature, 300);
}
