//! The live knowledge base: instances in tables, range checks, daemons, decided columns that
//! are decided again only where inputs changed (and then agree with deciding everything), and
//! a correction that is live on the next read.

use framescript::jit::Tier;
use framescript::kb::Value;
use framescript_runtime::live::{Backend, LiveError, LiveKb, Serving};
use framescript_runtime::Knowledge;
use proptest::prelude::*;

fn atom(s: &str) -> Value {
    Value::Atom(s.into())
}

fn golden(file: &str) -> Knowledge {
    let path = format!("{}/../tests/golden/{file}", env!("CARGO_MANIFEST_DIR"));
    Knowledge::parse(file, &std::fs::read_to_string(&path).unwrap()).unwrap_or_else(|r| panic!("{r}"))
}

fn live(text: &str) -> LiveKb {
    LiveKb::new(Knowledge::parse("test.fs", text).unwrap_or_else(|r| panic!("{r}"))).unwrap()
}

#[test]
fn the_instances_of_a_file_are_decided_natively_as_the_interpreter_decides_them() {
    for backend in [Backend::Jit, Backend::Interpreter] {
        let mut kb = LiveKb::new(golden("buildings.fs")).unwrap();
        kb.set_backend(backend);
        let goals = kb.decide("building", "goal").unwrap();
        assert_eq!(
            goals,
            [
                ("building_1".to_string(), Some(atom("scout"))),
                ("building_2".to_string(), Some(atom("douse"))),
                ("building_3".to_string(), Some(atom("none")))
            ]
        );
    }
}

#[test]
fn exists_finds_the_first_buried_person_in_creation_order() {
    let mut kb = LiveKb::new(golden("rescue_goals.fs")).unwrap();
    assert_eq!(
        kb.get("centre_1", "goal").unwrap(),
        Some(Value::Term("unbury".into(), vec![Value::Ref("human_937073426".into())]))
    );
    // Native (the quick build, or the optimised one if it is done already).
    assert!(matches!(kb.serving("commander", "goal"), Some(Ok(_))), "{:?}", kb.serving("commander", "goal"));
    kb.replace("human_937073426", "buriedness", atom("non_buried")).unwrap();
    assert_eq!(kb.get("centre_1", "goal").unwrap(), Some(atom("explore")));
    kb.create("h9", &["human"], &[("buriedness", atom("buried"))]).unwrap();
    kb.create("h10", &["human"], &[("buriedness", atom("buried"))]).unwrap();
    assert_eq!(kb.get("centre_1", "goal").unwrap(), Some(Value::Term("unbury".into(), vec![Value::Ref("h9".into())])));
    kb.delete("h9").unwrap();
    assert_eq!(kb.get("centre_1", "goal").unwrap(), Some(Value::Term("unbury".into(), vec![Value::Ref("h10".into())])));
}

#[test]
fn a_value_outside_the_range_is_refused_with_the_help_text_and_changes_nothing() {
    let mut kb = live(
        "cylinder ako object with\n    height:\n        range number\n        help \"height must be a positive number\"\n    radius:\n        range 0 .. 1000\n",
    );
    kb.create("c", &["cylinder"], &[("radius", Value::Number(3.0))]).unwrap();
    let e = kb.put("c", "height", atom("tall")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "refused: `tall` is outside the range of `c`'s slot `height`: number\nhelp: height must be a positive number"
    );
    assert!(matches!(kb.put("c", "radius", Value::Number(2000.0)), Err(LiveError::OutOfRange { .. })));
    assert_eq!(kb.get("c", "radius").unwrap(), Some(Value::Number(3.0)));
    assert!(matches!(
        kb.create("d", &["cylinder"], &[("radius", Value::Number(-1.0))]),
        Err(LiveError::OutOfRange { .. })
    ));
    assert!(kb.instances_of("cylinder").unwrap() == ["c"], "a refused creation creates nothing");
    assert!(matches!(kb.get("c", "colour"), Err(LiveError::UnknownSlot { .. })));
    assert!(matches!(kb.get("nobody", "radius"), Err(LiveError::UnknownInstance(_))));
}

