//! Conformance with the reference client: rcrs-core-python's launcher connects a fire brigade,
//! a police force and an ambulance team to `rescue kernel` on the test city, plus one fire
//! brigade too many. Each gets KA_CONNECT_OK, acknowledges and is sensed every step; their
//! moves and the police force's clears act in the simulator, as the kernel's record shows, and
//! the record replays to the kernel's last world; the extra one is told "No more agents".

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");
const STEPS: usize = 8;

/// The Python of the virtual environment `.ci/run` makes for the reference client
/// (`$RCRS_PYTHON` overrides it). `None` (after a note) when it is not there; under CI its
/// absence fails the test.
fn python() -> Option<PathBuf> {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let path =
        std::env::var_os("RCRS_PYTHON").map(PathBuf::from).unwrap_or_else(|| root.join("target/rcrs-venv/bin/python"));
    if path.is_file() {
        return Some(path);
    }
    let message = format!(
        "the reference client's Python is not at {} (set RCRS_PYTHON, or run: python3 -m venv target/rcrs-venv && \
         target/rcrs-venv/bin/pip install 'protobuf==3.20.*' rtree==1.4.1)",
        path.display()
    );
    if std::env::var_os("CI").is_some() {
        panic!("{message}; .ci/run installs it");
    }
    eprintln!("note: skipped: {message}");
    None
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

#[test]
fn the_reference_agents_connect_sense_and_act_through_the_kernel() {
    let Some(python) = python() else { return };
    let client = tempfile::tempdir().unwrap();
    // The launcher writes logs/ where it runs.
    copy_dir(&Path::new(SHARED).join("rcrs/rcrs-core-python"), client.path());
    let record = client.path().join("run.record");
    let mut kernel = Command::new(env!("CARGO_BIN_EXE_rescue"))
        .args(["kernel", &format!("{SHARED}/maps/test"), "--port", "0", "--steps", &STEPS.to_string()])
        .arg("--record")
        .arg(&record)
        .args(["--think-ms", "30000", "--start-after", "120", "--step-when-ready", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut log = BufReader::new(kernel.stderr.take().unwrap());
    let mut first = String::new();
    log.read_line(&mut first).unwrap();
    let port = first.trim().rsplit(':').next().unwrap_or_default().to_string();
    assert!(first.starts_with("kernel: listening on 127.0.0.1:"), "{first}");
    let log_lines = std::thread::spawn(move || log.lines().map_while(Result::ok).collect::<Vec<_>>());
    let mut launcher = Command::new(&python)
        .args(["launcher.py", "-h", "127.0.0.1", "-p", &port, "-fb", "2", "-pf", "1", "-at", "1"])
        .args(["-fs", "0", "-po", "0", "-ac", "0"])
        .current_dir(client.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(s) = kernel.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(300) {
            let _ = kernel.kill();
            panic!("the kernel did not finish");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    // The launcher runs until it is killed; its agents' processes end with their connections.
    let _ = launcher.kill();
    let _ = launcher.wait();
    assert!(status.success());
    let out = std::io::read_to_string(kernel.stdout.take().unwrap()).unwrap();
    let log = log_lines.join().unwrap();
    let lines: Vec<serde_json::Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), STEPS + 1, "{out}");
    for l in &lines[..STEPS] {
        assert_eq!(l["agents"], 3, "{l}");
    }
    let applied =
        |name: &str| lines[..STEPS].iter().map(|l| l["applied_by_command"][name].as_u64().unwrap_or(0)).sum::<u64>();
    assert!(applied("AK_MOVE") > 0, "{out}");
    assert!(applied("AK_CLEAR") > 0, "{out}");
    assert!(log.iter().any(|l| l.contains("no more agents of [FIRE_BRIGADE]")), "{log:?}");
    // Every connected agent logged every step it was sensed.
    let logs = client.path().join("logs");
    for name in ["firebrigadeAgent", "PoliceForceAgent", "AmbulanceTeamAgent"] {
        let text = std::fs::read_to_string(logs.join(format!("{name}.log"))).unwrap();
        for t in 1..=STEPS {
            assert!(
                text.lines().any(|l| l.starts_with("INFO") && l.ends_with(&format!("): {t}"))),
                "{name} at {t}: {text}"
            );
        }
    }
    let fire = std::fs::read_to_string(logs.join("firebrigadeAgent.log")).unwrap();
    assert!(fire.contains("No more agents"), "{fire}");

    // The record: the moves and clears the simulator was given, and a replay to the last step
    // ends in the kernel's last world.
    let recorded = rescue::record::Record::read(&record).unwrap();
    assert_eq!(recorded.steps.len(), STEPS);
    let given = |action: &str| {
        recorded
            .steps
            .iter()
            .flat_map(|s| &s.commands)
            .filter(|c| serde_json::to_value(c).unwrap()["action"] == action)
            .count()
    };
    assert!(given("move") > 0 && given("clear") > 0, "{recorded:?}");
    let replayed = Command::new(env!("CARGO_BIN_EXE_rescue"))
        .args(["replay", "--step", &STEPS.to_string(), "--record"])
        .arg(&record)
        .output()
        .unwrap();
    assert!(replayed.status.success(), "{}", String::from_utf8_lossy(&replayed.stderr));
    let end = &lines[STEPS]["digest"];
    assert!(String::from_utf8_lossy(&replayed.stdout).ends_with(&format!("world digest {}\n", end.as_str().unwrap())));
}
