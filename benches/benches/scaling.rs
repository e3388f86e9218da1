//! The centre's step from the Kobe preset's size to 100,000 buildings, with the PDDL planner in
//! the loop: for each city the step's p50, p99 and slowest against the kernel's one second,
//! the steps over it, and each phase's median and p99, so that what grows with the city shows.
//! The centre's step only: the simulator and the agents' reports are left out, and so is the
//! setup (the grounding of the map), reported apart.
//!
//! `SCALING_STEPS` (default 300) sets the steps per city; `SCALING_LARGEST` (buildings,
//! default 100000) leaves out the larger cities; `SCALING_ROUTE=1` plans with the route
//! search instead.

use rescue::run::{RunOptions, StepLine, System};
use rescue_centre::formulate::builtin_knowledge;
use rescue_centre::plan::Planner;
use rescue_world::generate::Spec;
use rescue_world::sim::{City, Params};
use std::time::Instant;

fn env_number(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn ms(v: &mut [u64], q: f64) -> f64 {
    v.sort_unstable();
    rescue_world::stats::quantile(v, q).unwrap_or(0) as f64 / 1e3
}

fn main() {
    let steps = env_number("SCALING_STEPS", 300) as u32;
    let largest = env_number("SCALING_LARGEST", 100_000) as usize;
    let planner = if std::env::var_os("SCALING_ROUTE").is_some() { Planner::BuiltIn } else { Planner::default() };
    let mut cities: Vec<(String, Spec)> =
        ["kobe", "montreal"].iter().map(|&p| (p.to_string(), Spec::preset(p).expect("a preset"))).collect();
    cities.extend(framescript_benches::scaled_cities());
    println!(
        "{:<9} {:>9} {:>6} {:>9} {:>9} {:>9} {:>9} {:>5}  phases p50 / p99 ms: formulate, evaluate, assign, expand, dispatch",
        "city", "buildings", "steps", "setup s", "p50 ms", "p99 ms", "max ms", "late"
    );
    for (name, spec) in cities {
        let generated = rescue_world::generate::GeneratedCity::generate(&spec).expect("a city of these counts");
        let city = City::new(generated.map, generated.scenario, spec.settings(), Params::default());
        let buildings = city.map.building_count();
        if buildings > largest {
            break;
        }
        let start = Instant::now();
        let options = RunOptions { planner: planner.clone(), ..RunOptions::default() };
        let mut system = System::new(city, builtin_knowledge(), &options).expect("the rules hold the city");
        let setup = start.elapsed().as_secs_f64();
        let lines: Vec<StepLine> = (0..steps).map(|_| system.step().expect("a step")).collect();
        let mut total: Vec<u64> = lines.iter().map(|l| l.centre.micros).collect();
        let part = |f: fn(&StepLine) -> u64| {
            let mut v: Vec<u64> = lines.iter().map(f).collect();
            format!("{:.1}/{:.1}", ms(&mut v, 0.5), ms(&mut v, 0.99))
        };
        println!(
            "{name:<9} {buildings:>9} {steps:>6} {setup:>9.1} {:>9.2} {:>9.2} {:>9.2} {:>5}  {}, {}, {}, {}, {}",
            ms(&mut total, 0.5),
            ms(&mut total, 0.99),
            ms(&mut total, 1.0),
            system.centre.late_steps(),
            part(|l| l.centre.phases.formulate),
            part(|l| l.centre.phases.evaluate),
            part(|l| l.centre.phases.assign),
            part(|l| l.centre.phases.expand),
            part(|l| l.centre.phases.dispatch),
        );
    }
}
