//! The published experiment (`rescue paper`), measured: the simulated expert watches every
//! stage and trains the rules from nothing; its judgements never depend on the rules.

use rescue::expert::{self, Expert};
use rescue::paper::{self, SeedRun, StageCity};
use rescue::run::{RunOptions, System};
use rescue_centre::formulate::{Mirror, RULES};
use rescue_world::sim::{City, Params};
use std::fmt::Write;
use std::sync::OnceLock;

const TEST_MAP: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");

fn test_city() -> City {
    let options = rescue_world::LoadOptions { scenario: Some("scenario-2017.xml".into()), ..Default::default() };
    City::from_loaded(rescue_world::load_with(TEST_MAP, &options).unwrap(), Params::default())
}

fn preset(name: &str) -> City {
    let spec = rescue_world::generate::Spec::preset(name).unwrap();
    let city = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
    City::new(city.map, city.scenario, spec.settings(), Params::default())
}

/// The experiment with seed 1, run once for all tests here.
fn experiment() -> &'static SeedRun {
    static RUN: OnceLock<SeedRun> = OnceLock::new();
    RUN.get_or_init(|| {
        let cities = StageCity::published(test_city(), preset("kobe"), preset("montreal"));
        paper::run(cities, &RunOptions::default()).expect("the experiment runs")
    })
}

#[test]
fn training_starts_from_nothing() {
    // Every goal slot has its default rule alone, and the goal order orders nothing.
    assert_eq!(paper::UNTRAINED.matches(" because ").count(), 3, "{}", paper::UNTRAINED);
    assert!(!paper::UNTRAINED.contains("case("), "no cornerstone cases yet");
    let goal_order = &paper::UNTRAINED[paper::UNTRAINED.find("goal_order ako").unwrap()..];
    assert!(goal_order.contains("if true then false\n"), "{goal_order}");
    assert!(!goal_order.contains("except"), "{goal_order}");
}

#[test]
fn the_untrained_rules_declare_the_same_world_as_the_built_in_ones() {
    // Everything but the rules: the frames, their slots and ranges, the goal classes.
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
            if !in_rules && !line.trim().is_empty() && !line.trim().starts_with("if_replaced") {
                out.push(line.to_string());
            }
        }
        out
    };
    assert_eq!(declarations(paper::UNTRAINED), declarations(RULES));
}

#[test]
fn every_stage_is_watched_and_its_corrections_measured() {
    let run = experiment();
    let mut o = String::new();
    for s in &run.stages {
        let m = &s.summary;
        let _ = writeln!(
            o,
            "{}: {} steps, {} corrections, {} set aside, {} goals (paper {:?}), {}/{} civilians alive, {} saved, score {:.3}",
            s.city,
            s.steps,
            s.corrections.len(),
            s.set_aside,
            m.goals,
            s.published_goals,
            m.civilians_alive,
            m.civilians,
            m.civilians_saved,
            m.score
        );
        for c in &s.corrections {
            let _ = writeln!(o, "  step {}: {}   ({})", c.time, c.session_line(), c.line);
        }
        // The centre keeps well inside the kernel's second.
        assert_eq!(m.late_steps, 0);
        assert!(m.step_ms_max < m.deadline_ms);
    }
    // Training starts on the test city, and each stage goes on from the rules saved after the
    // one before: the rules after Montreal hold every rule taught on the way.
    assert!(run.stages[0].corrections.iter().any(|c| c.slot == "goal"));
    let last = &run.stages[2].rules;
    for c in run.stages.iter().flat_map(|s| &s.corrections) {
        assert!(last.contains(&c.rule), "{} is not in the rules after Montreal", c.rule);
    }
    insta::assert_snapshot!(o);
}

#[test]
fn the_montreal_count_comes_from_an_expert_that_is_watching() {
    // The same stage from untrained rules: the expert corrects there as anywhere.
    let city = StageCity { name: "Montreal".into(), city: preset("montreal"), steps: 20 };
    let fresh = paper::run(vec![city], &RunOptions::default()).unwrap();
    assert!(fresh.stages[0].corrections.len() >= 4, "{:?}", fresh.stages[0].corrections);
    // In the experiment the expert watched every step of every stage, Montreal's included.
    for stage in &experiment().stages {
        assert_eq!(stage.watched, stage.steps as usize, "{}", stage.city);
    }
    assert_eq!(experiment().stages[2].city, "Montreal");
}

