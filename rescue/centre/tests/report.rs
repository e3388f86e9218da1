//! Reports on a channel whose bandwidth all its senders share: the turns never put more on a
//! step than the channel holds and give every reporter its turn; a reporter leads with what it
//! has not told and tells again what changed or grew old; and on Kobe's preset, with the
//! bandwidth shared, the radio refuses no report and the centre hears from every agent.

use proptest::prelude::*;
use rescue_centre::report::{Reporter, Turns, MIN_REPORT, RETELL_AFTER};
use rescue_centre::Uplink;
use rescue_world::sim::perception::{Observation, Sight};
use rescue_world::sim::radio::{report_frame_len, Budget, Noise};
use rescue_world::sim::{City, Params, Policy, Simulation};

proptest! {
    #[test]
    fn turns_fit_the_channel_and_give_every_reporter_its_turn(
        reporters in 1usize..300,
        bytes in 64usize..5000,
        overhead in 0usize..12,
    ) {
        let turns = Turns::new(reporters, bytes, overhead);
        prop_assert!(turns.every >= 1);
        for t in 0..turns.every * 2 {
            let now = (0..reporters).filter(|&r| turns.reports_at(r, t)).count();
            prop_assert!(now * (turns.room + overhead) <= bytes, "{now} reports of {} at step {t}", turns.room);
        }
        for r in 0..reporters {
            let turns_taken = (0..turns.every).filter(|&t| turns.reports_at(r, t)).count();
            prop_assert_eq!(turns_taken, 1, "one turn in every {} steps", turns.every);
        }
        // Fewer turns would leave a report less than MIN_REPORT (unless every reporter has a
        // step of its own already).
        if turns.every > 1 {
            let fewer = bytes / reporters.div_ceil(turns.every as usize - 1);
            prop_assert!(fewer < MIN_REPORT + overhead);
        }
    }
}

fn test_city() -> City {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
    let options = rescue_world::LoadOptions { scenario: Some("scenario-2017.xml".into()), ..Default::default() };
    City::from_loaded(rescue_world::load_with(dir, &options).expect("the test map"), Params::default())
}

fn entries(o: &Observation) -> usize {
    o.buildings.len() + o.roads.len() + o.humans.len() + o.calls.len()
}

#[test]
fn a_reporter_leads_with_what_it_has_not_told() {
    let sim = Simulation::new(test_city(), 4);
    let sight = Sight::new(sim.city());
    let scene = sight.scene(sim.city(), sim.world());
    let i = sim.world().humans.iter().position(|h| h.kind.is_agent()).unwrap();
    let mut obs = scene.human(i);
    assert!(entries(&obs) > 4, "an agent that sees something");
    let mut reporter = Reporter::default();
    // All of it, in small reports (each with room for the largest entry alone): each holds
    // entries not told before, until none is left.
    let own = Observation { own: obs.own, ..Observation::empty(obs.time, obs.from) };
    let alone = |o: Observation| report_frame_len(&o);
    let largest = (obs.buildings.iter().map(|b| alone(Observation { buildings: vec![*b], ..own.clone() })))
        .chain(obs.roads.iter().map(|r| alone(Observation { roads: vec![r.clone()], ..own.clone() })))
        .chain(obs.humans.iter().map(|h| alone(Observation { humans: vec![*h], ..own.clone() })))
        .max()
        .unwrap();
    let room = largest + 8;
    assert!(room < report_frame_len(&obs), "more than one report's worth");
    let mut told = 0;
    loop {
        let (report, _) = reporter.report(&obs, room);
        assert_eq!(report.own, obs.own, "the own state always");
        assert!(report_frame_len(&report) <= room);
        if entries(&report) == 0 {
            break;
        }
        told += entries(&report);
    }
    assert_eq!(told, entries(&obs), "each entry told once");
    // What changed is told again, alone.
    let b = obs.buildings[0].area;
    obs.buildings[0].brokenness = obs.buildings[0].brokenness.wrapping_add(1);
    let (report, _) = reporter.report(&obs, 1 << 16);
    assert_eq!(report.buildings.iter().map(|x| x.area).collect::<Vec<_>>(), vec![b]);
    assert_eq!(entries(&report), 1);
    // And everything again once it grew old.
    obs.time += RETELL_AFTER;
    let (report, left_out) = reporter.report(&obs, 1 << 16);
    assert_eq!((entries(&report), left_out), (entries(&obs), 0));
}

#[test]
fn on_kobe_with_the_bandwidth_shared_no_report_is_refused_and_the_centre_hears_every_agent() {
    let spec = rescue_world::generate::Spec::preset("kobe").unwrap();
    let g = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
    let city = City::new(g.map, g.scenario, spec.settings(), Params::default());
    let mut sim = Simulation::new(city, 1);
    let mut uplink = Uplink::new(sim.city(), 1);
    uplink.radio.set_noise(Noise::NONE);
    uplink.radio.set_budget(Budget::PerChannel);
    let agents: Vec<u32> = sim.world().humans.iter().filter(|h| h.kind.is_agent()).map(|h| h.id).collect();
    assert!(agents.len() > 80);
    for _ in 0..20 {
        uplink.step(sim.city(), sim.world());
        let commands = Policy.commands(sim.city(), sim.world());
        sim.step(&commands);
    }
    assert_eq!(uplink.stats.refused, 0, "{:?}", uplink.stats);
    assert_eq!(uplink.radio.total().over_bandwidth, 0);
    let heard: Vec<u32> = agents.iter().copied().filter(|&id| uplink.centre.agent(id).is_some()).collect();
    let alive = sim.world().humans.iter().filter(|h| h.kind.is_agent() && h.alive()).count();
    assert!(heard.len() >= alive.min(agents.len()), "heard {} of {} agents", heard.len(), agents.len());
}
