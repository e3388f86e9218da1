//! The `rescue` binary as a user runs it: `map-info` in text and JSON, and its errors.

use std::process::Command;

const TEST_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");

fn rescue(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rescue")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

#[test]
fn map_info_text() {
    let (code, out, err) = rescue(&["map-info", TEST_DIR]);
    assert_eq!((code, err.as_str()), (0, ""));
    let first: Vec<&str> = out.lines().take(10).collect();
    assert_eq!(
        first,
        [
            "buildings: 37",
            "roads: 58",
            "nodes: 315",
            "edges: 413",
            "civilians: 5",
            "fire_brigades: 1",
            "police_forces: 1",
            "ambulance_teams: 1",
            "refuges: 2",
            "centres: 0",
        ]
    );
    assert!(out.contains("\ncomponents: 1\n"), "{out}");
    assert!(out.ends_with("bounds_m: -30 -20 135 121\n"), "{out}");
}

#[test]
fn map_info_json() {
    let dir = format!("{TEST_DIR}/map");
    let (code, out, _) = rescue(&["map-info", &dir, "--json"]);
    assert_eq!(code, 0);
    assert_eq!(out.lines().count(), 1);
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let expected = [
        ("buildings", 37),
        ("roads", 58),
        ("nodes", 315),
        ("edges", 413),
        ("civilians", 5),
        ("fire_brigades", 1),
        ("police_forces", 1),
        ("ambulance_teams", 1),
        ("refuges", 2),
        ("centres", 0),
    ];
    for (key, value) in expected {
        assert_eq!(json[key], value, "{key}");
    }
    assert_eq!(json["bounds_m"]["max_y"], 121.0);
}

#[test]
fn map_info_other_scenario() {
    let (code, out, _) = rescue(&["map-info", TEST_DIR, "--scenario", "scenario-2017.xml", "--json"]);
    assert_eq!(code, 0);
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (json["refuges"].as_u64(), json["fires"].as_u64(), json["aftershocks"].as_u64()),
        (Some(1), Some(1), Some(1))
    );
}

#[test]
fn map_info_errors_exit_1_with_the_location() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("map.gml"),
        "<rcr:map xmlns:rcr=\"urn:roborescue:map:gml\">\n  <oops>\n</rcr:map>\n",
    )
    .unwrap();
    let (code, out, err) = rescue(&["map-info", &dir.path().display().to_string()]);
    assert_eq!((code, out.as_str()), (1, ""));
    let expected =
        format!("error: {}/map.gml:3:1: malformed XML: expected 'oops' tag, not 'rcr:map'\n", dir.path().display());
    assert_eq!(err, expected);
    let (code, _, err) = rescue(&["map-info", "/definitely/not/here"]);
    assert_eq!(code, 1);
    assert_eq!(err, "error: /definitely/not/here: cannot read: No such file or directory (os error 2)\n");
}
