//! Simulator steps per second: the test city, and generated cities of the published Kobe and
//! Montreal sizes and of 100,000 buildings, each run with the built-in policy. Reports the
//! median and the slowest step, the simulation alone (fire, health, commands) and the policy
//! that chooses the commands, separately.

use rescue_world::generate::Spec;
use rescue_world::sim::{City, Params, Policy, Simulation};
use std::time::{Duration, Instant};

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn measure(name: &str, city: City, steps: u32) {
    let (buildings, roads, humans) = (city.map.building_count(), city.map.road_count(), city.scenario.civilians.len());
    let start = Instant::now();
    let mut sim = Simulation::new(city, 1);
    let setup = start.elapsed();
    let (mut simulate, mut choose) = (Vec::new(), Vec::new());
    for _ in 0..steps {
        let t0 = Instant::now();
        let commands = Policy.commands(sim.city(), sim.world());
        let t1 = Instant::now();
        sim.step(&commands);
        choose.push(t1 - t0);
        simulate.push(t1.elapsed());
    }
    let max = simulate.iter().max().copied().unwrap_or_default();
    let med = median(simulate.clone());
    println!(
        "{name:<10} {buildings:>7} buildings {roads:>7} roads {humans:>5} civilians | setup {:>8.1} ms | step median {:>9.1} µs ({:>7.0} steps/s), max {:>9.1} µs | policy median {:>9.1} µs | history {:>6.1} MB",
        setup.as_secs_f64() * 1e3,
        med.as_secs_f64() * 1e6,
        1.0 / med.as_secs_f64().max(1e-9),
        max.as_secs_f64() * 1e6,
        median(choose).as_secs_f64() * 1e6,
        sim.history().bytes() as f64 / 1e6,
    );
}

/// A generated city as the simulator's.
fn generated(spec: &Spec) -> City {
    let city = rescue_world::generate::GeneratedCity::generate(spec).expect("a city of these counts");
    City::new(city.map, city.scenario, spec.settings(), Params::default())
}

fn main() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/maps/test");
    let loaded = rescue_world::load(dir).expect("the test map");
    measure("test", City::from_loaded(loaded, Params::default()), 300);
    for name in ["kobe", "montreal"] {
        measure(name, generated(&Spec::preset(name).expect("a preset")), 270);
    }
    let big = Spec { fires: 50, ..Spec::new(100_000, 210_000, 20_000, 1_000, 1) };
    measure("100k", generated(&big), 30);
}
