//! What the kill tests share (the store's, `fsc train`'s and `rescue train`'s): a child process
//! whose output is read line by line within deadlines and which is killed with SIGKILL at a
//! seeded random moment, knowledge that takes as many corrections as a test has rounds, and a
//! tally of where the kills landed.
//!
//! Every wait has a deadline: a child that hangs is killed and the test fails saying what it
//! waited for, instead of hanging the suite.

use splitmix::SplitMix64;
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// Whether the long suites run: `FRAMESCRIPT_LONG` is set.
pub fn long() -> bool {
    std::env::var_os("FRAMESCRIPT_LONG").is_some()
}

/// How long a child may take to die once killed and to close its output.
const REAP: Duration = Duration::from_secs(30);

/// A child process under test, killed when dropped.
pub struct Watched {
    child: Child,
    lines: Receiver<String>,
    what: String,
}

impl Watched {
    /// Spawns `command` with its standard output piped, under the name `what` in failures.
    pub fn spawn(command: &mut Command, what: &str) -> Watched {
        let mut child = command.stdout(Stdio::piped()).spawn().unwrap_or_else(|e| panic!("{what} does not start: {e}"));
        let stdout = child.stdout.take().expect("piped");
        let (send, lines) = mpsc::channel();
        // A thread of its own, so that every read can have a deadline.
        std::thread::spawn(move || {
            let mut reader = BufReader::new(stdout);
            let mut line = Vec::new();
            while reader.read_until(b'\n', &mut line).is_ok_and(|n| n > 0) {
                let text = String::from_utf8_lossy(&line).trim_end_matches(['\n', '\r']).to_string();
                if send.send(text).is_err() {
                    return;
                }
                line.clear();
            }
        });
        Watched { child, lines, what: what.to_string() }
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The child's standard input, when it was piped.
    pub fn stdin(&mut self) -> &mut ChildStdin {
        let what = &self.what;
        self.child.stdin.as_mut().unwrap_or_else(|| panic!("{what}: standard input is not piped"))
    }

    /// The next line of output; `None` at its end. A child silent for `within` is killed, and
    /// the test fails saying that it waited for `waiting_for`.
    pub fn line(&mut self, within: Duration, waiting_for: &str) -> Option<String> {
        match self.lines.recv_timeout(within) {
            Ok(line) => Some(line),
            Err(RecvTimeoutError::Disconnected) => None,
            Err(RecvTimeoutError::Timeout) => {
                self.kill();
                panic!(
                    "{} (pid {}) said nothing for {within:?} while the test waited for {waiting_for}",
                    self.what,
                    self.pid()
                );
            }
        }
    }

    /// Lines until one that `done` accepts, which is given; `None` if the output ends first.
    pub fn until(&mut self, within: Duration, waiting_for: &str, done: impl Fn(&str) -> bool) -> Option<String> {
        let deadline = Instant::now() + within;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let line = self.line(left, waiting_for)?;
            if done(&line) {
                return Some(line);
            }
        }
    }

    /// Kills the child with SIGKILL and reaps it; gives the lines it printed that were not read
    /// yet (acknowledgements printed before it died count).
    pub fn kill(&mut self) -> Vec<String> {
        let _ = self.child.kill();
        let deadline = Instant::now() + REAP;
        loop {
            match self.child.try_wait() {
                Ok(Some(_)) => break,
                Ok(None) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(2)),
                Ok(None) => panic!("{} (pid {}) did not die within {REAP:?} of SIGKILL", self.what, self.pid()),
                Err(e) => panic!("{}: cannot reap it: {e}", self.what),
            }
        }
        let mut rest = Vec::new();
        loop {
            match self.lines.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
                Ok(line) => rest.push(line),
                Err(RecvTimeoutError::Disconnected) => return rest,
                Err(RecvTimeoutError::Timeout) => {
                    panic!(
                        "{}: its output stayed open {REAP:?} after it died (a child of its own holds it?)",
                        self.what
                    )
                }
            }
        }
    }
}

impl Drop for Watched {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Knowledge whose every instance needs a rule of its own, so that corrections never run out:
/// instance `dN` of frame `drill` has one slot set, `sK: vJ` for K and J taken from N; its
/// goal is `no` until corrected to `yes` because `sK == vJ`, with the case `drillN`.
pub struct Drill {
    slots: usize,
    values: usize,
}

impl Drill {
    /// Room for `capacity` corrections, in slots of at most a hundred values (so that the JIT
    /// decides them, as it would a trainer's own slots).
    pub fn new(capacity: usize) -> Drill {
        let values = 100;
        Drill { slots: capacity.div_ceil(values), values }
    }

    /// The first correction is 1.
    pub fn capacity(&self) -> usize {
        self.slots * self.values - 1
    }

