//! `fsc train` killed with SIGKILL at random moments while it keeps corrections and saves, round
//! after round on the same knowledge base: after each kill the knowledge base loads and holds
//! every correction the trainer answered `kept`. 20 kills; 210 with `FRAMESCRIPT_LONG=1`.

use framescript_runtime::store::Store;
use framescript_testkit::crash::{
    copy_for_check, long, orphaned_journals, temporary_files, Drill, Landed, Schedule, Watched,
};
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// How long any answer may take.
const ANSWER: Duration = Duration::from_secs(60);

/// A line of the trainer without the prompts printed before it.
fn said(line: &str) -> &str {
    let mut line = line;
    while let Some(rest) = line.strip_prefix("> ") {
        line = rest;
    }
    line
}

/// What a line acknowledges: a correction kept, a save, or (a failure) anything refused.
fn answer(line: &str) -> Option<&'static str> {
    let line = said(line);
    match line {
        "kept" => Some("correction"),
        _ if line.starts_with("saved `") => Some("save"),
        _ if line.starts_with("error") || line.starts_with("refused") || line.starts_with("nothing changed") => {
            Some("refused")
        }
        _ => None,
    }
}

/// The knowledge base as the next start will find it, opened through the store on a copy (so
/// that the next start, not this check, meets what the crash left): it must load, take no
/// crash for a hand edit, and hold every case in `kept`.
fn check(kb: &Path, kept: &[usize], round: usize) {
    let at = copy_for_check(kb);
    let (store, knowledge) =
        Store::open(&at).unwrap_or_else(|e| panic!("round {round}: the knowledge base does not load: {e}"));
    let orphaned = (store.orphaned(), orphaned_journals(kb.parent().unwrap()));
    assert_eq!(orphaned, (None, 0), "round {round}: a crash taken for a hand edit");
    let lost: Vec<&usize> = kept.iter().filter(|&&n| knowledge.kb().case(&Drill::case(n)).is_none()).collect();
    assert!(lost.is_empty(), "round {round}: corrections {lost:?} were kept but are lost");
}

#[test]
fn fsc_train_killed_at_random_moments_loses_no_kept_correction() {
    let kills = if long() { 210 } else { 20 };
    let dir = std::env::temp_dir().join(format!("fsc-train-crash-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let kb = dir.join("kb.fs");
    let drill = Drill::new(kills * 8);
    std::fs::write(&kb, drill.frame()).unwrap();
    let mut schedule = Schedule::new(0x5eed_f5c7);
    let (mut landed, mut kept, mut saves, mut next) = (Landed::default(), Vec::new(), 0, 1);
    let started = Instant::now();
    for round in 0..kills {
        let mut trainer = Watched::spawn(
            Command::new(env!("CARGO_BIN_EXE_fsc")).arg("train").arg(&kb).stdin(Stdio::piped()).stderr(Stdio::null()),
            "fsc train",
        );
        let spawned = Instant::now();
        if schedule.killed_starting(&mut trainer, &mut landed) {
            check(&kb, &kept, round);
            continue;
        }
        trainer.line(ANSWER, "the trainer to start").expect("the trainer starts");
        schedule.took("start", spawned.elapsed());
        let answered = schedule.answered(5);
        for i in 0..=answered {
            let kind = if schedule.rng().below(4) == 0 { "save" } else { "correction" };
            let command = match kind {
                "save" => "save\n".to_string(),
                _ => {
                    let (slot, value) = drill.slot(next);
                    let name = Drill::instance_name(next);
                    format!(
                        "{}\ncorrect {name} goal = yes pick {slot} == {value} because {}\n",
                        drill.instance(next),
                        Drill::case(next)
                    )
                }
            };
            trainer.stdin().write_all(command.as_bytes()).unwrap();
            let sent = Instant::now();
            if i == answered {
                std::thread::sleep(schedule.delay(kind));
                let rest = trainer.kill();
                let told: Vec<&str> = rest.iter().filter_map(|l| answer(l)).collect();
                assert!(!told.contains(&"refused"), "round {round}: {rest:?}");
                match told.first() {
                    Some(_) => landed.count(format!("just after a {kind}")),
                    None => landed.count(format!("in a {kind}")),
                }
                if told.contains(&"correction") {
                    kept.push(next);
                }
            } else {
                let line = trainer.until(ANSWER, &format!("the answer to {command:?}"), |l| answer(l).is_some());
                let line = line.unwrap_or_else(|| panic!("round {round}: the trainer stopped"));
                assert_eq!(answer(&line), Some(kind), "round {round}: {command:?} got {line:?}");
                schedule.took(kind, sent.elapsed());
                match kind {
                    "save" => saves += 1,
                    _ => kept.push(next),
                }
            }
            if kind == "correction" {
                next += 1;
            }
        }
        check(&kb, &kept, round);
    }
    eprintln!(
        "fsc train: {landed}; {} corrections kept, {saves} saves answered, in {:.1} s; {} temporary files left by kills",
        kept.len(),
        started.elapsed().as_secs_f64(),
        temporary_files(&dir)
    );
    assert_eq!(landed.total(), kills);
    assert!(kept.len() >= kills / 2, "the trainer made progress: {} corrections kept", kept.len());
    let _ = std::fs::remove_dir_all(&dir);
}
