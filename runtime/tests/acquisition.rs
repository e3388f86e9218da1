//! Knowledge acquisition as `docs/language.md` describes it: the differences offered, the placement
//! of the new rule, the check of stored cases, and that a refused or failed update changes
//! nothing.

use framescript::kb::Value;
use framescript_runtime::session::{replay, Correction, Line};
use framescript_runtime::Knowledge;

const BUILDINGS: &str = "\
building ako object with
    scouted:
        range [yes, no]
    fieryness:
        range [unburnt, heating, burning, inferno]
    goal:
        range [none, scout, douse]
        if_needed
            if true then none because building0
                except
                if this scouted == no then scout because building1

case(building1, [building], [scouted: no, fieryness: unburnt]);
case(old_one, [building], [scouted: no, fieryness: burning]);
";

const CYLINDER: &str = "\
cylinder ako object with
    height:
        range number
    radius:
        range 0 .. 1000
        help \"a radius between 0 and 1000\"
    size:
        range [small, large]
        if_needed
            if true then small because cyl0
        cache true

case(cyl0, [cylinder], [height: 4, radius: 1]);
frame(c1, [cylinder], [height: 12, radius: 3]);
";

fn knowledge(text: &str) -> Knowledge {
    Knowledge::parse("test.fs", text).unwrap_or_else(|r| panic!("{r}"))
}

fn correction(line: &str) -> Correction {
    match framescript_runtime::session::parse_line(line, 0).unwrap() {
        Line::Correct(c) => c,
        other => panic!("not a correction: {other:?}"),
    }
}

/// Replays and expects an error; returns its message and checks nothing changed.
fn fails(k: &Knowledge, session: &str) -> String {
    let r = replay(k.clone(), session);
    let (after, edits, e) = (r.knowledge, r.edits, r.error.expect("the session fails"));
    // The instances added before the failing line stay; the knowledge does not change.
    assert_eq!(&after, k, "a failed update changes no knowledge");
    assert!(edits.is_empty());
    e.render("s.session", session)
}

#[test]
fn differences_are_symbolic_or_numeric_midpoints() {
    let k = knowledge(CYLINDER);
    let p = k.propose_correction(&correction("correct c1 size = large")).unwrap();
    let offered: Vec<&str> = p.differences.iter().map(|d| d.text.as_str()).collect();
    assert_eq!(offered, ["this height > 8", "this radius > 2"]);
    assert_eq!(p.cornerstone.as_deref(), Some("cyl0"));
    assert_eq!((p.last, p.last_held), (1, true));

    let k = knowledge(BUILDINGS);
    let k = k.with_instance(instance("frame(b, [building], [scouted: yes, fieryness: heating]);")).unwrap();
    let p = k.propose_correction(&correction("correct b goal = douse")).unwrap();
    let offered: Vec<&str> = p.differences.iter().map(|d| d.text.as_str()).collect();
    // The cornerstone is building0, which names no stored case: an empty case.
    assert_eq!(offered, ["this scouted == yes", "this fieryness == heating"]);
    assert_eq!((p.last, p.last_held), (2, false), "the scout rule was evaluated last, and failed");
}

fn instance(text: &str) -> framescript::syntax::ast::InstanceDecl {
    match framescript_runtime::session::parse_line(text, 0).unwrap() {
        Line::Instance(d) => d,
        other => panic!("not an instance: {other:?}"),
    }
}

#[test]
fn a_true_last_rule_gets_an_exception_a_false_one_an_else() {
    let k = knowledge(BUILDINGS);
    let session = "\
frame(b, [building], [scouted: no, fieryness: inferno]);
correct b goal = douse pick fieryness == inferno because hot
frame(c, [building], [scouted: yes, fieryness: heating]);
correct c goal = douse pick fieryness == heating because warm
";
    let (k, edits) = replay(k, session).finished().unwrap_or_else(|e| panic!("{}", e.render("s", session)));
    assert_eq!(edits.len(), 2);
    let text = k.save_text();
    assert!(
        text.contains(
            "\
                if this scouted == no then scout because building1
                    except
                    if this fieryness == inferno then douse because hot
                else
                if this fieryness == heating then douse because warm
"
        ),
        "{text}"
    );
}

#[test]
fn changing_a_stored_case_is_refused_unless_accepted() {
    let k = knowledge(BUILDINGS);
    let session = "\
frame(b, [building], [scouted: no, fieryness: inferno]);
correct b goal = douse pick fieryness != unburnt
";
    let message = fails(&k, session);
    assert!(message.contains("case `old_one` would give douse instead of scout"), "{message}");
    let accepted = format!("{} accept\n", session.trim_end());
    let (k, _) = replay(k, &accepted).finished().unwrap_or_else(|e| panic!("{}", e.render("s", &accepted)));
    assert!(k.kb().case("case_building_1").is_some(), "a fresh readable case id");
}

#[test]
fn a_pick_must_be_offered() {
    let k = knowledge(BUILDINGS);
    let message = fails(
        &k,
        "frame(b, [building], [scouted: yes, fieryness: heating]);\ncorrect b goal = douse pick fieryness == burning\n",
    );
    insta::assert_snapshot!(message);
}

#[test]
fn bad_corrections_are_clear_errors() {
    let k = knowledge(CYLINDER);
    let cases = [
        "correct c1 size = huge pick height > 8",
        "correct c1 size = small pick height > 8",
        "correct c1 colour = red pick height > 8",
        "correct nobody size = large pick height > 8",
        "correct c1 size = large",
        "correct c1 size large pick height > 8",
        "correct c1 size = large pick",
        "correct before(a, ) = true pick x",
        "correct c1 size = large pick height > 8 because Big",
        "correct c1 size = large pick height > 8 because cyl0",
        "correct c1 size = large pick height > 8 because c1",
        "frame(c2, [cylinder], [radius: 2000]);",
        "forget c1",
    ];
    let mut out = String::new();
    for line in cases {
        out.push_str(&fails(&k, line));
        out.push('\n');
    }
    insta::assert_snapshot!(out);
}

#[test]
fn an_answer_already_right_or_a_value_outside_the_range_changes_nothing() {
    let k = knowledge(CYLINDER);
    let e = k.propose_correction(&correction("correct c1 size = small")).unwrap_err();
    assert_eq!(e.to_string(), "`size` is already decided `small`: there is nothing to correct");
    let p = k.propose_correction(&correction("correct c1 size = large")).unwrap();
    assert!(p.apply(&k, &[], None).is_err(), "picking nothing is an error");
    let u = p.apply(&k, &[0, 1], Some("cyl1")).unwrap();
    assert_eq!(u.rule_text, "if this height > 8 and this radius > 2 then large because cyl1");
    assert!(u.changes.is_empty());
    let interp = framescript::interp::Interpreter::new(u.knowledge.kb());
    let c1 = u.knowledge.kb().instance("c1").unwrap();
    assert_eq!(interp.value(c1, "size"), Some(Value::Atom("large".into())));
}