const DAEMONS: &str = "\
building ako object with
    fieryness:
        range [unburnt, heating, burning]
        if_new print(\"new building, fieryness\", new_value)
        if_added print(\"added\", new_value)
        if_replaced print(\"replaced\", old_value, \"by\", new_value)
        if_removed print(\"removed\", old_value)
    alarm:
        range [off, on]
    visitors:
        range [police, fire, ambulance]
        multivalued true
        if_added put(alarm, on)
        if_removed print(\"left:\", old_value)
";

#[test]
fn daemons_run_on_creation_addition_replacement_and_removal() {
    let mut kb = live(DAEMONS);
    kb.create("b", &["building"], &[("fieryness", atom("unburnt"))]).unwrap();
    kb.replace("b", "fieryness", atom("heating")).unwrap();
    kb.remove("b", "fieryness", None).unwrap();
    kb.put("b", "fieryness", atom("burning")).unwrap();
    kb.put("b", "visitors", atom("fire")).unwrap();
    kb.put("b", "visitors", atom("police")).unwrap();
    kb.put("b", "visitors", atom("fire")).unwrap();
    kb.remove("b", "visitors", Some(&atom("fire"))).unwrap();
    assert_eq!(
        kb.log,
        [
            "new building, fieryness unburnt",
            "replaced unburnt by heating",
            "removed heating",
            "added burning",
            "left: fire"
        ]
    );
    assert_eq!(kb.get("b", "alarm").unwrap(), Some(atom("on")), "a daemon put a value");
    assert_eq!(kb.get("b", "visitors").unwrap(), Some(Value::List(vec![atom("police")])));
}

#[test]
fn only_instances_whose_inputs_changed_are_decided_again() {
    let mut kb = LiveKb::new(golden("buildings.fs")).unwrap();
    for i in 0..100 {
        kb.create(&format!("b{i}"), &["building"], &[("scouted", atom("yes")), ("fieryness", atom("unburnt"))])
            .unwrap();
    }
    kb.decide("building", "goal").unwrap();
    assert_eq!(kb.take_decided(), 103);
    kb.decide("building", "goal").unwrap();
    assert_eq!(kb.take_decided(), 0, "nothing changed, nothing decided");
    kb.replace("b7", "fieryness", atom("burning")).unwrap();
    let goals = kb.decide("building", "goal").unwrap();
    assert_eq!(kb.take_decided(), 1);
    assert_eq!(goals.iter().find(|(n, _)| n == "b7").unwrap().1, Some(atom("douse")));
    // A slot the rules do not read changes nothing to decide.
    kb.put("b8", "goal", atom("none")).unwrap();
    kb.decide("building", "goal").unwrap();
    assert_eq!(kb.take_decided(), 1, "b8's goal is now stored, and its row was marked");
}

#[test]
fn a_correction_is_live_on_the_next_read_and_other_slots_keep_their_functions() {
    let mut kb = LiveKb::new(golden("train/buildings.base.fs")).unwrap();
    kb.set_optimise_in_background(true);
    kb.create("b1", &["building"], &[("scouted", atom("no")), ("fieryness", atom("unburnt"))]).unwrap();
    kb.create("b2", &["building"], &[("scouted", atom("no")), ("fieryness", atom("burning"))]).unwrap();
    assert_eq!(kb.get("b1", "goal").unwrap(), Some(atom("none")));
    let p = kb.correct("b1", "goal", &[], atom("scout")).unwrap();
    let pick = p.find("scouted == no").unwrap();
    let update = kb.apply(&p, &[pick], Some("building1")).unwrap();
    assert!(update.changes.is_empty());
    kb.commit(update).unwrap();
    assert_eq!(kb.get("b1", "goal").unwrap(), Some(atom("scout")));
    assert_eq!(kb.get("b2", "goal").unwrap(), Some(atom("scout")), "every similar case is decided the new way");
    kb.wait_for_optimised();
    assert_eq!(kb.serving("building", "goal"), Some(Ok(Serving::Compiled(Tier::Optimized))));
    assert_eq!(kb.get("b2", "goal").unwrap(), Some(atom("scout")));
    let e = kb.explain("b2", "goal", &[]).unwrap();
    assert_eq!(e.cornerstone.unwrap().name, "building1");
}

/// A committed rule serves at once from its lowered rules, walked over the columns, while its
/// code is built on the optimiser thread; walked and compiled, it decides as the interpreter.
#[test]
fn a_new_rule_is_walked_until_its_code_is_built_and_decides_alike_either_way() {
    let world = [("unburnt", "no"), ("burning", "no"), ("burning", "yes"), ("heating", "no"), ("inferno", "yes")];
    let make = |backend: Backend| {
        let mut kb = LiveKb::new(golden("train/buildings.base.fs")).unwrap();
        kb.set_backend(backend);
        kb.set_optimise_in_background(true);
        for (i, (fieryness, scouted)) in world.iter().enumerate() {
            kb.create(&format!("b{i}"), &["building"], &[("scouted", atom(scouted)), ("fieryness", atom(fieryness))])
                .unwrap();
        }
        assert!(kb.decide("building", "goal").unwrap().iter().all(|(_, v)| *v == Some(atom("none"))));
        kb.wait_for_optimised();
        let p = kb.correct("b1", "goal", &[], atom("scout")).unwrap();
        let picks = [p.find("scouted == no").unwrap(), p.find("fieryness == burning").unwrap()];
        let update = kb.apply(&p, &picks, Some("building1")).unwrap();
        kb.commit(update).unwrap();
        kb
    };
    let mut interpreted = make(Backend::Interpreter);
    let expected = interpreted.decide("building", "goal").unwrap();
    assert!(expected.iter().filter(|(_, v)| *v == Some(atom("scout"))).count() == 1, "{expected:?}");
    let mut native = make(Backend::Jit);
    let serving = |kb: &LiveKb| kb.serving("building", "goal");
    assert_eq!(serving(&native), Some(Ok(Serving::Walked)));
    assert_eq!(native.get("b1", "goal").unwrap(), Some(atom("scout")));
    assert_eq!(native.decide("building", "goal").unwrap(), expected);
    native.wait_for_optimised();
    assert_eq!(serving(&native), Some(Ok(Serving::Compiled(Tier::Optimized))));
    native.forget_decisions();
    assert_eq!(native.decide("building", "goal").unwrap(), expected);
}

#[test]
fn cache_true_keeps_the_first_decided_value() {
    let mut kb = LiveKb::new(golden("cylinder.fs")).unwrap();
    assert_eq!(kb.get("cyl_1", "size").unwrap(), Some(atom("large")));
    kb.replace("cyl_1", "height", Value::Number(1.0)).unwrap();
    assert_eq!(kb.get("cyl_1", "size").unwrap(), Some(atom("large")), "cached");
    assert_eq!(kb.get("cyl_2", "size").unwrap(), Some(atom("small")));
}

#[test]
fn relations_are_asked_with_their_arguments() {
    let mut kb = LiveKb::new(golden("goal_order.fs")).unwrap();
    assert_eq!(kb.ask("order", "before", &["g1", "g2"]).unwrap(), Some(atom("true")));
    assert_eq!(kb.ask("order", "before", &["g2", "g1"]).unwrap(), Some(atom("false")));
    assert!(kb.get("order", "before").is_err());
}

/// The goals the command centre reads every step are all decided by compiled functions.
#[test]
fn the_centres_rules_are_decided_natively() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../rescue/centre/rules/rescue.fs");
    let mut kb = LiveKb::new(Knowledge::parse("rescue.fs", &std::fs::read_to_string(path).unwrap()).unwrap()).unwrap();
    kb.create("h", &["human"], &[("buriedness", atom("buried"))]).unwrap();
    kb.create("b", &["building"], &[("scouted", atom("no"))]).unwrap();
    kb.create("r", &["road"], &[("blocked", atom("yes")), ("requested", atom("yes"))]).unwrap();
    for (frame, goal) in [("human", "unbury"), ("building", "scout"), ("road", "unblock")] {
        assert_eq!(kb.decide(frame, "goal").unwrap()[0].1, Some(atom(goal)));
        assert!(matches!(kb.serving(frame, "goal"), Some(Ok(_))), "{frame}: {:?}", kb.serving(frame, "goal"));
    }
}

#[test]
fn a_slot_of_another_instance_is_read_natively_and_decided_again_when_that_instance_changes() {
    let mut kb = live(
        "\
person ako object with
    buriedness:
        range [non_buried, buried]
    need:
        range [none, aid]
        if_needed
            if this buriedness == buried then aid because p1
    depth:
        range number
        default 1
team ako object with
    patient:
        range person
    goal:
        range [wait, dig, carry]
        if_needed
            if need of this patient == aid and depth of this patient < 3 then dig because t1
            else
            if buriedness of this patient == non_buried then carry because t2
",
    );
    kb.create("p", &["person"], &[("buriedness", atom("buried"))]).unwrap();
    kb.create("q", &["person"], &[("buriedness", atom("non_buried"))]).unwrap();
    kb.create("a", &["team"], &[("patient", Value::Ref("p".into()))]).unwrap();
    kb.create("b", &["team"], &[("patient", Value::Ref("q".into()))]).unwrap();
    kb.create("c", &["team"], &[]).unwrap();
    let goals = |kb: &mut LiveKb| kb.decide("team", "goal").unwrap().into_iter().map(|(_, v)| v).collect::<Vec<_>>();
    assert_eq!(goals(&mut kb), [Some(atom("dig")), Some(atom("carry")), None]);
    assert!(matches!(kb.serving("team", "goal"), Some(Ok(_))), "{:?}", kb.serving("team", "goal"));
    // The other instance's stored, decided and default values all change what is read.
    kb.put("p", "depth", Value::Number(5.0)).unwrap();
    assert_eq!(goals(&mut kb), [None, Some(atom("carry")), None]);
    kb.replace("q", "buriedness", atom("buried")).unwrap();
    assert_eq!(goals(&mut kb), [None, Some(atom("dig")), None]);
    kb.replace("c", "patient", Value::Ref("q".into())).unwrap();
    kb.delete("q").unwrap();
    assert_eq!(goals(&mut kb), [None, None, None], "a reference to no live instance reads nothing");
}

#[test]
fn a_number_decided_by_rules_feeds_the_rules_that_read_it() {
    let mut kb = live(
        "\
box ako object with
    side:
        range number
    size:
        range number
        if_needed
            if this side > 1 then 10 because b1
            else
            if true then 1 because b2
    label:
        range [small, large]
        if_needed
            if this size > 5 then large because b3
            else
            if this size <= 5 then small because b4
",
    );
    kb.create("x", &["box"], &[("side", Value::Number(2.0))]).unwrap();
    kb.create("y", &["box"], &[("side", Value::Number(0.5))]).unwrap();
    kb.create("z", &["box"], &[("size", Value::Number(7.0))]).unwrap();
    for backend in [Backend::Jit, Backend::Interpreter] {
        kb.set_backend(backend);
        let labels: Vec<_> = kb.decide("box", "label").unwrap().into_iter().map(|(_, v)| v).collect();
        assert_eq!(labels, [Some(atom("large")), Some(atom("small")), Some(atom("large"))], "{backend:?}");
        let sizes: Vec<_> = kb.decide("box", "size").unwrap().into_iter().map(|(_, v)| v).collect();
        assert_eq!(sizes, [Some(Value::Number(10.0)), Some(Value::Number(1.0)), Some(Value::Number(7.0))]);
    }
    kb.set_backend(Backend::Jit);
    kb.decide("box", "label").unwrap();
    for slot in ["size", "label"] {
        assert!(matches!(kb.serving("box", slot), Some(Ok(_))), "{slot}: {:?}", kb.serving("box", slot));
    }
}

/// Operations on a world of buildings and roads with slots feeding slots.
#[derive(Debug, Clone)]
enum Op {
    Create(usize, usize, usize),
    Replace(usize, usize, usize),
    Remove(usize, usize),
    Delete(usize),
    Decide,
    /// One instance's decided slot read alone.
    Get(usize, usize),
}

const WORLD: &str = "\
thing ako object with
    a:
        range [a0, a1, a2]
        default a1
    b:
        range [b0, b1]
    n:
        range number
    next:
        range thing
    pick:
        range thing
        if_needed
            if exists thing(T) and b0(T) then T because k8
    weight:
        range number
        if_needed
            if this a == a0 then 2 because k9
            else
            if this n > 3 or this b == b1 then 0.5 because k10
    mid:
        range [m0, m1]
        if_needed
            if this a == a0 or this n > 2 then m1 because k1
            else m0 because k2
    goal:
        range [g0, g1, g2]
        default g0
        if_needed
            if this mid == m1 then g1 because k3
                except
                if this b == b1 and this a != a2 then g2 because k4
                else
                if mid of this next == m0 and a of this next != a0 then g0 because k6
            else
            if exists thing(T) and b1(T) then g2 because k5
            else
            if n of this next > 2 or b of next of this next == b1 then g1 because k7
";

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        (0..12usize, 0..4usize, 0..3usize).prop_map(|(i, a, b)| Op::Create(i, a, b)),
        (0..12usize, 0..4usize, 0..12usize).prop_map(|(i, s, v)| Op::Replace(i, s, v)),
        (0..12usize, 0..4usize).prop_map(|(i, s)| Op::Remove(i, s)),
        (0..12usize).prop_map(Op::Delete),
        Just(Op::Decide),
        (0..12usize, 0..4usize).prop_map(|(i, s)| Op::Get(i, s)),
    ]
}

/// Carries out an operation; a read gives what it read.
fn run(kb: &mut LiveKb, op: &Op) -> Option<Option<Value>> {
    let slots = ["a", "b", "n", "next"];
    let value = |s: usize, v: usize| match s {
        0 => atom(["a0", "a1", "a2"][v % 3]),
        1 => atom(["b0", "b1"][v % 2]),
        2 => Value::Number((v % 6) as f64),
        _ => Value::Ref(format!("t{v}")),
    };
    if let Op::Get(i, s) = *op {
        return kb.get(&format!("t{i}"), ["goal", "mid", "pick", "weight"][s]).ok();
    }
    // Refusals (a name taken, no such instance) are part of the test: both sides see them.
    let _ = match *op {
        Op::Create(i, a, b) => {
            let mut values = Vec::new();
            if a < 3 {
                values.push(("a", value(0, a)));
            }
            if b < 2 {
                values.push(("b", value(1, b)));
            }
            kb.create(&format!("t{i}"), &["thing"], &values).map(|_| ())
        }
        Op::Replace(i, s, v) => kb.replace(&format!("t{i}"), slots[s], value(s, v)),
        Op::Remove(i, s) => kb.remove(&format!("t{i}"), slots[s], None),
        Op::Delete(i) => kb.delete(&format!("t{i}")),
        Op::Decide => kb.decide("thing", "goal").map(|_| ()),
        Op::Get(..) => unreachable!("read above"),
    };
    None
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    /// The changes `decide_changed` shows, applied to what it showed before, give what deciding
    /// everything gives; and it shows no instance whose value stayed as it was.
    #[test]
    fn the_changes_shown_add_up_to_deciding_everything(ops in prop::collection::vec(op(), 1..40)) {
        for backend in [Backend::Jit, Backend::Interpreter] {
            let mut kb = live(WORLD);
            kb.set_backend(backend);
            let mut shown: std::collections::BTreeMap<String, Value> = std::collections::BTreeMap::new();
            for op in &ops {
                run(&mut kb, op);
                let mut changes = Vec::new();
                kb.decide_changed("thing", "goal", |_, name, v| changes.push((name.to_string(), v.cloned()))).unwrap();
                for (name, v) in changes {
                    let before = match &v {
                        Some(v) => shown.insert(name.clone(), v.clone()),
                        None => shown.remove(&name),
                    };
                    prop_assert_ne!(before, v, "{} shown unchanged after {:?}", name, op);
                }
                let all: std::collections::BTreeMap<String, Value> = kb
                    .decide("thing", "goal")
                    .unwrap()
                    .into_iter()
                    .filter_map(|(n, v)| v.map(|v| (n, v)))
                    .collect();
                prop_assert_eq!(&shown, &all, "after {:?}", op);
            }
        }
    }

    /// Deciding incrementally after every operation gives what deciding everything afresh
    /// gives, and what the interpreter gives; so does reading one instance, which decides its
    /// row alone.
    #[test]
    fn incremental_decisions_equal_deciding_everything(ops in prop::collection::vec(op(), 1..40)) {
        let mut incremental = live(WORLD);
        let mut interpreted = live(WORLD);
        interpreted.set_backend(Backend::Interpreter);
        for op in &ops {
            let read = run(&mut incremental, op);
            prop_assert_eq!(&read, &run(&mut interpreted, op), "{:?}", op);
            if matches!(op, Op::Decide) {
                // `of`, `exists`, numbers and instances found are native too (once a table is
                // there to decide).
                for slot in ["goal", "pick", "weight"] {
                    let serving = incremental.serving("thing", slot);
                    prop_assert!(!matches!(serving, Some(Err(_))), "{}: {:?}", slot, serving);
                }
            }
            let mut fresh = live(WORLD);
            for done in ops.iter().take_while(|o| !std::ptr::eq(*o, op)).chain(std::iter::once(op)) {
                run(&mut fresh, done);
            }
            for slot in ["goal", "mid", "pick", "weight"] {
                let got = incremental.decide("thing", slot).unwrap();
                prop_assert_eq!(&got, &fresh.decide("thing", slot).unwrap(), "{} after {:?}", slot, op);
                prop_assert_eq!(&got, &interpreted.decide("thing", slot).unwrap(), "{} after {:?}", slot, op);
            }
        }
    }
}

#[test]
fn knowledge_trained_in_one_world_is_loaded_into_another_and_training_goes_on() {
    let mut first = LiveKb::new(golden("train/roads.base.fs")).unwrap();
    first
        .create("r1", &["road"], &[("requested", atom("yes")), ("blocked", atom("yes")), ("has_civilians", atom("no"))])
        .unwrap();
    let p = first.correct("r1", "goal", &[], atom("unblock")).unwrap();
    let picks = [p.find("requested == yes").unwrap(), p.find("blocked == yes").unwrap()];
    let u = first.apply(&p, &picks, Some("case_road_1")).unwrap();
    first.commit(u).unwrap();
    let saved = first.knowledge().save_text();

    // Another map: other roads, the saved knowledge.
    let mut second = LiveKb::new(Knowledge::parse("saved.fs", &saved).unwrap()).unwrap();
    assert!(second.instances_of("road").unwrap().is_empty(), "the first world's roads stay behind");
    second.create("k1", &["road"], &[("requested", atom("yes")), ("blocked", atom("yes"))]).unwrap();
    second
        .create("k2", &["road"], &[("requested", atom("no")), ("blocked", atom("yes")), ("has_civilians", atom("yes"))])
        .unwrap();
    assert_eq!(second.get("k1", "goal").unwrap(), Some(atom("unblock")));
    assert_eq!(second.get("k2", "goal").unwrap(), Some(atom("none")));
    let p = second.correct("k2", "goal", &[], atom("unblock")).unwrap();
    assert_eq!((p.last, p.last_held), (2, false));
    let picks = [p.find("has_civilians == yes").unwrap(), p.find("blocked == yes").unwrap()];
    let u = second.apply(&p, &picks, Some("case_road_2")).unwrap();
    second.commit(u).unwrap();
    assert_eq!(second.get("k2", "goal").unwrap(), Some(atom("unblock")));
    let expected =
        std::fs::read_to_string(format!("{}/../tests/golden/train/roads_kobe.out.fs", env!("CARGO_MANIFEST_DIR")))
            .unwrap();
    // The cases are copies of the second world's instances, so compare the rules.
    let rules = |t: &str| t.lines().take_while(|l| !l.starts_with("case(")).collect::<Vec<_>>().join("\n");
    assert_eq!(rules(&second.knowledge().save_text()), rules(&expected));
}
