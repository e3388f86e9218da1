//! Agents that disconnect and reconnect at random through a run, some before they act in a
//! step and some after: the run goes on to its last step, a reconnecting agent gets an entity
//! of its kind back, and every step's line accounts for every entity sensed (its action came,
//! or its agent left without acting), with exactly the commands the agents sent. 60 steps; 400
//! with `FRAMESCRIPT_LONG=1`.

mod support;

use rescue_kernel::{RunSummary, StepLine};
use rescue_rcrs::{Act, EntityId, EntityUrn};
use std::collections::{BTreeMap, BTreeSet};
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use support::Client;

/// What an agent did, by step: sent its action as an entity, or left without acting.
#[derive(Default)]
struct Log {
    sent: BTreeMap<i32, BTreeSet<EntityId>>,
    /// Actions sent for each step: two for one entity when its agent left after acting and
    /// another took it over in the same step.
    commands: BTreeMap<i32, usize>,
    left: BTreeMap<i32, BTreeSet<EntityId>>,
    /// Left right after acting in a step.
    quit: BTreeMap<i32, BTreeSet<EntityId>>,
    joins: usize,
    refused: usize,
}

/// One agent of kind `urn` (whose entities are `of_kind`): joins, rests every step it is sensed for, and now and then leaves
/// (before or after its action, by its own seeded draws) and joins again after a pause, until
/// the kernel shuts down or stops listening.
fn agent(
    addr: SocketAddr,
    (urn, of_kind): (EntityUrn, Arc<BTreeSet<EntityId>>),
    seed: u64,
    log: Arc<Mutex<Log>>,
    until: Instant,
) -> Result<(), String> {
    let mut rng = splitmix::SplitMix64::new(seed);
    loop {
        if Instant::now() > until {
            return Err(format!("{urn:?}: the run did not end in time"));
        }
        let mut client = match Client::try_join(addr, urn) {
            Ok(Some(c)) => c,
            // The kernel has not yet heard that this agent's last connection closed.
            Ok(None) => {
                log.lock().unwrap().refused += 1;
                std::thread::sleep(Duration::from_millis(10));
                continue;
            }
            // It stopped listening: the run is over.
            Err(_) => return Ok(()),
        };
        if !of_kind.contains(&client.id) {
            return Err(format!("{urn:?}: given entity {}, which is of another kind", client.id));
        }
        log.lock().unwrap().joins += 1;
        loop {
            let time = match client.try_sense() {
                Ok(Some((time, _))) => time,
                Ok(None) => return Ok(()),
                Err(e) => return Err(format!("{urn:?} as {}: {e}", client.id)),
            };
            let leave = rng.below(100);
            if leave < 3 {
                log.lock().unwrap().left.entry(time).or_default().insert(client.id);
                break;
            }
            client.act(time, Act::Rest);
            let mut done = log.lock().unwrap();
            done.sent.entry(time).or_default().insert(client.id);
            *done.commands.entry(time).or_default() += 1;
            if leave < 6 {
                done.quit.entry(time).or_default().insert(client.id);
                break;
            }
        }
        drop(client);
        std::thread::sleep(Duration::from_millis(rng.below(40)));
    }
}

