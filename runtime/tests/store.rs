//! Saving and loading: the text and JSON forms give back the same knowledge, and a process
//! killed at any moment, while it journals updates and saves, leaves on disk a knowledge base
//! that loads and holds every update it acknowledged.

use framescript_runtime::session::replay;
use framescript_runtime::store::Store;
use framescript_runtime::Knowledge;
use framescript_testkit::crash::Watched;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

const RANGE: usize = 400;

fn base() -> String {
    let values: Vec<String> = (0..RANGE).map(|i| format!("k{i}")).collect();
    format!(
        "thing ako object with\n    k:\n        range [{}]\n    goal:\n        range [no, yes]\n        if_needed\n            if true then no because c0\n",
        values.join(", ")
    )
}

/// Update `n`: an instance with `k: kN` should say yes, because `k == kN`.
fn update(knowledge: Knowledge, n: usize) -> (Knowledge, framescript_runtime::Edit) {
    let session = format!("frame(t, [thing], [k: k{n}]);\ncorrect t goal = yes pick k == k{n} because c{n}\n");
    let (k, mut edits) =
        replay(knowledge, &session).finished().unwrap_or_else(|e| panic!("{}", e.render("s", &session)));
    (k, edits.pop().expect("one edit"))
}

/// The child: opens the store, then journals updates (saving after every third) until killed,
/// printing `accepted N` once update N is durable.
#[test]
fn child_process_for_the_kill_test() {
    let Some(path) = std::env::var_os("FRAMESCRIPT_STORE_CHILD") else { return };
    let path = PathBuf::from(path);
    let (mut store, mut knowledge) = Store::open(&path).expect("the store opens");
    let mut n = knowledge.kb().cases.len() + 1;
    while n < RANGE {
        let (k, edit) = update(knowledge, n);
        store.record(&edit).expect("journaled");
        knowledge = k;
        println!("accepted {n}");
        if n % 3 == 0 {
            store.save(&knowledge).expect("saved");
        }
        n += 1;
    }
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("framescript-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn holds(knowledge: &Knowledge, n: usize) -> bool {
    knowledge.kb().case(&format!("c{n}")).is_some()
}

#[test]
fn a_killed_saving_process_never_loses_an_accepted_update() {
    let dir = temp_dir("kill");
    let path = dir.join("kb.fs");
    Store::create(&path, &Knowledge::parse("base", &base()).unwrap()).unwrap();
    let mut rng = splitmix::SplitMix64::new(0x9e37_79b9_7f4a_7c15);
    let mut acknowledged = 0;
    for round in 0..40 {
        let mut child = Watched::spawn(
            Command::new(std::env::current_exe().unwrap())
                .args(["--exact", "child_process_for_the_kill_test", "--nocapture", "--test-threads=1"])
                .env("FRAMESCRIPT_STORE_CHILD", &path)
                .stderr(Stdio::null()),
            "the journaling child",
        );
        let mut acknowledge = |line: &str| {
            if let Some(n) = line.strip_prefix("accepted ") {
                acknowledged = acknowledged.max(n.trim().parse::<usize>().unwrap());
                return true;
            }
            false
        };
        let wanted = rng.below_by_modulo(6);
        let mut seen = 0;
        while seen < wanted {
            match child.line(Duration::from_secs(60), "an acknowledgement") {
                Some(line) => seen += u64::from(acknowledge(&line)),
                None => break,
            }
        }
        // Kill at a random moment: in an append, a save, a rename, or between them.
        std::thread::sleep(Duration::from_micros(rng.below_by_modulo(4000)));
        // Acknowledgements printed before the kill but not yet read count too.
        for line in child.kill() {
            acknowledge(&line);
        }
        let (store, knowledge) =
            Store::open(&path).unwrap_or_else(|e| panic!("round {round}: the store does not load: {e}"));
        // A crash is never mistaken for a hand edit.
        assert_eq!(store.orphaned(), None, "round {round}");
        for n in 1..=acknowledged {
            assert!(holds(&knowledge, n), "round {round}: update {n} was acknowledged but is lost");
        }
    }
    assert!(acknowledged >= 20, "the child made progress ({acknowledged} updates)");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A store with update 1 journaled; `damage` then changes the files on disk (as a crash
/// would). Loading must give the knowledge with update 1, and update 2 journaled after the
/// damage must load too.
fn survives(name: &str, damage: impl FnOnce(&Path, &Knowledge, &mut Store)) {
    let dir = temp_dir(name);
    let path = dir.join("kb.fs");
    let k = Knowledge::parse("base", &base()).unwrap();
    let mut store = Store::create(&path, &k).unwrap();
    let (k, e1) = update(k, 1);
    store.record(&e1).unwrap();
    damage(&path, &k, &mut store);
    let (mut store, loaded) = Store::open(&path).unwrap();
    assert_eq!(loaded, k);
    assert_eq!(store.orphaned(), None);
    assert_eq!(orphans(&dir), Vec::<PathBuf>::new());
    let (k, e2) = update(loaded, 2);
    store.record(&e2).unwrap();
    let (_, loaded) = Store::open(&path).unwrap();
    assert_eq!(loaded, k);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The journals moved aside in `dir`.
fn orphans(dir: &Path) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().contains(".journal.orphaned-"))
        .collect();
    found.sort();
    found
}

/// A save stopped after the rename of its text, as a crash there would stop it: the fresh
/// journal's temporary file cannot be made.
fn save_stopped_after_the_text(path: &Path, store: &mut Store, k: &Knowledge) {
    let mut name = Store::journal_path(path).file_name().unwrap().to_os_string();
    name.push(format!(".tmp{}", std::process::id()));
    let blocker = path.with_file_name(name);
    std::fs::create_dir_all(blocker.join("in-the-way")).unwrap();
    assert!(store.save(k).is_err());
    std::fs::remove_dir_all(&blocker).unwrap();
}

/// `k` (holding update 1) edited by hand on disk: it loads with update 1, and no journal is
/// taken for orphaned. Removes `dir`.
fn edited_by_hand_nothing_is_orphaned(dir: &Path, path: &Path, k: &Knowledge) {
    std::fs::write(path, format!("% edited\n{}", k.save_text())).unwrap();
    let (store, loaded) = Store::open(path).unwrap();
    assert!(holds(&loaded, 1));
    assert_eq!(store.orphaned(), None);
    assert_eq!(orphans(dir), Vec::<PathBuf>::new());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_journal_left_by_a_crash_between_the_renames_of_a_save_is_not_replayed_twice() {
    survives("stale", |path, k, store| {
        save_stopped_after_the_text(path, store, k);
        assert_eq!(std::fs::read_to_string(path).unwrap(), k.save_text(), "the text was saved");
        let journal = std::fs::read_to_string(Store::journal_path(path)).unwrap();
        assert_eq!(journal.lines().count(), 3, "the old journal, its edit and the mark of the save: {journal}");
    });
}

/// A file edited by hand while its journal holds an edit: the journal is moved aside, never
/// dropped, and its edit is carried out again through knowledge acquisition.
#[test]
fn a_journal_orphaned_by_a_hand_edit_is_moved_aside_and_its_edits_replayed() {
    use framescript_runtime::reacquire::reacquire;
    let dir = temp_dir("orphan");
    let path = dir.join("kb.fs");
    let k = Knowledge::parse("base", &base()).unwrap();
    let mut store = Store::create(&path, &k).unwrap();
    let (_, e1) = update(k, 1);
    store.record(&e1).unwrap();
    let journal = std::fs::read(Store::journal_path(&path)).unwrap();
    drop(store);
    let text = std::fs::read_to_string(&path).unwrap().replace("range [no, yes]", "range [no, yes, maybe]");
    std::fs::write(&path, &text).unwrap();

    let (mut store, loaded) = Store::open(&path).unwrap();
    assert!(!holds(&loaded, 1), "the edit was made on another text: it is not replayed");
    assert_eq!(loaded.save_text(), Knowledge::parse("edited", &text).unwrap().save_text());
    let orphan = store.orphaned().expect("the journal is orphaned").clone();
    assert_eq!(orphan.edits, vec![e1.clone()]);
    assert_eq!(orphans(&dir), vec![orphan.path.clone()]);
    assert_eq!(std::fs::read(&orphan.path).unwrap(), journal, "moved whole");
    assert!(!Store::journal_path(&path).exists());
    let notice = orphan.notice(&path);
    assert!(notice.contains("1 correction not yet saved"), "{notice}");
    assert!(notice.contains("thing goal: if this k == k1 then yes because c1"), "{notice}");
    assert!(notice.contains(&format!("fsc train {} --replay {}", path.display(), orphan.path.display())), "{notice}");
    assert_eq!(Store::journal_edits(&orphan.path).unwrap(), vec![e1.clone()]);

    // Carried out again on the new text, and journaled there.
    let (kept, made) = reacquire(&loaded, &e1).unwrap();
    assert!(holds(&kept, 1) && kept.save_text().contains("maybe"));
    store.record(&made).unwrap();
    let (store, reloaded) = Store::open(&path).unwrap();
    assert_eq!(reloaded, kept);
    assert_eq!(store.orphaned(), None);
    // Twice is refused: the rules already decide it.
    let again = reacquire(&reloaded, &e1).unwrap_err();
    assert!(again.to_string().contains("already"), "{again}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_edit_that_no_longer_applies_is_refused_with_the_reason() {
    use framescript_runtime::reacquire::reacquire;
    let k = Knowledge::parse("base", &base()).unwrap();
    let (_, e1) = update(k, 1);
    let text = base().replace("k0, k1, k2", "k0, k2");
    let edited = Knowledge::parse("edited", &text).unwrap();
    let why = reacquire(&edited, &e1).unwrap_err();
    assert!(why.to_string().contains("its case `c1` no longer fits the frames"), "{why}");
    // The same case, but the cornerstone now answers yes: nothing to correct.
    let text = base().replace("if true then no because c0", "if true then yes because c0");
    let why = reacquire(&Knowledge::parse("edited", &text).unwrap(), &e1).unwrap_err();
    assert!(why.to_string().contains("already"), "{why}");
}

/// A hand edit after a save, with nothing journaled since, loses nothing: there is no orphan.
#[test]
fn a_hand_edit_after_a_save_moves_nothing_aside() {
    let dir = temp_dir("edited-after-save");
    let path = dir.join("kb.fs");
    let k = Knowledge::parse("base", &base()).unwrap();
    let mut store = Store::create(&path, &k).unwrap();
    let (k, e1) = update(k, 1);
    store.record(&e1).unwrap();
    store.save(&k).unwrap();
    edited_by_hand_nothing_is_orphaned(&dir, &path, &k);
}

#[test]
fn a_torn_last_line_is_dropped_and_appending_goes_on() {
    survives("torn", |path, _, _| {
        let journal = Store::journal_path(path);
        let mut bytes = std::fs::read(&journal).unwrap();
        bytes.extend_from_slice(b"{\"frame\":\"thi");
        std::fs::write(&journal, &bytes).unwrap();
    });
}

#[test]
fn text_and_json_give_back_the_same_knowledge() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/golden");
    for file in ["rescue_goals.fs", "buildings.fs", "roads.fs", "goal_order.fs", "cylinder.fs", "slot_feeds_slot.fs"] {
        let text = std::fs::read_to_string(golden.join(file)).unwrap();
        let k = Knowledge::parse(file, &text).unwrap();
        let again = Knowledge::parse(file, &k.save_text()).unwrap();
        assert_eq!(again, k, "{file}: text");
        assert_eq!(again.save_text(), k.save_text(), "{file}: the saved text is canonical");
        let json = Knowledge::load_json(file, &k.save_json()).unwrap();
        assert_eq!(json, k, "{file}: JSON");
    }
}

mod trained_knowledge {
    //! Knowledge bases made by random training: saving and loading them gives them back.
    use super::*;
    use proptest::prelude::*;

    const BASE: &str = "\
building ako object with
    fieryness:
        range [unburnt, heating, burning, inferno]
    scouted:
        range [yes, no]
    temperature:
        range number
    goal:
        range [none, scout, douse]
        default none
        if_needed
            if true then none because building0
        if_replaced
            rdr_frame([fieryness, scouted, temperature])
";

    /// A correction: fieryness, scouted and temperature of the instance (a value past the
    /// range is none), the right goal, which offered differences to pick, and whether to
    /// accept changes to stored cases.
    type Correction = (usize, usize, Option<i32>, usize, Vec<usize>, bool);

    fn correction() -> impl Strategy<Value = Correction> {
        (
            0..5usize,
            0..3usize,
            prop::option::of(0..100i32),
            0..3usize,
            prop::collection::vec(0..8usize, 1..3),
            any::<bool>(),
        )
    }

    fn train(corrections: &[Correction]) -> Knowledge {
        let mut k = Knowledge::parse("base", BASE).unwrap();
        for (i, (f, s, t, goal, picks, accept)) in corrections.iter().enumerate() {
            let mut values = Vec::new();
            if *f < 4 {
                values.push(format!("fieryness: {}", ["unburnt", "heating", "burning", "inferno"][*f]));
            }
            if *s < 2 {
                values.push(format!("scouted: {}", ["yes", "no"][*s]));
            }
            if let Some(t) = t {
                values.push(format!("temperature: {t}"));
            }
            let line = format!("frame(b{i}, [building], [{}]);", values.join(", "));
            let Ok(with) = k.with_instance(framescript_runtime::session::parse_instance(&line)) else { continue };
            let goal = ["none", "scout", "douse"][*goal];
            let Ok(p) = with.propose_correction(&correction_line(&format!("correct b{i} goal = {goal}"))) else {
                continue;
            };
            if p.differences.is_empty() {
                continue;
            }
            let picks: Vec<usize> = picks.iter().map(|x| x % p.differences.len()).collect();
            if let Ok(u) = p.apply(&with, &picks, None) {
                if u.changes.is_empty() || *accept {
                    k = u.knowledge;
                }
            }
        }
        k
    }

    fn correction_line(text: &str) -> framescript_runtime::session::Correction {
        match framescript_runtime::session::parse_line(text, 0).unwrap() {
            framescript_runtime::session::Line::Correct(c) => c,
            _ => unreachable!(),
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 96, failure_persistence: None, ..ProptestConfig::default() })]

        #[test]
        fn load_of_save_is_the_same_knowledge(corrections in prop::collection::vec(correction(), 0..12)) {
            let k = train(&corrections);
            let text = k.save_text();
            let loaded = Knowledge::parse("saved", &text).unwrap_or_else(|r| panic!("{r}\n{text}"));
            prop_assert_eq!(&loaded, &k);
            prop_assert_eq!(loaded.save_text(), text);
            let json = Knowledge::load_json("saved.json", &k.save_json()).unwrap();
            prop_assert_eq!(&json, &k);
            // Every case decides the same after loading.
            for case in k.kb().cases.iter() {
                let a = framescript::interp::Interpreter::new(k.kb()).query(case, "goal", &[]).unwrap().value;
                let b = framescript::interp::Interpreter::new(loaded.kb())
                    .query(loaded.kb().case(&case.name).unwrap(), "goal", &[])
                    .unwrap()
                    .value;
                prop_assert_eq!(a, b);
            }
        }
    }
}

#[test]
fn a_live_knowledge_base_journals_each_correction_before_keeping_it() {
    use framescript::kb::Value;
    use framescript_runtime::live::LiveKb;
    let dir = temp_dir("live");
    let path = dir.join("buildings.fs");
    let base =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/golden/train/buildings.base.fs"));
    std::fs::write(&path, base.unwrap()).unwrap();
    let mut kb = LiveKb::open(&path).unwrap();
    kb.create("b1", &["building"], &[("scouted", Value::Atom("no".into()))]).unwrap();
    let p = kb.correct("b1", "goal", &[], Value::Atom("scout".into())).unwrap();
    let u = kb.apply(&p, &[p.find("scouted == no").unwrap()], Some("building1")).unwrap();
    kb.commit(u).unwrap();
    // Not saved, yet loading finds the rule in the journal.
    let (_, loaded) = Store::open(&path).unwrap();
    assert!(loaded.kb().case("building1").is_some());
    kb.save().unwrap();
    let (store, loaded) = Store::open(&path).unwrap();
    assert_eq!(store.pending(), 0);
    assert!(std::fs::read_to_string(&path).unwrap().contains("then scout because building1"));
    assert_eq!(&loaded, kb.knowledge());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A save whose text was written but whose fresh journal was not: the next accepted edit is
/// journaled against the new text, and comes back on load.
#[test]
fn an_edit_after_a_save_that_could_not_start_its_journal_is_kept() {
    let dir = temp_dir("half-save");
    let path = dir.join("kb.fs");
    std::fs::write(&path, base()).unwrap();
    let (mut store, knowledge) = Store::open(&path).unwrap();
    let (knowledge, edit) = update(knowledge, 1);
    store.record(&edit).unwrap();
    // The journal's name taken by a folder: the new journal cannot be put in its place.
    let journal = Store::journal_path(&path);
    std::fs::remove_file(&journal).unwrap();
    std::fs::create_dir_all(journal.join("in-the-way")).unwrap();
    assert!(store.save(&knowledge).is_err());
    assert!(std::fs::read_to_string(&path).unwrap().contains("c1"), "the text was written");
    std::fs::remove_dir_all(&journal).unwrap();
    let (knowledge, edit) = update(knowledge, 2);
    store.record(&edit).unwrap();
    let (_, loaded) = Store::open(&path).unwrap();
    assert!(holds(&loaded, 1) && holds(&loaded, 2));
    assert_eq!(loaded.save_text(), knowledge.save_text());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A crash between the renames of a save, a start without corrections, then a hand edit: the
/// journal left by the crash was replaced at that start, so its saved edit is not taken for an
/// unsaved one.
#[test]
fn a_journal_left_by_a_crash_is_replaced_at_the_next_start() {
    let dir = temp_dir("crash-then-edit");
    let path = dir.join("kb.fs");
    let k = Knowledge::parse("base", &base()).unwrap();
    let mut store = Store::create(&path, &k).unwrap();
    let (k, e1) = update(k, 1);
    store.record(&e1).unwrap();
    save_stopped_after_the_text(&path, &mut store, &k);
    drop(store);
    let (store, loaded) = Store::open(&path).unwrap();
    assert_eq!((loaded, store.orphaned()), (k.clone(), None));
    drop(store);
    edited_by_hand_nothing_is_orphaned(&dir, &path, &k);
}

/// The file gone, its journal holding an edit: making the file anew moves the journal aside.
#[test]
fn creating_a_file_whose_journal_holds_edits_moves_the_journal_aside() {
    let dir = temp_dir("create-over-journal");
    let path = dir.join("kb.fs");
    let k = Knowledge::parse("base", &base()).unwrap();
    let mut store = Store::create(&path, &k).unwrap();
    let (_, e1) = update(k.clone(), 1);
    store.record(&e1).unwrap();
    drop(store);
    std::fs::remove_file(&path).unwrap();
    let store = Store::create(&path, &k).unwrap();
    let orphan = store.orphaned().expect("moved aside");
    assert_eq!(orphan.edits, vec![e1]);
    assert_eq!(orphans(&dir), vec![orphan.path.clone()]);
    let _ = std::fs::remove_dir_all(&dir);
}
