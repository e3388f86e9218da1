//! The project's team on the project's kernel, over TCP on loopback: every agent connects and
//! acts every step; the centre knows only what its own agent sensed and the reports it heard;
//! and on the published presets the run comes out near the in-process `rescue run`.

use rescue::run::{RunOptions, System};
use rescue_centre::plan::Planner;
use rescue_kernel::{Kernel, KernelOptions, RunSummary, StepLine};
use rescue_team::{Bandwidth, TeamOptions, TeamRun};
use rescue_world::sim::{City, Params};
use std::time::Duration;

const TEST_CITY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");

fn test_city() -> City {
    City::from_loaded(rescue_world::load(TEST_CITY).unwrap(), Params::default())
}

fn preset(name: &str) -> City {
    let spec = rescue_world::generate::Spec::preset(name).unwrap();
    let g = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
    City::new(g.map, g.scenario, spec.settings(), Params::default())
}

/// How both the team's centre and the in-process one expand goals here: the route search.
/// Over the kernel the PDDL planner's plans came out about 10% worse in score than in process
/// when tried, which docs/planner.md leaves open.
const PLANNER: Planner = Planner::BuiltIn;

/// A kernel of `city` and the team on it, each to the end of the run.
fn play(
    city: City,
    seed: u64,
    steps: u32,
    drop: Option<f64>,
    bandwidth: Bandwidth,
) -> (RunSummary, Vec<StepLine>, TeamRun) {
    let config = rescue_world::map::write::config_of(&city.settings).unwrap();
    let config = config.keys().map(|k| (k.to_string(), config.get(k).unwrap().to_string())).collect();
    // A generous think time, with the step ending once every agent acted: no figure here
    // depends on this machine's speed.
    let mut options = KernelOptions::new(steps, Duration::from_secs(60));
    options.port = 0;
    options.step_when_ready = true;
    options.start_after = Duration::from_secs(120);
    options.radio_drop = drop;
    options.radio_budget = bandwidth.budget();
    let kernel = Kernel::bind(city, config, seed, options).unwrap();
    let team = TeamOptions {
        kernel: kernel.local_addr(),
        connect_timeout: Duration::from_secs(30),
        read_timeout: Duration::from_secs(300),
        bandwidth,
        planner: PLANNER,
    };
    let run = std::thread::spawn(move || {
        let mut lines = Vec::new();
        let summary = kernel.run(|l| lines.push(l.clone()));
        (summary, lines)
    });
    let played = rescue_team::play(&team, &rescue_centre::formulate::builtin_knowledge()).unwrap();
    let (summary, lines) = run.join().unwrap();
    (summary, lines, played)
}

#[test]
fn on_the_test_city_every_agent_connects_and_acts_every_step() {
    let steps = 20;
    let (summary, lines, team) = play(test_city(), 1, steps, None, Bandwidth::Shared);
    assert_eq!(summary.steps, steps);
    assert_eq!(team.agents.len(), 3);
    for a in &team.agents {
        assert_eq!((a.steps, a.actions), (steps, steps), "{a:?}");
    }
    for l in &lines {
        assert_eq!(l.agents, 3, "{l:?}");
        assert_eq!(l.late + l.ignored, 0, "{l:?}");
        if l.time > 3 {
            assert_eq!(l.applied + l.refused, 3, "one action each: {l:?}");
        }
    }
    let hosts: Vec<_> = team.agents.iter().filter(|a| a.hosted_centre).collect();
    assert_eq!(hosts.len(), 1, "one agent hosts the centre");
    let sources = hosts[0].centre_sources.as_ref().unwrap();
    assert!(sources.len() > 1, "the centre heard reports: {sources:?}");
}

#[test]
fn with_every_radio_message_lost_the_centre_knows_only_its_own_agents_senses() {
    let (_, _, team) = play(test_city(), 1, 15, Some(1.0), Bandwidth::Shared);
    let host = team.agents.iter().find(|a| a.hosted_centre).unwrap();
    assert_eq!(host.centre_sources.as_deref(), Some(&[host.id as u32][..]));
}

/// The in-process run of the same city, seed and radio settings.
fn in_process(city: City, seed: u64, steps: u32, bandwidth: Bandwidth) -> (f64, u32, u32) {
    let options = RunOptions { seed, budget: bandwidth.budget(), planner: PLANNER, ..RunOptions::default() };
    let mut system = System::new(city, rescue_centre::formulate::builtin_knowledge(), &options).unwrap();
    let mut last = None;
    for _ in 0..steps {
        last = Some(system.step().unwrap());
    }
    let l = last.unwrap();
    (l.score, l.civilians_alive, l.civilians_saved)
}

/// Within `share` of each other, or of the larger of the two for counts near 0.
fn near(a: f64, b: f64, share: f64) -> bool {
    (a - b).abs() <= share * a.abs().max(b.abs()).max(1.0)
}

/// A whole run of a preset over the kernel against the in-process run. The team's centre
/// learns of the city a step late and its agents learn their plans a step later, over a lossy
/// radio of 1 kB a step, each sender's or shared by all (docs/rcrs.md); with it shared, the
/// team's agents carry out their plans over their own senses where the in-process centre
/// steers them by what it heard. Since a building counts as scouted only once an agent has
/// reported from it or from beside it, the team on Kobe comes out 15 to 23% below the
/// in-process run (docs/rcrs.md), so on this seed the runs agree within 25% on the score and
/// the civilians alive, and the civilians delivered to refuges differ by no more than 5% of
/// the city's civilians.
fn compare(name: &str, bandwidth: Bandwidth) {
    let steps = 300;
    let city = preset(name);
    let civilians = city.scenario.civilians.len() as f64;
    let (score, alive, saved) = in_process(city, 1, steps, bandwidth);
    let (summary, _, _) = play(preset(name), 1, steps, None, bandwidth);
    eprintln!(
        "{name}, {bandwidth:?}, {steps} steps: in process score {score:.3}, {alive} alive, {saved} saved; over the kernel score {:.3}, {} alive, {} saved",
        summary.score, summary.civilians_alive, summary.civilians_saved
    );
    assert!(near(summary.score, score, 0.25), "{name}: score {} against {score}", summary.score);
    assert!(
        near(f64::from(summary.civilians_alive), f64::from(alive), 0.25),
        "{name}: {} alive against {alive}",
        summary.civilians_alive
    );
    assert!(
        f64::from(summary.civilians_saved.abs_diff(saved)) <= 0.05 * civilians,
        "{name}: {} saved against {saved}",
        summary.civilians_saved
    );
}

#[test]
fn on_kobe_the_team_comes_out_near_the_in_process_run() {
    compare("kobe", Bandwidth::PerSender);
}

#[test]
fn on_kobe_with_the_bandwidth_shared_the_team_comes_out_near_the_in_process_run() {
    compare("kobe", Bandwidth::Shared);
}

#[test]
fn on_montreal_the_team_comes_out_near_the_in_process_run() {
    compare("montreal", Bandwidth::PerSender);
}

#[test]
fn on_montreal_with_the_bandwidth_shared_the_team_comes_out_near_the_in_process_run() {
    compare("montreal", Bandwidth::Shared);
}
