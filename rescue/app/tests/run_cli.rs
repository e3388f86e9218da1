//! `rescue run`, `rescue paper` and `rescue train` as a user runs them.

mod support;

use std::process::Command;
use support::{http, Trainer, TEST_DIR};

fn rescue(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rescue")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

/// A step line with its time column (the 8th) blanked: times differ from run to run.
fn timeless(line: &str) -> String {
    let mut fields: Vec<&str> = line.split_whitespace().collect();
    if fields.len() > 7 && fields[0].parse::<u32>().is_ok() {
        fields[7] = "…";
    }
    fields.join(" ")
}

#[test]
fn run_prints_a_line_per_step_and_a_summary() {
    let (code, out, err) = rescue(&["run", TEST_DIR, "--scenario", "scenario-2017.xml", "--steps", "12"]);
    assert_eq!((code, err.as_str()), (0, ""));
    let lines: Vec<String> = out.lines().map(timeless).collect();
    insta::assert_snapshot!(lines[..13].join("\n"), @r"
    step formulated active achieved failed goals commands centre ms civilians score
    0 48 2 0 0 48 0 … 5/5 (0) 5.980
    1 0 2 0 0 48 0 … 5/5 (0) 5.980
    2 0 2 0 0 48 0 … 5/5 (0) 5.980
    3 0 2 0 0 48 2 … 5/5 (0) 5.980
    4 1 3 2 0 49 3 … 5/5 (0) 5.980
    5 1 3 1 0 50 3 … 5/5 (0) 5.980
    6 2 3 3 0 52 3 … 5/5 (0) 5.961
    7 6 3 2 0 58 3 … 5/5 (0) 5.961
    8 0 3 1 0 58 3 … 5/5 (0) 5.961
    9 3 3 4 0 61 3 … 5/5 (0) 5.961
    10 3 3 3 0 64 3 … 5/5 (0) 5.961
    11 1 3 2 0 65 3 … 5/5 (0) 5.961
    ");
    let summary = &lines[14..];
    assert_eq!(summary[0], "steps 12");
    assert!(summary.iter().any(|l| l.starts_with("goals created ")), "{summary:?}");
    assert!(summary.iter().any(|l| l.starts_with("centre step p50 / p99 / max ")), "{summary:?}");
    assert!(summary.iter().any(|l| l == "late steps 0"), "{summary:?}");
}

/// JSON read as a parser that rejects an object with a repeated key reads it.
struct Strict;

impl<'de> serde::Deserialize<'de> for Strict {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Strict, D::Error> {
        d.deserialize_any(Strict)
    }
}

impl<'de> serde::de::Visitor<'de> for Strict {
    type Value = Strict;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("JSON")
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Strict, A::Error> {
        let mut keys = std::collections::HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            if !keys.insert(key.clone()) {
                return Err(serde::de::Error::custom(format!("the key {key:?} is repeated")));
            }
            map.next_value::<Strict>()?;
        }
        Ok(Strict)
    }

    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Strict, A::Error> {
        while seq.next_element::<Strict>()?.is_some() {}
        Ok(Strict)
    }

    fn visit_bool<E>(self, _: bool) -> Result<Strict, E> {
        Ok(Strict)
    }
    fn visit_i64<E>(self, _: i64) -> Result<Strict, E> {
        Ok(Strict)
    }
    fn visit_u64<E>(self, _: u64) -> Result<Strict, E> {
        Ok(Strict)
    }
    fn visit_f64<E>(self, _: f64) -> Result<Strict, E> {
        Ok(Strict)
    }
    fn visit_str<E>(self, _: &str) -> Result<Strict, E> {
        Ok(Strict)
    }
    fn visit_unit<E>(self) -> Result<Strict, E> {
        Ok(Strict)
    }
}

#[test]
fn the_strict_reader_rejects_a_repeated_key() {
    assert!(serde_json::from_str::<Strict>(r#"{"a":[1,{"b":2,"c":null}],"d":"x"}"#).is_ok());
    let err = serde_json::from_str::<Strict>(r#"{"time":0,"x":{"y":1},"time":0}"#).err().unwrap();
    assert!(err.to_string().contains("\"time\" is repeated"), "{err}");
    assert!(serde_json::from_str::<Strict>(r#"[{"a":1,"a":2}]"#).is_err());
}

#[test]
fn run_json_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let plot = dir.path().join("run.svg");
    let (code, out, err) = rescue(&["run", TEST_DIR, "-n", "8", "--json", "--plot", plot.to_str().unwrap()]);
    assert_eq!((code, err.as_str()), (0, ""));
    for (i, line) in out.lines().enumerate() {
        if let Err(e) = serde_json::from_str::<Strict>(line) {
            panic!("line {}: {e}: {line}", i + 1);
        }
    }
    let values: Vec<serde_json::Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(values.len(), 9);
    for (t, v) in values[..8].iter().enumerate() {
        assert_eq!(v["time"], t);
        for key in ["formulated", "active", "achieved", "failed", "goals_total", "micros", "score", "phases"] {
            assert!(v.get(key).is_some(), "step {t} has no {key}: {v}");
        }
    }
    assert_eq!(values[8]["summary"]["steps"], 8);
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("centre step time"), "{}", &svg[..svg.len().min(200)]);
}

#[test]
fn run_without_arguments_uses_the_kobe_preset_and_the_built_in_rules() {
    let (code, out, err) = rescue(&["run", "-n", "2"]);
    assert_eq!((code, err.as_str()), (0, ""));
    assert!(out.contains("civilians alive"), "{out}");
    assert!(out.lines().nth(1).is_some_and(|l| l.trim_start().starts_with('0')), "{out}");
}

#[test]
fn run_refuses_bad_input_with_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.fs");
    let (code, _, err) = rescue(&["run", TEST_DIR, "--kb", missing.to_str().unwrap(), "-n", "1"]);
    assert_eq!(code, 1);
    assert!(err.starts_with(&format!("error: cannot read {}: ", missing.display())), "{err}");

    let bad = dir.path().join("bad.fs");
    std::fs::write(&bad, "building ako object with\n    goal:\n        range [none, scout\n").unwrap();
    let (code, _, err) = rescue(&["run", TEST_DIR, "--kb", bad.to_str().unwrap(), "-n", "1"]);
    assert_eq!(code, 1);
    assert!(err.contains(&format!("{}:3:", bad.display())), "the error names the line: {err}");

    let (code, _, err) = rescue(&["run", TEST_DIR, "--drop", "1.5", "-n", "1"]);
    assert_eq!((code, err.as_str()), (1, "error: --drop takes a share from 0 to 1, not 1.5\n"));

    // Rules that do not describe the rescue world cannot hold the city.
    let other = dir.path().join("other.fs");
    std::fs::write(&other, "thing ako object with\n    size:\n        range [small, large]\n").unwrap();
    let (code, _, err) = rescue(&["run", TEST_DIR, "--kb", other.to_str().unwrap(), "-n", "1"]);
    assert_eq!(code, 1);
    assert!(err.starts_with("error: the rules cannot hold the city: "), "{err}");
}

#[test]
fn paper_needs_the_test_map() {
    let (code, out, err) = rescue(&["paper", "/nonexistent/test-map"]);
    assert_eq!((code, out.as_str()), (1, ""));
    assert!(err.starts_with("error: ") && err.contains("/nonexistent/test-map"), "{err}");
}

#[test]
fn paper_without_a_map_says_what_it_needs_where_the_shared_maps_are_not() {
    let dir = std::env::temp_dir().join(format!("rescue-paper-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("here")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rescue")).arg("paper").current_dir(dir.join("here")).output().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!((out.status.code(), out.stdout.is_empty()), (Some(1), true), "{err}");
    assert!(
        err.starts_with("error: rescue paper needs the RCRS test map") && err.contains("../shared/maps/test"),
        "{err}"
    );
}

#[test]
fn train_serves_on_loopback_and_streams_each_step() {
    let dir = tempfile::tempdir().unwrap();
    let kb = dir.path().join("trained.fs");
    let trainer = Trainer::serve(&kb);
    assert!(trainer.address.starts_with("127.0.0.1:"), "{}", trainer.address);
    // Without its token, or for another host (DNS rebinding): 403.
    let bare = http(
        &trainer.address,
        &format!("GET /api/rules HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n\r\n", trainer.address),
        "",
    );
    assert!(bare.starts_with("HTTP/1.1 403"), "{bare}");
    let port = trainer.address.rsplit(':').next().unwrap();
    let rebound = format!(
        "GET /api/rules HTTP/1.1\r\nHost: evil.example:{port}\r\nAuthorization: Bearer {}\r\nConnection: close\r\n\r\n",
        trainer.token
    );
    assert!(http(&trainer.address, &rebound, "").starts_with("HTTP/1.1 403"));
    let status = trainer.get("/api/status");
    assert!(status.starts_with("HTTP/1.1 200") && status.contains(r#""running":false"#), "{status}");
    // A knowledge base that did not exist is made from the built-in rules, and kept in.
    assert!(status.contains(&format!(r#""rules_file":"{}""#, kb.display())), "{status}");
    let builtin = rescue_centre::formulate::builtin_knowledge().save_text();
    assert_eq!(std::fs::read_to_string(&kb).unwrap(), builtin);
    let (code, _) = trainer.post("/api/control", &serde_json::json!({ "action": "start", "speed": 20 }));
    assert_eq!(code, "HTTP/1.1 200 OK");
    let events =
        http(&trainer.address, &format!("GET /api/events HTTP/1.1\r\n{}\r\n", trainer.headers()), "\"goals_total\"");
    assert!(events.contains("event: step") && events.contains("\"goals_total\""), "{events}");
}

/// The trainer's correction of building 247: scout it, as it was not scouted.
const SCOUT_RULE: &str = "if this scouted == no then scout because building1";

fn correct_building_247(trainer: &Trainer) {
    let (code, proposal) =
        trainer.post("/api/correct", &serde_json::json!({ "instance": "building_247", "goal": "scout" }));
    assert_eq!(code, "HTTP/1.1 200 OK", "{proposal}");
    let pick = proposal["differences"].as_array().unwrap().iter().position(|d| d["text"] == "this scouted == no");
    let apply = serde_json::json!({ "proposal": proposal["proposal"], "picks": [pick.unwrap()], "case": "building1" });
    let (code, kept) = trainer.post("/api/apply", &apply);
    assert_eq!((code.as_str(), kept["rule"].as_str()), ("HTTP/1.1 200 OK", Some(SCOUT_RULE)));
}

/// A correction journaled, the server killed before a save, the file edited by hand: the next
/// start moves the journal aside and says what it holds (on standard error and in the status),
/// and its correction is carried out again on the new text.
#[test]
fn train_keeps_corrections_across_a_hand_edit() {
    use framescript_runtime::store::Store;
    let dir = tempfile::tempdir().unwrap();
    let kb = dir.path().join("rules.fs");
    std::fs::write(&kb, rescue::paper::UNTRAINED).unwrap();
    {
        let trainer = Trainer::serve(&kb);
        trainer.post("/api/control", &serde_json::json!({ "action": "step" }));
        correct_building_247(&trainer);
    }
    let edited = format!("% edited by hand\n{}", rescue::paper::UNTRAINED);
    std::fs::write(&kb, &edited).unwrap();
    let log = dir.path().join("stderr.txt");
    let trainer = Trainer::serve_telling(&kb, std::fs::File::create(&log).unwrap().into());
    let status = trainer.get("/api/status");
    let body: serde_json::Value = serde_json::from_str(status.split_once("\r\n\r\n").unwrap().1).unwrap();
    let orphan = std::path::PathBuf::from(body["orphaned"]["journal"].as_str().expect("the journal is moved aside"));
    assert!(orphan.starts_with(dir.path()) && orphan.exists(), "{orphan:?}");
    let described = format!("building goal: {SCOUT_RULE}");
    assert_eq!(body["orphaned"]["corrections"], serde_json::json!([described]));
    assert!(!trainer.get("/api/rules").contains(SCOUT_RULE), "made on another text: not replayed");
    let told = std::fs::read_to_string(&log).unwrap();
    assert!(told.contains(&format!("  1. {described}\n")), "{told}");
    assert!(told.contains(&format!("fsc train {} --replay {}", kb.display(), orphan.display())), "{told}");
    drop(trainer);
    // As `fsc train --replay` does it.
    let (mut store, knowledge) = Store::open(&kb).unwrap();
    assert_eq!(store.orphaned(), None, "moved aside once");
    let edits = Store::journal_edits(&orphan).unwrap();
    let (kept, made) = framescript_runtime::reacquire::reacquire(&knowledge, &edits[0]).unwrap();
    store.record(&made).unwrap();
    store.save(&kept).unwrap();
    let saved = std::fs::read_to_string(&kb).unwrap();
    assert!(saved.contains(SCOUT_RULE), "{saved}");
}

#[test]
fn train_keeps_an_accepted_correction_through_a_crash() {
    let dir = tempfile::tempdir().unwrap();
    let kb = dir.path().join("rules.fs");
    std::fs::write(&kb, rescue::paper::UNTRAINED).unwrap();
    let rule = SCOUT_RULE;
    {
        let trainer = Trainer::serve(&kb);
        trainer.post("/api/control", &serde_json::json!({ "action": "step" }));
        let (code, proposal) =
            trainer.post("/api/correct", &serde_json::json!({ "instance": "building_247", "goal": "scout" }));
        assert_eq!(code, "HTTP/1.1 200 OK", "{proposal}");
        let pick = proposal["differences"].as_array().unwrap().iter().position(|d| d["text"] == "this scouted == no");
        let apply =
            serde_json::json!({ "proposal": proposal["proposal"], "picks": [pick.unwrap()], "case": "building1" });
        let (code, kept) = trainer.post("/api/apply", &apply);
        assert_eq!((code.as_str(), kept["rule"].as_str()), ("HTTP/1.1 200 OK", Some(rule)));
        // Killed without a save (SIGKILL when dropped here).
    }
    assert_eq!(std::fs::read_to_string(&kb).unwrap(), rescue::paper::UNTRAINED, "never saved");
    let trainer = Trainer::serve(&kb);
    let rules = trainer.get("/api/rules");
    assert!(rules.contains(rule), "the journal gave the correction back: {rules}");
    assert!(trainer.get("/api/status").contains(r#""journaled":1"#));
}

#[test]
fn train_refuses_a_knowledge_base_that_does_not_check() {
    let dir = tempfile::tempdir().unwrap();
    let kb = dir.path().join("broken.fs");
    std::fs::write(&kb, "building ako object with\n    goal:\n        range [none\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rescue")).args(["train", TEST_DIR, "--kb"]).arg(&kb).output().unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&format!("{}:3:", kb.display())), "{stderr}");
    assert_eq!(std::fs::read_to_string(&kb).unwrap(), "building ako object with\n    goal:\n        range [none\n");
}

#[test]
fn run_plans_through_pddl_or_the_route_search_and_refuses_a_domain_it_cannot_carry_out() {
    for planner in [&[][..], &["--route-search"]] {
        let (code, out, err) = rescue(&[&["run", TEST_DIR, "--steps", "8"][..], planner].concat());
        assert_eq!((code, err.as_str()), (0, ""), "{planner:?}");
        assert!(out.lines().any(|l| l.starts_with("score")), "{out}");
    }
    let (code, _, err) = rescue(&["run", TEST_DIR, "--route-search", "--domain", "rescue.pddl"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot be used with"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dance.pddl");
    let dance = rescue_centre::plan::domain::SHIPPED.replace(
        "  (:action rescue",
        "  (:action dance\n    :parameters (?x - area)\n    :precondition (at ?x)\n    :effect (open ?x))\n\n  (:action rescue",
    );
    std::fs::write(&path, dance).unwrap();
    let (code, out, err) = rescue(&["run", TEST_DIR, "--steps", "8", "--domain", path.to_str().unwrap()]);
    assert_eq!((code, out.as_str()), (1, ""));
    assert!(err.contains("[R0104] Error: `dance` adds nothing the centre can carry out"), "{err}");
    assert!(err.contains("dance.pddl:52:"), "{err}");
    let (code, _, err) = rescue(&["run", TEST_DIR, "--domain", "/nonexistent/rescue.pddl"]);
    assert_eq!(code, 1);
    assert!(err.contains("cannot read /nonexistent/rescue.pddl"), "{err}");
}
