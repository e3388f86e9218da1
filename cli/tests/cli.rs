//! End-to-end runs of `fsc`: outputs, exit codes, JSON.

use std::process::{Command, Output};

fn fsc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fsc"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("fsc runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn check_clean_file_exits_zero() {
    let o = fsc(&["check", "tests/golden/buildings.fs"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn check_errors_exit_one_and_json_has_positions() {
    let o = fsc(&["check", "--message-format", "json", "tests/golden/errors/value_not_in_range.fs"]);
    assert_eq!(o.status.code(), Some(1));
    let lines: Vec<serde_json::Value> = stdout(&o).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 1);
    let d = &lines[0];
    assert_eq!(d["severity"], "error");
    assert_eq!(d["code"], "E0211");
    assert_eq!(d["message"], "`burried` is not in the range of slot `buriedness`");
    assert_eq!(d["file"], "tests/golden/errors/value_not_in_range.fs");
    assert_eq!(d["line"], 9);
    assert_eq!(d["column"], 39);
    assert_eq!(d["help"], "did you mean `buried`?");
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/golden/errors/value_not_in_range.fs"))
            .unwrap();
    let span = [d["span"][0].as_u64().unwrap() as usize, d["span"][1].as_u64().unwrap() as usize];
    assert_eq!(&text[span[0]..span[1]], "burried");
}

#[test]
fn usage_and_io_errors_exit_two() {
    assert_eq!(fsc(&["check", "no/such/file.fs"]).status.code(), Some(2));
    assert_eq!(
        fsc(&["query", "tests/golden/buildings.fs", "--instance", "nobody", "--slot", "goal"]).status.code(),
        Some(2)
    );
    assert_eq!(fsc(&["frobnicate"]).status.code(), Some(2));
}

#[test]
fn query_prints_the_value_alone() {
    let o = fsc(&["query", "tests/golden/buildings.fs", "--instance", "building_2", "--slot", "goal"]);
    assert_eq!(stdout(&o), "douse\n");
    let o = fsc(&["query", "tests/golden/goal_order.fs", "--instance", "order", "--slot", "before(g3, g2)"]);
    assert_eq!(stdout(&o), "true\n");
    let o = fsc(&["query", "tests/golden/cylinder.fs", "--instance", "cyl_1", "--slot", "size"]);
    assert_eq!(stdout(&o), "large\n");
}

#[test]
fn slots_decided_by_rules_feed_other_rules() {
    let q =
        |i: &str, s: &str| stdout(&fsc(&["query", "tests/golden/slot_feeds_slot.fs", "--instance", i, "--slot", s]));
    assert_eq!(q("b1", "danger"), "high\n");
    assert_eq!(q("b1", "goal"), "evacuate(c1)\n");
    // b2's danger comes from its default, and that value feeds the goal's rules.
    assert_eq!(q("b2", "danger"), "low\n");
    assert_eq!(q("b2", "goal"), "none\n");
}

#[test]
fn a_because_naming_no_case_is_an_empty_case() {
    let o = fsc(&["query", "tests/golden/buildings.fs", "--instance", "building_2", "--slot", "goal", "--explain"]);
    assert!(stdout(&o).ends_with("  cornerstone case: case_building_2 (empty)\n"), "{}", stdout(&o));
}

#[test]
fn several_files_are_checked_together_and_fail_if_any_fails() {
    let o =
        fsc(&["check", "tests/golden/buildings.fs", "tests/golden/errors/unknown_slot.fs", "tests/golden/roads.fs"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("frame `human` has no slot `buriednes`"), "{err}");
    assert_eq!(fsc(&["check", "tests/golden/buildings.fs", "tests/golden/roads.fs"]).status.code(), Some(0));
}

#[test]
fn query_explains() {
    let o =
        fsc(&["query", "tests/golden/rescue_goals.fs", "--instance", "human_937073426", "--slot", "goal", "--explain"]);
    assert_eq!(
        stdout(&o),
        "unbury
  rules tried:
      1. if true then none because case0  [true]
      2. if this buriedness == buried then unbury because case_brigade_1  [true]
  last rule evaluated: 2 (true)
  fired: rule 2: if this buriedness == buried then unbury because case_brigade_1
  cornerstone case: case_brigade_1 [buriedness: buried, health: injured, type: agent]
"
    );
}

#[test]
fn eval_decides_each_case() {
    let dir = std::env::temp_dir().join(format!("fsc-eval-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = dir.join("cases.jsonl");
    std::fs::write(
        &cases,
        "{\"scouted\": \"no\"}\n{\"scouted\": \"yes\", \"fieryness\": \"burning\"}\n{\"scouted\": \"yes\"}\n{}\n{\"scouted\": \"maybe\"}\n",
    )
    .unwrap();
    let o = fsc(&[
        "eval",
        "tests/golden/buildings.fs",
        "--frame",
        "building",
        "--slot",
        "goal",
        "--cases",
        cases.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "the last case is outside the range");
    let got: Vec<serde_json::Value> = stdout(&o).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let conclusions: Vec<&serde_json::Value> = got.iter().map(|v| &v["conclusion"]).collect();
    assert_eq!(
        conclusions[..4],
        [
            &serde_json::json!("scout"),
            &serde_json::json!("douse"),
            &serde_json::json!("none"),
            &serde_json::json!("none")
        ]
    );
    assert_eq!(got[1]["cornerstone"], "case_building_2");
    assert!(got[4]["error"].as_str().unwrap().contains("must be one of [yes, no]"));
}

#[test]
fn fmt_check_and_write() {
    let dir = std::env::temp_dir().join(format!("fsc-fmt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("roads.fs");
    std::fs::copy(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/golden/roads.fs"), &file).unwrap();
    let f = file.to_str().unwrap();
    assert_eq!(fsc(&["fmt", "--check", f]).status.code(), Some(1));
    assert_eq!(fsc(&["fmt", "--write", f]).status.code(), Some(0));
    assert_eq!(fsc(&["fmt", "--check", f]).status.code(), Some(0));
    let printed = stdout(&fsc(&["fmt", f]));
    assert_eq!(printed, std::fs::read_to_string(&file).unwrap());
}

#[test]
fn every_subcommand_has_help() {
    for sub in ["check", "fmt", "query", "eval", "demo", "build", "bench", "train"] {
        let o = fsc(&[sub, "--help"]);
        assert_eq!(o.status.code(), Some(0));
        assert!(stdout(&o).contains("Usage: fsc"), "{sub}");
    }
}

fn eval_with(file: &str, frame: &str, slot: &str, cases: &str, backend: &str) -> (Option<i32>, Vec<serde_json::Value>) {
    let dir = std::env::temp_dir().join(format!("fsc-eval-{}-{frame}-{slot}-{backend}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cases.jsonl");
    std::fs::write(&path, cases).unwrap();
    let o =
        fsc(&["eval", file, "--frame", frame, "--slot", slot, "--cases", path.to_str().unwrap(), "--backend", backend]);
    (o.status.code(), stdout(&o).lines().map(|l| serde_json::from_str(l).unwrap()).collect())
}

#[test]
fn every_back_end_agrees_on_the_goal_order_and_on_exists() {
    let cases = "{\"GoalA\": \"g1\", \"GoalB\": \"g2\"}\n{\"GoalA\": \"g2\", \"GoalB\": \"g1\"}\n{\"GoalA\": \"douseGoal\", \"GoalB\": \"scoutGoal\"}\n";
    for backend in ["interp", "jit", "all"] {
        let (code, out) = eval_with("tests/golden/goal_order.fs", "goal_order", "before", cases, backend);
        assert_eq!(code, Some(0), "{backend}");
        let got: Vec<&str> = out.iter().map(|o| o["conclusion"].as_str().unwrap()).collect();
        assert_eq!(got, ["true", "false", "true"], "{backend}");
        let (code, out) = eval_with("tests/golden/rescue_goals.fs", "commander", "goal", "{}\n", backend);
        assert_eq!(code, Some(0), "{backend}");
        assert_eq!(out[0]["conclusion"], "unbury(human_937073426)", "{backend}");
    }
}

#[test]
fn a_rule_set_without_native_form_is_refused_clearly() {
    let o = fsc(&[
        "eval",
        "tests/golden/slot_feeds_slot.fs",
        "--frame",
        "building",
        "--slot",
        "goal",
        "--cases",
        "-",
        "--backend",
        "jit",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        "error: `building.goal` cannot run on the JIT: no native form yet: an `exists` whose test reads `this`\n"
    );
}

#[test]
fn warnings_alone_do_not_fail_a_check() {
    let o = fsc(&["check", "tests/golden/errors/cache_without_rule.fs"]);
    assert_eq!(o.status.code(), Some(0));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("[W0301] Warning"), "{err}");
    assert!(err.ends_with("warning: `tests/golden/errors/cache_without_rule.fs` has 1 warning\n"), "{err}");
}

#[test]
fn bench_reports_every_back_end() {
    let o = fsc(&["bench", "tests/golden/buildings.fs", "--frame", "building", "--slot", "goal", "--entities", "1000"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let out = stdout(&o);
    for line in [
        "building.goal: 5 rules, 4 tests, 1000 entities, Selecting form chosen",
        "compile",
        "interpreter",
        "jit batch",
        "jit per instance",
    ] {
        assert!(out.contains(line), "{line} missing from\n{out}");
    }
    assert_eq!(
        fsc(&["bench", "tests/golden/buildings.fs", "--frame", "nothing", "--slot", "goal"]).status.code(),
        Some(2)
    );
}

#[test]
fn build_needs_something_to_write() {
    let o = fsc(&["build", "tests/golden/buildings.fs"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&o.stderr), "error: say what to write: `-o OUT.o`, `--header OUT.h`, or both\n");
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("fsc-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn train_replays_a_session_into_a_new_file() {
    let dir = scratch("script");
    let out = dir.join("trained.fs");
    let o = fsc(&[
        "train",
        "tests/golden/train/buildings.base.fs",
        "--script",
        "tests/golden/train/buildings.session",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let expected =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/golden/train/buildings.out.fs"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), expected.unwrap());

    // A pick that is not offered: a located error, and nothing written.
    let session = dir.join("bad.session");
    std::fs::write(&session, "frame(b, [building], [scouted: no]);\ncorrect b goal = scout pick scouted == yes\n")
        .unwrap();
    let bad_out = dir.join("bad.fs");
    let o = fsc(&[
        "train",
        "tests/golden/train/buildings.base.fs",
        "--script",
        session.to_str().unwrap(),
        "-o",
        bad_out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr).replace(session.to_str().unwrap(), "bad.session");
    insta::assert_snapshot!(err);
    assert!(!bad_out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `fsc train KB` in a scratch folder on a copy of `tests/golden/buildings.fs`, its input
/// and output piped.
fn interactive_trainer(name: &str) -> (std::path::PathBuf, std::path::PathBuf, std::process::Child) {
    let dir = scratch(name);
    let kb = dir.join("kb.fs");
    std::fs::copy(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/golden/train/buildings.base.fs"), &kb).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_fsc"))
        .args(["train", kb.to_str().unwrap()])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    (dir, kb, child)
}

#[test]
fn train_interactively_journals_and_saves() {
    use std::io::Write;
    let (dir, kb, mut child) = interactive_trainer("interactive");
    let answers = "frame(b1, [building], [scouted: no, fieryness: unburnt]);\nask b1 goal\ncorrect b1 goal = scout\n1\nbuilding1\ny\nframe(b2, [building], [scouted: yes, fieryness: heating]);\ncorrect b2 goal = douse\n9\n2\n\nn\ncorrect b2 goal = douse pick fieryness == heating\nask b2 goal\nquit\n";
    child.stdin.take().unwrap().write_all(answers.as_bytes()).unwrap();
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    let transcript = stdout(&o).replace(kb.to_str().unwrap(), "kb.fs");
    insta::assert_snapshot!(transcript);
    let saved = std::fs::read_to_string(&kb).unwrap();
    assert!(saved.contains("if this scouted == no then scout because building1"), "{saved}");
    assert!(saved.contains("if this fieryness == heating then douse because case_building_1"), "{saved}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn emit_rust_writes_the_code_of_frames() {
    let o = fsc(&["emit-rust", "tests/golden/buildings.fs"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let code = stdout(&o);
    assert!(code.starts_with("// Generated by `fsc emit-rust tests/golden/buildings.fs`. Do not edit."));
    for item in [
        "pub enum BuildingGoal {",
        "pub struct Building {",
        "pub fn decide_goal(&self) -> Option<BuildingGoal>",
        "pub fn goal_batch(",
    ] {
        assert!(code.contains(item), "{item}");
    }
    let dir = scratch("emit-rust");
    let file = dir.join("injuries.fs");
    std::fs::write(
        &file,
        "person ako object with\n    injuries:\n        range [burn, fracture]\n        multivalued true\n        default burn\n    goal:\n        range [none, treat]\n        if_needed\n            if this injuries == burn then treat\n",
    )
    .unwrap();
    let o = fsc(&["emit-rust", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr).ends_with(
            "has no Rust form yet: the multivalued slot `injuries` has rules or a default: no Rust form yet\n"
        ),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A correction journaled, the process killed before it saved, the file edited by hand: the
/// next start moves the journal aside and says what it holds, and `--replay` carries the
/// correction out again on the new text. Nothing is lost, and nothing is applied twice.
#[test]
fn train_keeps_corrections_across_a_hand_edit() {
    use std::io::{BufRead, Write};
    let (dir, kb, mut child) = interactive_trainer("hand-edit");
    let mut stdin = child.stdin.take().unwrap();
    stdin
        .write_all(
            b"frame(b1, [building], [scouted: no]);\ncorrect b1 goal = scout pick scouted == no because building1\n",
        )
        .unwrap();
    let mut lines = std::io::BufReader::new(child.stdout.take().unwrap()).lines();
    assert!(lines.any(|l| l.unwrap().contains("kept")), "the correction is kept");
    child.kill().unwrap();
    child.wait().unwrap();
    let journal = std::fs::read_to_string(kb.with_file_name("kb.fs.journal")).unwrap();
    assert_eq!(journal.lines().count(), 2, "{journal}");

    // Edited by hand: a new value, and a comment.
    let text = std::fs::read_to_string(&kb).unwrap().replace("[yes, no]", "[yes, no, partly]");
    std::fs::write(&kb, format!("% edited by hand\n{text}")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_fsc"))
        .args(["train", kb.to_str().unwrap()])
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let orphan = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().contains("kb.fs.journal.orphaned-"))
        .expect("the journal is moved aside");
    assert_eq!(std::fs::read_to_string(&orphan).unwrap(), journal);
    let err = err.replace(orphan.to_str().unwrap(), "ORPHAN").replace(kb.to_str().unwrap(), "kb.fs");
    assert_eq!(
        err,
        "warning: kb.fs was changed by hand while its journal held 1 correction not yet saved; they were not \
         applied, and the journal was moved to ORPHAN:\n  1. building goal: if this scouted == no then scout \
         because building1\n  to apply them to the new text through knowledge acquisition: fsc train kb.fs \
         --replay ORPHAN\n"
    );
    let saved = std::fs::read_to_string(&kb).unwrap();
    assert!(saved.contains("partly") && !saved.contains("building1"), "{saved}");

    // The command it gave.
    let replay = |expect: i32| {
        let o = fsc(&["train", kb.to_str().unwrap(), "--replay", orphan.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(expect), "{}", String::from_utf8_lossy(&o.stderr));
        (stdout(&o), String::from_utf8_lossy(&o.stderr).replace(kb.to_str().unwrap(), "kb.fs"))
    };
    let (out, err) = replay(0);
    assert_eq!(out, "kept 1: building goal: if this scouted == no then scout because building1\n");
    assert_eq!(err, "1 of 1 correction(s) kept, 0 refused; saved `kb.fs`\n");
    let saved = std::fs::read_to_string(&kb).unwrap();
    assert!(
        saved.contains("partly") && saved.contains("if this scouted == no then scout because building1"),
        "{saved}"
    );
    // Again: the rules decide it already, and nothing is applied twice.
    let (out, _) = replay(1);
    assert!(
        out.starts_with("refused 1: building goal: if this scouted == no then scout because building1\n  "),
        "{out}"
    );
    assert!(out.contains("already"), "{out}");
    assert_eq!(std::fs::read_to_string(&kb).unwrap(), saved);
    let _ = std::fs::remove_dir_all(&dir);
}