#[test]
fn agents_that_leave_and_come_back_at_random_are_accounted_for_every_step() {
    let steps = if std::env::var_os("FRAMESCRIPT_LONG").is_some() { 400 } else { 60 };
    let spec = rescue_world::generate::Spec::new(60, 140, 10, 12, 7);
    let g = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
    let city = rescue_world::sim::City::new(g.map, g.scenario, spec.settings(), rescue_world::sim::Params::default());
    let kinds: Vec<(EntityUrn, EntityId)> = {
        let world = rescue_world::sim::World::new(&city, 1);
        rescue_kernel::controlled::Controlled::new(&city, &world).entities.iter().map(|e| (e.urn, e.id)).collect()
    };
    let (addr, run) = support::kernel(city, steps, |o| {
        o.think = Duration::from_secs(10);
        o.start_after = Duration::from_secs(5);
    });
    let started = Instant::now();
    let until = started + Duration::from_secs(30) + Duration::from_millis(500) * steps;
    let log = Arc::new(Mutex::new(Log::default()));
    let agents: Vec<_> = kinds
        .iter()
        .enumerate()
        .map(|(i, &(urn, _))| {
            let of_kind = Arc::new(kinds.iter().filter(|k| k.0 == urn).map(|k| k.1).collect());
            let log = log.clone();
            std::thread::spawn(move || agent(addr, (urn, of_kind), 0xc4a2 + i as u64, log, until))
        })
        .collect();
    // The run within a bound: a kernel that stops stepping fails the test rather than hanging it.
    let (done, finished) = std::sync::mpsc::channel();
    std::thread::spawn(move || done.send(run.join()));
    let (summary, lines): (RunSummary, Vec<StepLine>) = finished
        .recv_timeout(until.saturating_duration_since(Instant::now()))
        .expect("the run ended in time")
        .expect("the kernel did not panic");
    for a in agents {
        a.join().unwrap().unwrap();
    }
    let log = log.lock().unwrap();
    let took = started.elapsed();

    assert_eq!(lines.len(), steps as usize, "the run went on to its last step");
    let nothing = BTreeSet::new();
    let mut left_steps = 0;
    for (i, line) in lines.iter().enumerate() {
        assert_eq!(line.time as usize, i + 1);
        let t = line.time as i32;
        let (acted, missing, left): (BTreeSet<_>, BTreeSet<_>, BTreeSet<_>) = (
            line.acted.iter().copied().collect(),
            line.missing.iter().copied().collect(),
            line.left.iter().copied().collect(),
        );
        let sent = log.sent.get(&t).unwrap_or(&nothing);
        let gone = log.left.get(&t).unwrap_or(&nothing);
        // Exactly the actions sent, every one in time (the think time is far beyond any step).
        assert_eq!(&acted, sent, "step {t}: actions taken against those sent: {line:?}");
        assert!(missing.is_empty(), "step {t}: connected agents that did not act: {line:?}");
        // An agent that left without acting: its entity is listed as left, unless another
        // agent took it over in the step and acted.
        for e in gone {
            assert!(left.contains(e) || acted.contains(e), "step {t}: entity {e} left unaccounted: {line:?}");
        }
        // An agent that left right after acting in the step before may have been sensed again.
        let quit = log.quit.get(&(t - 1)).unwrap_or(&nothing);
        let leaving: BTreeSet<EntityId> = gone.union(quit).copied().collect();
        assert!(left.is_subset(&leaving), "step {t}: entities listed as left that no agent left: {line:?}");
        // The step ends once every entity has acted: an agent that took over an entity whose
        // last agent acted in the step may send its own after the end, counted late.
        let commands = log.commands.get(&t).copied().unwrap_or(0);
        let late = lines.get(i + 1).map_or(0, |next| next.late);
        assert_eq!(line.received + late, commands, "step {t}: every command sent was received: {line:?}");
        left_steps += usize::from(!left.is_empty());
    }
    let leaves: usize = log.left.values().map(BTreeSet::len).sum::<usize>();
    assert!(log.joins > kinds.len() + steps as usize / 10, "agents came back: {} joins", log.joins);
    assert!(leaves > 0 && left_steps > 0, "some agents left before acting");
    eprintln!(
        "{} steps in {:.1} s ({:.1} a second) with {} entities: {} joins ({} refused at first: the entity not yet freed), \
         {leaves} left before acting, in {left_steps} steps; {} connections, score {:.2}",
        lines.len(),
        took.as_secs_f64(),
        lines.len() as f64 / took.as_secs_f64(),
        kinds.len(),
        log.joins,
        log.refused,
        summary.connections,
        summary.score
    );
}
