//! `rescue train` killed with SIGKILL at random moments while it takes corrections, saves and
//! loads rules through its API, round after round on the same rules file: after each kill the
//! file loads and holds every correction the server answered as added. 20 kills; 210 with
//! `FRAMESCRIPT_LONG=1`.
//!
//! The city's own instances allow only a few corrections before the rules decide them all as
//! wanted, so the rules add a frame whose instances each need a rule of their own ([`Drill`]);
//! their corrections take the same way as any other, through the live knowledge base and its
//! journal. Instances are the world, not knowledge, and are not saved: each round loads the
//! rules it reads back with the instances it will correct, and so does every load.

mod support;

use framescript_runtime::store::Store;
use framescript_testkit::crash::{copy_for_check, long, orphaned_journals, temporary_files, Drill, Landed, Schedule};
use serde_json::json;
use std::path::Path;
use std::time::Instant;
use support::{parse, read, Trainer, ANSWER};

/// The rules file as the next start will find it, opened through the store on a copy (so
/// that the next start, not this check, meets what the crash left): it must load, take no
/// crash for a hand edit, and hold every case in `kept`.
fn check(kb: &Path, kept: &[usize], round: usize) {
    let at = copy_for_check(kb);
    let (store, knowledge) = Store::open(&at).unwrap_or_else(|e| panic!("round {round}: the rules does not load: {e}"));
    let orphaned = (store.orphaned(), orphaned_journals(kb.parent().unwrap()));
    assert_eq!(orphaned, (None, 0), "round {round}: a crash taken for a hand edit");
    let lost: Vec<&usize> = kept.iter().filter(|&&n| knowledge.kb().case(&Drill::case(n)).is_none()).collect();
    assert!(lost.is_empty(), "round {round}: corrections {lost:?} were added but are lost");
}

/// The request a round sends: the body of the one that may be killed, and the answer it needs.
enum Request {
    /// Correction `n`: its proposal asked first, then the rule added (killed in the adding).
    Correction(usize),
    Save,
    /// The rules read back and loaded with the instances of the next corrections: written to
    /// the file at once.
    Load,
}

impl Request {
    fn kind(&self) -> &'static str {
        match self {
            Request::Correction(_) => "correction",
            Request::Save => "save",
            Request::Load => "load",
        }
    }
}

/// Sends what comes before `request`'s last call, and gives that call (path and body).
fn prepare(
    trainer: &Trainer,
    drill: &Drill,
    request: &Request,
    next: usize,
    round: usize,
) -> (&'static str, serde_json::Value) {
    match request {
        Request::Correction(n) => {
            let ask = json!({ "instance": Drill::instance_name(*n), "goal": "yes" });
            let (code, proposal) = trainer.post("/api/correct", &ask);
            assert_eq!(code, "HTTP/1.1 200 OK", "round {round}: correction {n}: {proposal}");
            let wanted = drill.condition(*n);
            let pick = proposal["differences"].as_array().and_then(|d| d.iter().position(|d| d["text"] == wanted));
            let pick = pick.unwrap_or_else(|| panic!("round {round}: `{wanted}` is not offered: {proposal}"));
            ("/api/apply", json!({ "proposal": proposal["proposal"], "picks": [pick], "case": Drill::case(*n) }))
        }
        Request::Save => ("/api/save", json!({})),
        Request::Load => {
            let rules = trainer.get("/api/rules");
            let (_, rules) = parse(&rules);
            let instances: Vec<String> = (next..next + 8).map(|n| drill.instance(n)).collect();
            let text = format!("{}\n{}\n", rules["text"].as_str().unwrap_or_default(), instances.join("\n"));
            ("/api/load", json!({ "text": text, "name": "the rules read back" }))
        }
    }
}

#[test]
fn rescue_train_killed_at_random_moments_loses_no_added_correction() {
    let kills = if long() { 210 } else { 20 };
    let dir = tempfile::tempdir().unwrap();
    let kb = dir.path().join("rules.fs");
    let drill = Drill::new(kills * 8 + 8);
    std::fs::write(&kb, format!("{}\n{}", rescue::paper::UNTRAINED, drill.frame())).unwrap();
    let log = dir.path().join("stderr.txt");
    let mut schedule = Schedule::new(0x5eed_7a1e);
    let (mut landed, mut kept, mut answered, mut next) = (Landed::default(), Vec::new(), 0, 1);
    let started = Instant::now();
    for round in 0..kills {
        let mut process = Trainer::start(&kb, std::fs::File::create(&log).unwrap().into());
        let spawned = Instant::now();
        if schedule.killed_starting(&mut process, &mut landed) {
            check(&kb, &kept, round);
            continue;
        }
        let line = process.line(ANSWER, "the address it serves on");
        let line = line.unwrap_or_else(|| {
            panic!("round {round}: rescue train did not start: {}", std::fs::read_to_string(&log).unwrap_or_default())
        });
        schedule.took("start", spawned.elapsed());
        let mut trainer = Trainer::at(process, &line);
        let before_kill = schedule.answered(5);
        for i in 0..=before_kill {
            let request = match schedule.rng().weighted(&[6, 2, 1]) {
                // The instances to correct first.
                _ if i == 0 => Request::Load,
                Some(0) => {
                    next += 1;
                    Request::Correction(next - 1)
                }
                Some(1) => Request::Save,
                _ => Request::Load,
            };
            let (path, body) = prepare(&trainer, &drill, &request, next, round);
            let kind = request.kind();
            let sent = Instant::now();
            let mut stream = trainer.send("POST", path, Some(&body)).unwrap();
            let last = i == before_kill;
            if last {
                std::thread::sleep(schedule.delay(kind));
                trainer.process.kill();
            }
            // Killed, it may have answered first: that answer counts.
            let (code, answer) = read(&mut stream, "").map(|a| parse(&a)).unwrap_or_default();
            match (code.as_str(), last) {
                ("HTTP/1.1 200 OK", _) => {
                    answered += 1;
                    // Its body may be cut short by the kill; the status says it was added.
                    assert!(last || !answer.is_null(), "round {round}: {kind}: an answer without a body");
                    if let Request::Correction(n) = request {
                        let rule = format!("if {} then yes because {}", drill.condition(n), Drill::case(n));
                        assert!(answer.is_null() || answer["rule"] == rule, "round {round}: {answer}");
                        kept.push(n);
                    }
                    if last {
                        landed.count(format!("just after a {kind}"));
                    } else {
                        schedule.took(kind, sent.elapsed());
                    }
                }
                ("", true) => landed.count(format!("in a {kind}")),
                _ => panic!("round {round}: {kind} {body}: {code} {answer}"),
            }
        }
        drop(trainer);
        check(&kb, &kept, round);
    }
    eprintln!(
        "rescue train: {landed}; {} corrections added, {answered} requests answered, in {:.1} s; {} temporary files left by kills",
        kept.len(),
        started.elapsed().as_secs_f64(),
        temporary_files(dir.path())
    );
    assert_eq!(landed.total(), kills);
    assert!(kept.len() >= kills / 2, "the server made progress: {} corrections added", kept.len());
}
