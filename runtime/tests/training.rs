//! Golden replays: starting from the default rules, replaying the
//! trainer's corrections gives exactly the published rule bases. Each replay writes its saved
//! knowledge base beside its session (`NAME.out.fs`), which is compared with the file there;
//! `UPDATE_GOLDEN=1` rewrites them.

use framescript::syntax::ast::{Chain, FacetKind, Item};
use framescript::syntax::erase::erase_spans;
use framescript_runtime::session::replay;
use framescript_runtime::Knowledge;
use std::path::{Path, PathBuf};

fn golden() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/golden")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn load(path: &Path) -> Knowledge {
    Knowledge::parse(&path.display().to_string(), &read(path)).unwrap_or_else(|r| panic!("{r}"))
}

/// Replays a session and compares the saved result with `NAME.out.fs`.
fn train(knowledge: Knowledge, session: &str, out: &str) -> Knowledge {
    let dir = golden().join("train");
    let text = read(&dir.join(session));
    let (trained, _) = replay(knowledge, &text).finished().unwrap_or_else(|e| panic!("{}", e.render(session, &text)));
    let saved = trained.save_text();
    let expected = dir.join(out);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&expected, &saved).unwrap();
    }
    assert_eq!(saved, read(&expected), "{session}: the saved knowledge base differs from {out}");
    trained
}

/// The rule tree of a slot, without spans.
fn rules(knowledge: &Knowledge, frame: &str, slot: &str) -> Chain {
    let mut program = knowledge.program().clone();
    erase_spans(&mut program);
    program
        .items
        .into_iter()
        .find_map(|item| match item {
            Item::Frame(f) if f.name.text == frame => f.slots.into_iter().find(|s| s.name.text == slot),
            _ => None,
        })
        .and_then(|s| {
            s.facets.into_iter().find_map(|f| match f.kind {
                FacetKind::IfNeeded(c) => Some(c),
                _ => None,
            })
        })
        .unwrap_or_else(|| panic!("no rules for {frame}.{slot}"))
}

fn published(file: &str, frame: &str, slot: &str) -> Chain {
    rules(&load(&golden().join(file)), frame, slot)
}

#[test]
fn human_goal_of_9_2() {
    let trained = train(load(&golden().join("train/human.base.fs")), "human.session", "human.out.fs");
    assert_eq!(rules(&trained, "human", "goal"), published("rescue_goals.fs", "human", "goal"));
    let case = trained.kb().case("case_brigade_1").expect("the new cornerstone case");
    assert_eq!(case.values.len(), 3, "a copy of the case's own values");
}

#[test]
fn building_goal_of_9_3() {
    let trained = train(load(&golden().join("train/buildings.base.fs")), "buildings.session", "buildings.out.fs");
    assert_eq!(rules(&trained, "building", "goal"), published("buildings.fs", "building", "goal"));
}

#[test]
fn road_goal_of_9_4_on_two_maps() {
    let first = train(load(&golden().join("train/roads.base.fs")), "roads.session", "roads.out.fs");
    // The second map starts from the saved knowledge base, loaded again.
    let loaded = Knowledge::parse("roads.out.fs", &first.save_text()).unwrap();
    assert_eq!(loaded, first);
    let second = train(loaded, "roads_kobe.session", "roads_kobe.out.fs");
    assert_eq!(rules(&second, "road", "goal"), published("roads.fs", "road", "goal"));
}

#[test]
fn goal_order_of_9_5() {
    let trained = train(load(&golden().join("train/goal_order.base.fs")), "goal_order.session", "goal_order.out.fs");
    assert_eq!(rules(&trained, "goal_order", "before"), published("goal_order.fs", "goal_order", "before"));
}