/// The built-in rules with every conclusion made wrong.
fn wrong_rules() -> String {
    RULES
        .replace("then unbury", "then none")
        .replace("then scout", "then douse")
        .replace("then douse because case_building", "then none because case_building")
        .replace("then unblock", "then none")
        .replace("if true then none because road0", "if true then unblock because road0")
        .replace("then true because", "then false because")
}

#[test]
fn the_expert_never_reads_the_rules() {
    // A situation of the test city, as the centre knows it after 60 steps.
    let city = test_city();
    let mut system =
        System::new(city.clone(), rescue_centre::formulate::builtin_knowledge(), &RunOptions::default()).unwrap();
    for _ in 0..60 {
        system.step().unwrap();
    }
    let known = &system.uplink.centre;
    let judged = |rules: &str| {
        let knowledge = framescript_runtime::Knowledge::parse("rules", rules).unwrap();
        let mut mirror = Mirror::of(knowledge, &city, known).unwrap();
        let kb = mirror.kb_mut();
        let mut decisions = Vec::new();
        let mut judgements = Vec::new();
        for frame in rescue_expert::FRAMES {
            for (instance, decided) in expert::decided(kb, frame) {
                judgements.push((instance.clone(), expert::judgement_of(kb, frame, &instance).unwrap()));
                decisions.push((instance, decided));
            }
        }
        (decisions, judgements)
    };
    let (right, judged_right) = judged(RULES);
    let (wrong, judged_wrong) = judged(&wrong_rules());
    let (none, judged_none) = judged(paper::UNTRAINED);
    let differ = right.iter().zip(&wrong).filter(|(a, b)| a != b).count();
    assert!(differ > 50, "the wrong rules decide {differ} instances otherwise");
    assert_ne!(right, none);
    assert_eq!(judged_right, judged_wrong);
    assert_eq!(judged_right, judged_none);
    // The situation has something of every kind to judge.
    let wanted: std::collections::BTreeSet<&str> = judged_right.iter().map(|(_, j)| j.wanted).collect();
    assert!(wanted.is_superset(&["none", "scout", "douse"].into()), "{wanted:?}");
}

#[test]
fn training_from_nothing_reaches_rules_that_decide_the_test_city_as_the_expert_would() {
    // The test city again and again, each time with the rules saved after the last: the
    // expert watches every step, so a pass with no corrections is one in which the rules
    // decided every entity, and ordered every pair of open goals, as it would.
    let mut rules = paper::UNTRAINED.to_string();
    let mut made = Vec::new();
    let mut expert = Expert::new();
    for _ in 0..4 {
        let knowledge = framescript_runtime::Knowledge::parse("rules", &rules).unwrap();
        let mut system = System::new(test_city(), knowledge, &RunOptions::default()).unwrap();
        let before = expert.corrections().len();
        for _ in 0..300 {
            let line = system.step().unwrap();
            expert.watch(&mut system.centre, &system.uplink.centre, line.time).unwrap();
        }
        made.push(expert.corrections().len() - before);
        rules = system.centre.mirror().kb().knowledge().save_text();
        if made.last() == Some(&0) {
            break;
        }
    }
    assert!(made[0] > 0, "{made:?}");
    assert_eq!(made.last(), Some(&0), "corrections per pass: {made:?}");
    assert!(expert.set_aside().is_empty(), "{:?}", expert.set_aside());
}

#[test]
fn the_other_teams_run_on_the_same_city() {
    let kobe = StageCity { name: "Kobe".into(), city: preset("kobe"), steps: 80 };
    let options = RunOptions::default();
    let mut run = paper::run(vec![kobe.clone()], &options).unwrap();
    paper::compare_teams(&mut run, vec![kobe], &options).unwrap();
    let stage = &run.stages[0];
    let teams = stage.teams.unwrap();
    // The untrained rules formulate nothing, so their team does what no team does.
    assert_eq!(teams.untrained, teams.idle);
    assert_eq!(teams.idle.civilians_saved, 0);
    // The rules trained here, run again with no one correcting them, and the watched stage
    // itself keep more civilians alive than no team; the all-seeing policy carries civilians to
    // refuges.
    assert!(teams.trained.civilians_alive > teams.idle.civilians_alive, "{teams:?}");
    assert!(stage.summary.civilians_alive > teams.idle.civilians_alive, "{teams:?}");
    assert!(teams.all_seeing.civilians_saved > 0, "{teams:?}");
    assert!(teams.all_seeing.civilians_alive > teams.idle.civilians_alive, "{teams:?}");
}