    /// The frame, as FrameScript.
    pub fn frame(&self) -> String {
        let values: Vec<String> = (0..self.values).map(|j| format!("v{j}")).collect();
        let mut text = String::from("drill ako object with\n");
        for k in 0..self.slots {
            text.push_str(&format!("    s{k}:\n        range [{}]\n", values.join(", ")));
        }
        text.push_str(
            "    goal:\n        range [no, yes]\n        if_needed\n            if true then no because drill0\n",
        );
        text
    }

    /// Instance `n`'s slot and value.
    pub fn slot(&self, n: usize) -> (String, String) {
        assert!(n >= 1 && n <= self.capacity(), "correction {n} is beyond the drill's {}", self.capacity());
        (format!("s{}", n / self.values), format!("v{}", n % self.values))
    }

    pub fn instance_name(n: usize) -> String {
        format!("d{n}")
    }

    /// Instance `n` declared.
    pub fn instance(&self, n: usize) -> String {
        let (slot, value) = self.slot(n);
        format!("frame({}, [drill], [{slot}: {value}]);", Drill::instance_name(n))
    }

    /// The condition correction `n` picks, as the differences print it (`this sK == vJ`).
    pub fn condition(&self, n: usize) -> String {
        let (slot, value) = self.slot(n);
        format!("this {slot} == {value}")
    }

    /// The cornerstone case correction `n` makes.
    pub fn case(n: usize) -> String {
        format!("drill{n}")
    }
}

/// The files of the knowledge base `kb` (it and its journal) copied into a fresh folder
/// `check` beside it; gives the copy of `kb`. A check opens the copy, so that the next start,
/// not the check, meets what a kill left.
pub fn copy_for_check(kb: &Path) -> PathBuf {
    let dir = kb.with_file_name("check");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let name = kb.file_name().unwrap().to_string_lossy().into_owned();
    for file in [name.clone(), format!("{name}.journal")] {
        let from = kb.with_file_name(&file);
        if from.exists() {
            std::fs::copy(&from, dir.join(&file)).unwrap();
        }
    }
    dir.join(name)
}

/// Journals moved aside as orphaned in `dir` (`NAME.journal.orphaned-TIME`).
pub fn orphaned_journals(dir: &Path) -> usize {
    let names = std::fs::read_dir(dir).into_iter().flatten().flatten();
    names.filter(|e| e.file_name().to_string_lossy().contains(".journal.orphaned-")).count()
}

/// Files in `dir` that a write stopped midway left behind: a save writes a temporary file
/// beside the file it replaces (`NAME.tmpPID`) and renames it.
pub fn temporary_files(dir: &Path) -> usize {
    let names = std::fs::read_dir(dir).into_iter().flatten().flatten();
    names.filter(|e| e.file_name().to_string_lossy().contains(".tmp")).count()
}

/// When a round kills its child: after how many answered requests, and how far into the next
/// one, drawn from one seed. How far is a random share of the time that kind of request has
/// taken so far, and up to half as long again, so that kills land all through it and
/// sometimes just after it was answered.
pub struct Schedule {
    rng: SplitMix64,
    took: BTreeMap<&'static str, Duration>,
}

impl Schedule {
    pub fn new(seed: u64) -> Schedule {
        Schedule { rng: SplitMix64::new(seed), took: BTreeMap::new() }
    }

    pub fn rng(&mut self) -> &mut SplitMix64 {
        &mut self.rng
    }

    /// Requests to see answered before the one the kill falls in: 0 to `most`.
    pub fn answered(&mut self, most: u64) -> usize {
        self.rng.below(most + 1) as usize
    }

    /// Records how long a request of this kind took.
    pub fn took(&mut self, kind: &'static str, time: Duration) {
        let mean = self.took.entry(kind).or_insert(time);
        *mean = (*mean * 3 + time) / 4;
    }

    /// One round in eight: kills `child` while it starts (a random share of the way in, as for
    /// a request), when it opens its files and replaces a journal left by the last kill, and
    /// counts it in `landed`. Whether it did.
    pub fn killed_starting(&mut self, child: &mut Watched, landed: &mut Landed) -> bool {
        if self.rng.below(8) != 0 {
            return false;
        }
        std::thread::sleep(self.delay("start"));
        child.kill();
        landed.count("in a start");
        true
    }

    /// How long after sending a request of this kind to kill.
    pub fn delay(&mut self, kind: &'static str) -> Duration {
        let usual = self.took.get(kind).copied().unwrap_or(Duration::from_millis(20));
        usual.mul_f64(1.5 * self.rng.unit())
    }
}

/// Where the kills of a test landed: in a request of some kind (`correction`, `save`, ...),
/// just after one was answered, or while the child started.
#[derive(Default)]
pub struct Landed(BTreeMap<String, usize>);

impl Landed {
    pub fn count(&mut self, place: impl Into<String>) {
        *self.0.entry(place.into()).or_default() += 1;
    }

    pub fn total(&self) -> usize {
        self.0.values().sum()
    }
}

impl std::fmt::Display for Landed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let parts: Vec<String> = self.0.iter().map(|(place, n)| format!("{n} {place}")).collect();
        write!(f, "{} kills: {}", self.total(), parts.join(", "))
    }
}
