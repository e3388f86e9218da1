//! The published experiment (`rescue paper`): the scripted trainer teaches the rescue example's
//! building rules, road rules and goal order on the test city and the Kobe preset, and the
//! rules then run unchanged on Montreal.

use rescue::paper::{self, Experiment};
use rescue::run::RunOptions;
use rescue_centre::formulate::RULES;
use rescue_centre::order::Order;
use rescue_world::sim::{City, Params};
use std::fmt::Write;
use std::sync::OnceLock;

fn preset(name: &str) -> City {
    let spec = rescue_world::generate::Spec::preset(name).unwrap();
    let city = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
    City::new(city.map, city.scenario, spec.settings(), Params::default())
}

/// The experiment, run once for all tests here.
fn experiment() -> &'static Experiment {
    static RUN: OnceLock<Experiment> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
        let options = rescue_world::LoadOptions { scenario: Some("scenario-2017.xml".into()), ..Default::default() };
        let test = City::from_loaded(rescue_world::load_with(dir, &options).unwrap(), Params::default());
        paper::run(test, preset("kobe"), preset("montreal"), &RunOptions::default()).expect("the experiment runs")
    })
}

/// The text of one generic frame's declaration in canonical text.
fn frame_block<'t>(text: &'t str, frame: &str) -> &'t str {
    let start = text.find(&format!("\n{frame} ako ")).map(|i| i + 1).unwrap_or_else(|| panic!("no {frame}"));
    let end = text[start..].find("\n\n").map_or(text.len(), |e| start + e);
    &text[start..end]
}

fn order_of(rules: &str) -> Order {
    // Saved knowledge holds no instances; the built-in rules hold the order's.
    let instance = if rules.contains("frame(order,") { "" } else { "frame(order, [goal_order], []);\n" };
    let text = format!("{rules}\n{instance}");
    let knowledge = framescript_runtime::Knowledge::parse("trained", &text).unwrap();
    let mut kb = framescript_runtime::live::LiveKb::new(knowledge).unwrap();
    Order::ask(&mut kb, "order").unwrap()
}

#[test]
fn the_trainer_teaches_the_published_rules() {
    let e = experiment();
    let trained = &e.stages[1].rules;
    // The building and road rules are those of the rescue example (`docs/language.md`), rule for rule.
    for frame in ["human", "building", "road"] {
        assert_eq!(frame_block(trained, frame), frame_block(RULES, frame), "{frame}");
    }
    // The goal order orders the same pairs (taught in the order the situations arose).
    let builtin = order_of(RULES);
    let learnt = order_of(trained);
    let mut sorted = learnt.pairs();
    sorted.sort();
    let mut expected = builtin.pairs();
    expected.sort();
    assert_eq!(sorted, expected);
    assert!(e.untaught.is_empty(), "{:?}", e.untaught);
    // Montreal runs the Kobe rules unchanged.
    assert!(e.stages[2].taught.is_empty());
    assert_eq!(e.stages[2].rules, e.stages[1].rules);
}

#[test]
fn the_experiment_beside_table_2() {
    let e = experiment();
    let mut o = String::new();
    for s in &e.stages {
        let m = &s.summary;
        let _ = writeln!(
            o,
            "{}: {} steps, {} goals (paper {}), {}/{} civilians alive, {} saved, score {:.3}",
            s.city, s.steps, m.goals, s.published_goals, m.civilians_alive, m.civilians, m.civilians_saved, m.score
        );
        for t in &s.taught {
            let _ = writeln!(o, "  step {}: {}", t.time, t.line);
        }
        // The centre keeps well inside the kernel's second.
        assert_eq!(m.late_steps, 0);
        assert!(m.step_ms_max < m.deadline_ms);
    }
    insta::assert_snapshot!(o);
}

#[test]
fn the_untrained_rules_declare_the_same_world_as_the_built_in_ones() {
    // Everything but the trained rules: the frames, their slots and ranges, the goal kinds.
    let declarations = |text: &str| -> Vec<String> {
        let mut out = Vec::new();
        let mut in_rules = false;
        for line in text.lines().filter(|l| !l.starts_with('%') && !l.starts_with("case(")) {
            let depth = line.len() - line.trim_start().len();
            in_rules = match (in_rules, line.trim()) {
                (_, "if_needed") => true,
                (true, _) if depth > 8 => true,
                _ => false,
            };
            if !in_rules && !line.trim().is_empty() {
                out.push(line.to_string());
            }
        }
        out
    };
    assert_eq!(declarations(paper::UNTRAINED), declarations(RULES));
    // And nothing is trained in them but the human rule of 9.2: the default rules of human,
    // building and road, and the one exception for buried humans.
    assert_eq!(paper::UNTRAINED.matches(" because ").count(), 4, "{}", paper::UNTRAINED);
}
