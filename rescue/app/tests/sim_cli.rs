//! `rescue sim` and `rescue replay` as a user runs them.

use std::process::Command;

const TEST_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");

fn rescue(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rescue")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

#[test]
fn sim_prints_a_line_per_step() {
    let (code, out, err) = rescue(&["sim", TEST_DIR, "--steps", "5", "--seed", "3"]);
    assert_eq!((code, err.as_str()), (0, ""));
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 7, "{out}");
    insta::assert_snapshot!(lines[..6].join("\n"), @r"
     step  fires  buried  blocked   civilians   refuges     score
        1      0       0       30         5/5         0     6.000
        2      0       0       30         5/5         0     6.000
        3      0       0       30         5/5         0     5.999
        4      0       0       29         5/5         0     5.999
        5      0       0       29         5/5         0     5.999
    ");
    assert!(lines[6].starts_with("after 5 steps ("), "{}", lines[6]);
}

#[test]
fn sim_json_gives_one_object_per_step() {
    let (code, out, _) = rescue(&["sim", TEST_DIR, "--steps", "4", "--json"]);
    assert_eq!(code, 0);
    let steps: Vec<serde_json::Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(steps.len(), 4);
    assert_eq!(steps[3]["time"], 4);
    for key in ["fires", "buried", "blocked_roads", "civilians_alive", "civilians_in_refuges", "score"] {
        assert!(steps[0].get(key).is_some(), "{key} in {}", steps[0]);
    }
}

/// The digest at the end of a run and that of the same step restored from history agree.
#[test]
fn replay_restores_the_step_that_sim_reached() {
    let (_, out, _) = rescue(&["sim", TEST_DIR, "--steps", "21", "--seed", "9"]);
    let digest = out.lines().last().unwrap().rsplit(' ').next().unwrap().to_string();
    let (code, text, err) = rescue(&["replay", TEST_DIR, "--seed", "9", "--step", "21"]);
    assert_eq!((code, err.as_str()), (0, ""));
    assert!(text.starts_with("time 21: "), "{text}");
    assert!(text.contains("\nhumans:\n"), "{text}");
    assert_eq!(text.lines().last().unwrap(), format!("world digest {digest}"));
    let (_, json, _) = rescue(&["replay", TEST_DIR, "--seed", "9", "--step", "21", "--json"]);
    let world: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(world["digest"], digest.as_str());
    assert_eq!(world["humans"].as_array().unwrap().len(), 8);
}

#[test]
fn a_preset_runs_without_files() {
    let (code, out, err) = rescue(&["sim", "--preset", "montreal", "--steps", "2"]);
    assert_eq!((code, err.as_str()), (0, ""));
    assert!(out.lines().nth(2).unwrap().trim_start().starts_with("2 "), "{out}");
    assert!(out.contains("/100 civilians alive"), "{out}");
}

#[test]
fn bad_worlds_are_clear_errors() {
    let (code, _, err) = rescue(&["sim", "--preset", "atlantis"]);
    assert_eq!((code, err.as_str()), (1, "error: unknown preset \"atlantis\" (known: kobe, montreal)\n"));
    let (code, _, err) = rescue(&["replay", "/nonexistent/map", "--step", "3"]);
    assert_eq!(code, 1);
    assert!(err.starts_with("error: /nonexistent/map"), "{err}");
}

#[test]
fn pddl_writes_the_problem_and_prints_the_plan() {
    let dir = std::env::temp_dir().join(format!("rescue-pddl-cli-{}", std::process::id()));
    let out = dir.to_str().unwrap();
    let (code, text, err) =
        rescue(&["pddl", TEST_DIR, "--agent", "983", "--goal", "scout", "--target", "255", "-o", out]);
    assert_eq!((code, err.as_str()), (0, ""));
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[..2], [format!("{out}/domain.pddl"), format!("{out}/problem.pddl")]);
    assert!(lines[2..].iter().all(|l| l.starts_with('(') && l.ends_with(')')), "{text}");
    assert!(lines.last().unwrap().contains("building255"), "{text}");
    let problem = std::fs::read_to_string(dir.join("problem.pddl")).unwrap();
    assert!(problem.contains("(:goal"), "{problem}");
    let (code, _, err) = rescue(&["pddl", TEST_DIR, "--agent", "983", "--goal", "fly", "--target", "255", "-o", out]);
    assert_eq!(code, 1);
    assert!(err.starts_with("error: "), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_reader_that_goes_away_is_no_panic() {
    use std::io::Read;
    let mut child = Command::new(env!("CARGO_BIN_EXE_rescue"))
        .args(["replay", "--preset", "kobe", "--step", "3"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(String::from_utf8_lossy(&out.stderr), "");
    assert!(out.status.success());
}
