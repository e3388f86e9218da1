//! Goals managed within the kernel's one second, by how the centre decides its rules: the
//! compiled functions, the reference interpreter on the instances that changed, and the
//! interpreter on every instance every step, one at a time, as the published system asked each
//! entity's goal anew. The same centre otherwise (the built-in rules, the PDDL planner), over
//! cities from the Kobe preset's size to 100,000 buildings.
//!
//! For each city and way of deciding: the goals formulated per step, the goals managed (open
//! at the end of a step) and the goals at work (given an agent and not yet ended), as medians
//! over the steps; the plans made in the whole run; the centre's step p50, p99 and slowest;
//! the steps over the limit. Then, for each way, the largest city whose every step kept under
//! the limit and the goals it managed there, and their ratio to the interpreter's; and the
//! plans each way made on the largest city, where steps run out of time, against the
//! interpreter's: what each gets done within the deadline.
//!
//! `GOALS_BENCH_LARGEST` (buildings, default 100000) leaves out the larger cities;
//! `GOALS_BENCH_STEPS` (default 30) sets the steps per run.

use rescue::run::{Deciding, RunOptions, System};
use rescue_centre::formulate::builtin_knowledge;
use rescue_world::generate::Spec;
use rescue_world::sim::{City, Params};

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    rescue_world::stats::quantile(v, 0.5).unwrap_or(0.0)
}

fn env_number(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// One run's figures.
struct Measured {
    formulated: f64,
    managed: f64,
    at_work: f64,
    planned: usize,
    p50: f64,
    p99: f64,
    max: f64,
    late: usize,
}

fn measure(city: &City, steps: u32, decide: Deciding) -> Measured {
    let options = RunOptions { decide, ..RunOptions::default() };
    let mut system = System::new(city.clone(), builtin_knowledge(), &options).expect("the rules hold the city");
    let (mut formulated, mut managed, mut at_work, mut ms) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut late, mut planned) = (0, 0);
    for _ in 0..steps {
        let line = system.step().expect("a step");
        formulated.push(line.centre.formulated as f64);
        managed.push(system.centre.goals().open().count() as f64);
        at_work.push(line.centre.active as f64);
        planned += line.centre.expansions;
        ms.push(line.centre.micros as f64 / 1e3);
        late += usize::from(line.centre.micros as f64 / 1e3 > options.deadline.as_secs_f64() * 1e3);
    }
    ms.sort_by(f64::total_cmp);
    let at = |q: f64| rescue_world::stats::quantile(&ms, q).unwrap_or(0.0);
    Measured {
        formulated: median(&mut formulated),
        managed: median(&mut managed),
        at_work: median(&mut at_work),
        planned,
        p50: at(0.5),
        p99: at(0.99),
        max: ms.last().copied().unwrap_or(0.0),
        late,
    }
}

fn generated(spec: &Spec) -> City {
    let city = rescue_world::generate::GeneratedCity::generate(spec).expect("a city of these counts");
    City::new(city.map, city.scenario, spec.settings(), Params::default())
}

fn main() {
    let largest = env_number("GOALS_BENCH_LARGEST", 100_000) as usize;
    let steps = env_number("GOALS_BENCH_STEPS", 30) as u32;
    let mut cities: Vec<(String, Spec)> = vec![("kobe".into(), Spec::preset("kobe").expect("a preset"))];
    cities.extend(framescript_benches::scaled_cities());
    println!(
        "{:<6} {:>8} {:<23} {:>10} {:>9} {:>7} {:>7} {:>10} {:>10} {:>10} {:>5}",
        "city",
        "buildings",
        "deciding",
        "formulated",
        "managed",
        "at work",
        "planned",
        "p50 ms",
        "p99 ms",
        "max ms",
        "late"
    );
    let mut last: Vec<(Deciding, String, usize)> = Vec::new();
    let mut kept: Vec<(Deciding, Option<(String, f64)>)> = Deciding::ALL.iter().map(|&d| (d, None)).collect();
    for (name, spec) in cities {
        let city = generated(&spec);
        let buildings = city.map.building_count();
        if buildings > largest {
            break;
        }
        last.clear();
        for (decide, best) in kept.iter_mut() {
            let m = measure(&city, steps, *decide);
            println!(
                "{name:<6} {buildings:>8} {:<23} {:>10.0} {:>9.0} {:>7.0} {:>7} {:>10.2} {:>10.2} {:>10.2} {:>5}",
                decide.name(),
                m.formulated,
                m.managed,
                m.at_work,
                m.planned,
                m.p50,
                m.p99,
                m.max,
                m.late
            );
            if m.late == 0 {
                *best = Some((name.clone(), m.managed));
            }
            last.push((*decide, name.clone(), m.planned));
        }
    }
    println!("\nthe largest city each kept under the limit in every step, and the goals it managed there:");
    let interpreted = kept.iter().find(|(d, _)| *d == Deciding::InterpretedEveryStep).and_then(|(_, b)| b.clone());
    for (decide, best) in &kept {
        match (best, &interpreted) {
            (Some((name, managed)), Some((_, base))) => {
                println!(
                    "  {:<23} {name:<6} {managed:>9.0} goals, {:.1}× the interpreter's every step",
                    decide.name(),
                    managed / base
                )
            }
            (Some((name, managed)), None) => println!("  {:<23} {name:<6} {managed:>9.0} goals", decide.name()),
            (None, _) => println!("  {:<23} none", decide.name()),
        }
    }
    let base = last.iter().find(|(d, _, _)| *d == Deciding::InterpretedEveryStep).map(|(_, _, p)| *p);
    if let Some((_, name, _)) = last.first() {
        println!("\nthe plans made in {steps} steps on the largest city, {name}:");
    }
    for (decide, _, planned) in &last {
        match base {
            Some(base) if base > 0 => println!(
                "  {:<23} {planned:>7} plans, {:.1}× the interpreter's every step",
                decide.name(),
                *planned as f64 / base as f64
            ),
            _ => println!("  {:<23} {planned:>7} plans", decide.name()),
        }
    }
}
