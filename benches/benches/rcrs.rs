//! The competition's protocol under load: `rescue kernel` and `rescue team` over loopback, on
//! generated cities of the published Kobe and Montreal sizes and of 20,000 buildings, with the
//! built-in rules. Reports the team's latency per step (from the last `KA_SENSE` any agent read
//! to the last command any agent sent: what the think time has to cover), its latency per agent
//! and step, both as p50 and p99 against the think time of 1,000 ms, and the kernel's own work
//! per step and per agent. The kernel steps as soon as every agent has acted, so a run takes as
//! long as its work.

use rescue_centre::formulate::builtin_knowledge;
use rescue_kernel::{Kernel, KernelOptions};
use rescue_team::{Bandwidth, TeamOptions};
use rescue_world::generate::{GeneratedCity, Spec};
use rescue_world::sim::{City, Params};
use rescue_world::stats::quantile;
use std::time::Duration;

fn ms(sorted: &[u64], q: f64) -> f64 {
    quantile(sorted, q).unwrap_or(0) as f64 / 1e3
}

fn measure(name: &str, spec: &Spec, steps: u32) {
    let generated = GeneratedCity::generate(spec).expect("a city of these counts");
    let city = City::new(generated.map, generated.scenario, spec.settings(), Params::default());
    let buildings = city.map.building_count();
    let config = rescue_world::map::write::config_of(&city.settings).expect("the settings' config");
    let config = config.keys().map(|k| (k.to_string(), config.get(k).unwrap_or_default().to_string())).collect();
    let mut options = KernelOptions::new(steps, Duration::from_millis(1000));
    options.port = 0;
    options.step_when_ready = true;
    // Joining takes minutes at 20,000 buildings (each KA_CONNECT_OK carries the whole map): the
    // kernel must not start before the whole team has joined, or the runs differ.
    options.start_after = Duration::from_secs(900);
    let kernel = Kernel::bind(city, config, 1, options).expect("a kernel on loopback");
    let addr = kernel.local_addr();
    let kernel = std::thread::spawn(move || {
        let mut lines = Vec::new();
        let summary = kernel.run(|l| lines.push((l.time, l.work_us, l.late)));
        (summary, lines)
    });
    let team = TeamOptions {
        kernel: addr,
        connect_timeout: Duration::from_secs(30),
        read_timeout: Duration::from_secs(600),
        bandwidth: Bandwidth::Shared,
        planner: rescue_centre::plan::Planner::default(),
    };
    let run = rescue_team::play(&team, &builtin_knowledge()).expect("the team plays");
    let (summary, lines) = kernel.join().expect("the kernel's run");
    let (step, agent) = (run.step_latencies_us(), run.agent_latencies_us());
    let late: usize = lines.iter().map(|l| l.2).sum();
    let slowest = lines.iter().max_by_key(|l| l.1).map_or(0, |l| l.0);
    println!(
        "{name:<9} {buildings:>6} buildings {:>4} agents {steps:>3} steps | team per step p50 {:>7.3} p99 {:>7.3} max {:>8.3} ms, {late} commands late, per agent p50 {:>6.3} p99 {:>6.3} ms (think time 1000 ms) | kernel per step p50 {:>7.3} p99 {:>7.3} ms (slowest: step {slowest}), {:>6.1} µs per agent | score {:.2}",
        run.agents.len(),
        ms(&step, 0.5),
        ms(&step, 0.99),
        ms(&step, 1.0),
        ms(&agent, 0.5),
        ms(&agent, 0.99),
        summary.work_us_p50 as f64 / 1e3,
        summary.work_us_p99 as f64 / 1e3,
        summary.work_us_per_agent,
        summary.score,
    );
}

fn main() {
    for name in ["kobe", "montreal"] {
        measure(name, &Spec::preset(name).expect("a preset"), 300);
    }
    let big = Spec { fires: 10, ..Spec::new(20_000, 42_000, 4_000, 200, 1) };
    measure("20k", &big, 100);
}
