//! `rescue gen-map` as a user runs it: a preset and explicit counts written and read back by
//! `rescue map-info --json`, overrides, and the errors (stderr, exit 1, nothing on stdout).

use std::process::Command;

fn rescue(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rescue")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

fn info(dir: &str) -> serde_json::Value {
    let (code, out, err) = rescue(&["map-info", dir, "--json"]);
    assert_eq!((code, err.as_str()), (0, ""));
    serde_json::from_str(&out).unwrap()
}

#[test]
fn preset_then_map_info() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("kobe").display().to_string();
    let (code, out, err) = rescue(&["gen-map", "--preset", "kobe", "-o", &dir]);
    assert_eq!((code, err.as_str()), (0, ""));
    assert_eq!(out.lines().count(), 1);
    assert!(
        out.starts_with(&format!("{dir}: 757 buildings (7 refuges, 3 centres, 5 gas stations), 1602 roads (")),
        "{out}"
    );
    assert!(out.contains("200 civilians, 90 agents (36 fire, 27 police, 27 ambulance), 5 fires;"), "{out}");
    assert!(out.trim_end().ends_with("seed 1"), "{out}");
    let json = info(&dir);
    let expected = [
        ("buildings", 757),
        ("roads", 1602),
        ("civilians", 200),
        ("fire_brigades", 36),
        ("police_forces", 27),
        ("ambulance_teams", 27),
        ("refuges", 7),
        ("centres", 3),
        ("gas_stations", 5),
        ("hydrants", 40),
        ("fires", 5),
        ("components", 1),
        ("asymmetric_links", 0),
    ];
    for (key, value) in expected {
        assert_eq!(json[key], value, "{key}");
    }
}

#[test]
fn counts_seed_and_overrides() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().display().to_string();
    let args = ["gen-map", "--buildings", "37", "--roads", "58", "--civilians", "5", "--agents", "3", "--seed", "9"];
    let (code, out, _) = rescue(&[&args[..], &["--refuges", "2", "-o", &dir]].concat());
    assert_eq!(code, 0, "{out}");
    let json = info(&dir);
    for (key, value) in [("buildings", 37), ("roads", 58), ("civilians", 5), ("refuges", 2), ("components", 1)] {
        assert_eq!(json[key], value, "{key}");
    }
    let cfg = std::fs::read_to_string(tmp.path().join("config/common.cfg")).unwrap();
    assert!(cfg.contains("\nrandom.seed: 9\n"), "{cfg}");
    // A preset's counts can be overridden one by one.
    let other = tmp.path().join("m").display().to_string();
    let (code, _, _) =
        rescue(&["gen-map", "--preset", "montreal", "--civilians", "10", "--centres", "6", "-o", &other]);
    assert_eq!(code, 0);
    let json = info(&other);
    for (key, value) in [("buildings", 927), ("roads", 3059), ("civilians", 10), ("centres", 6), ("fire_brigades", 14)]
    {
        assert_eq!(json[key], value, "{key}");
    }
}

#[test]
fn errors_exit_1() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out").display().to_string();
    let (code, out, err) = rescue(&["gen-map", "-b", "3000", "-r", "5", "-o", &dir]);
    assert_eq!((code, out.as_str()), (1, ""));
    assert!(
        err.starts_with("error: 5 road(s) cannot serve 3000 buildings: this city needs at least ")
            && err.ends_with(" roads (or fewer buildings)\n"),
        "{err}"
    );
    assert!(!tmp.path().join("out").exists(), "nothing is written on error");
    let cases: [(&[&str], &str); 5] = [
        (&["gen-map", "-b", "10", "-o", &dir], "error: gen-map needs --preset, or --buildings and --roads\n"),
        (&["gen-map", "--preset", "paris", "-o", &dir], "error: unknown preset \"paris\" (known: kobe, montreal)\n"),
        (&["gen-map", "-b", "10", "-r", "0", "-o", &dir], "error: a city needs at least one road\n"),
        (
            &["gen-map", "-b", "5", "-r", "20", "--refuges", "6", "-o", &dir],
            "error: 6 refuges, centres and gas stations do not fit in 5 buildings\n",
        ),
        (
            &["gen-map", "-b", "5", "-r", "20", "--fires", "6", "-o", &dir],
            "error: 6 fires need as many plain buildings, but only 5 buildings are plain\n",
        ),
    ];
    for (args, expected) in cases {
        let (code, out, err) = rescue(args);
        assert_eq!((code, out.as_str(), err.as_str()), (1, "", expected), "{args:?}");
    }
    // Writing where a file stands.
    let file = tmp.path().join("file");
    std::fs::write(&file, "").unwrap();
    let (code, _, err) = rescue(&["gen-map", "-b", "5", "-r", "20", "-o", &file.display().to_string()]);
    assert_eq!(code, 1);
    assert!(err.starts_with(&format!("error: {}/map: cannot write: ", file.display())), "{err}");
}
