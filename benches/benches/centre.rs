//! The command centre's step (formulate, evaluate, order, assign, plan, dispatch) over whole
//! runs with the built-in rules: the test city, generated cities of the published Kobe and
//! Montreal sizes and of 100,000 buildings, each planned through the PDDL planner (the
//! default) and through the route search. Reports the median, p99 and slowest step against
//! the kernel's one second, and the median of each part; the simulator and the agents'
//! reports, which are not the centre's work, are left out of the times, and so is the setup,
//! the PDDL planner's grounding of the map included, which is reported apart.

use rescue::run::{RunOptions, StepLine, System};
use rescue_centre::formulate::builtin_knowledge;
use rescue_centre::plan::Planner;
use rescue_world::generate::Spec;
use rescue_world::sim::{City, Params};
use std::time::Instant;

fn quantile(v: &mut [u64], q: f64) -> f64 {
    v.sort_unstable();
    rescue_world::stats::quantile(v, q).unwrap_or(0) as f64 / 1e3
}

fn measure(name: &str, city: City, steps: u32) {
    for (planner, how) in [(Planner::default(), "pddl"), (Planner::BuiltIn, "route")] {
        measure_with(name, how, city.clone(), steps, planner);
    }
}

fn measure_with(name: &str, how: &str, city: City, steps: u32, planner: Planner) {
    let buildings = city.map.building_count();
    let start = Instant::now();
    let options = RunOptions { planner, ..RunOptions::default() };
    let mut system = System::new(city, builtin_knowledge(), &options).expect("the rules hold the city");
    let setup = start.elapsed();
    let lines: Vec<StepLine> = (0..steps).map(|_| system.step().expect("a step")).collect();
    let mut total: Vec<u64> = lines.iter().map(|l| l.centre.micros).collect();
    let part = |f: fn(&StepLine) -> u64| quantile(&mut lines.iter().map(f).collect::<Vec<_>>(), 0.5);
    let last = lines.last().expect("steps");
    println!(
        "{name:<9} {how:<5} {buildings:>7} buildings | setup {:>7.0} ms | centre step p50 {:>7.3} p99 {:>7.3} max {:>7.3} ms | parts p50: formulate {:.3}, evaluate {:.3}, assign {:.3}, expand {:.3}, dispatch {:.3} ms | {} goals, {} late",
        setup.as_secs_f64() * 1e3,
        quantile(&mut total, 0.5),
        quantile(&mut total, 0.99),
        quantile(&mut total, 1.0),
        part(|l| l.centre.phases.formulate),
        part(|l| l.centre.phases.evaluate),
        part(|l| l.centre.phases.assign),
        part(|l| l.centre.phases.expand),
        part(|l| l.centre.phases.dispatch),
        last.goals_total,
        system.centre.late_steps(),
    );
}

fn generated(spec: &Spec) -> City {
    let city = rescue_world::generate::GeneratedCity::generate(spec).expect("a city of these counts");
    City::new(city.map, city.scenario, spec.settings(), Params::default())
}

fn main() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/maps/test");
    let options = rescue_world::LoadOptions { scenario: Some("scenario-2017.xml".into()), ..Default::default() };
    let loaded = rescue_world::load_with(dir, &options).expect("the test map");
    measure("test", City::from_loaded(loaded, Params::default()), 300);
    for name in ["kobe", "montreal"] {
        measure(name, generated(&Spec::preset(name).expect("a preset")), 270);
    }
    let big = Spec { fires: 50, ..Spec::new(100_000, 210_000, 20_000, 1_000, 1) };
    measure("100k", generated(&big), 30);
}
