//! An external PDDL planner (`--planner CMD`): a program given the domain and problem files,
//! whose plan is read back as [`PlanStep`]s.
//!
//! The command is split at whitespace (no shell, no quoting): its first word is the program,
//! the rest its first arguments, then come the domain's and the problem's paths; it runs in the
//! problem's directory with no standard input. It must end within the timeout, or it is killed
//! (on Unix with every process it started: it runs in a process group of its own).
//!
//! The plan is read from, in this order:
//!
//! 1. its standard output: the lines that are a step, `(action arg ...)`, optionally numbered
//!    (`0: (move a b c)`, as some planners print) and followed by a bracketed cost
//!    (`(move a b c) [1]`); other lines are taken as the planner's chatter, but a line that
//!    starts with `(` and is no step is an error;
//! 2. else `<problem>.soln`, where pyperplan writes its plan (removed before the run, so an old
//!    one is never read);
//! 3. else `sas_plan` in the problem's directory, where Fast Downward writes its plan, if the
//!    run wrote it (it is not there before, or its time changed).
//!
//! In a plan file every line that is not empty or a `;` comment must be a step. A planner that
//! ends well but gives no plan (pyperplan logs "No solution could be found" and writes no file)
//! gets [`PlanError::NoPlan`] with the end of what it printed; one that exits with an error gets
//! [`PlanError::Failed`]. Names are read case-insensitively, as PDDL has them.

use super::step::{PlanError, PlanStep};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A timeout for external planners: ten kernel steps. A planner run as a process, its files
/// written and read each time, is for experiments and comparisons; the centre's own PDDL
/// planner, over the grounding it keeps, is the one that answers within a step.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(10);

/// An external planner and where its files go.
#[derive(Debug, Clone, PartialEq)]
pub struct External {
    /// The program and its first arguments, split at whitespace.
    pub command: String,
    /// Where the domain and problem files are written.
    pub dir: PathBuf,
    pub timeout: Duration,
}

/// Runs `command domain problem` and reads its plan (see the module docs).
pub fn plan(command: &str, domain: &Path, problem: &Path, timeout: Duration) -> Result<Vec<PlanStep>, PlanError> {
    let mut words = command.split_whitespace();
    let program = words.next().ok_or(PlanError::EmptyCommand)?;
    let cmd = || command.trim().to_string();
    let soln = with_suffix(problem, ".soln");
    let dir = problem.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let sas = dir.join("sas_plan");
    // An old plan must never pass for this run's.
    let _ = std::fs::remove_file(&soln);
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let sas_before = modified(&sas);
    let mut c = Command::new(program);
    c.args(words)
        .arg(absolute(domain))
        .arg(absolute(problem))
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    #[cfg(unix)]
    std::os::unix::process::CommandExt::process_group(&mut c, 0);
    let mut child = c.spawn().map_err(|e| PlanError::Spawn { command: cmd(), error: e.to_string() })?;
    // Read both pipes while the planner runs, so that a full pipe never stalls it.
    let out = reader(child.stdout.take());
    let err = reader(child.stderr.take());
    let deadline = Instant::now() + timeout;
    let mut pause = Duration::from_millis(2);
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if Instant::now() >= deadline => {
                stop(&mut child);
                return Err(PlanError::Timeout { command: cmd(), seconds: timeout.as_secs_f64() });
            }
            Ok(None) => {
                std::thread::sleep(pause.min(deadline.saturating_duration_since(Instant::now())));
                pause = (pause * 2).min(Duration::from_millis(50));
            }
            Err(e) => {
                stop(&mut child);
                return Err(PlanError::Spawn { command: cmd(), error: e.to_string() });
            }
        }
    };
    // A process the planner left behind may hold the pipes open: wait for them a little only.
    let stdout = out.recv_timeout(Duration::from_secs(1)).unwrap_or_default();
    let stderr = err.recv_timeout(Duration::from_secs(1)).unwrap_or_default();
    let output = format!("{stderr}{stdout}");
    if !status.success() {
        return Err(PlanError::Failed { command: cmd(), status: status.to_string(), output });
    }
    let malformed = |source_name: String| {
        move |(line, text)| PlanError::Malformed { command: cmd(), source_name: source_name.clone(), line, text }
    };
    let steps = parse(&stdout, false).map_err(malformed("its output".into()))?;
    if !steps.is_empty() {
        return Ok(steps);
    }
    // `sas_plan` is not ours to remove before the run: it counts if this run wrote it.
    let sas_written = modified(&sas).is_some_and(|t| sas_before != Some(t));
    for (file, fresh) in [(&soln, true), (&sas, sas_written)] {
        if let (true, Ok(text)) = (fresh, std::fs::read_to_string(file)) {
            return parse(&text, true).map_err(malformed(file.display().to_string()));
        }
    }
    Err(PlanError::NoPlan { command: cmd(), output })
}

/// The steps of a plan text. `strict`: every line that is not empty or a comment must be a
/// step; otherwise lines that do not start with `(` are skipped. A bad line is `Err((line
/// number from 1, its text))`.
pub fn parse(text: &str, strict: bool) -> Result<Vec<PlanStep>, (usize, String)> {
    let mut steps = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split(';').next().unwrap_or("").trim();
        // An optional step number, `12:`.
        let line = match line.split_once(':') {
            Some((num, rest)) if !num.is_empty() && num.trim().chars().all(|c| c.is_ascii_digit()) => rest.trim(),
            _ => line,
        };
        // An optional cost after the step, `[1]`.
        let line = match line.rsplit_once('[') {
            Some((step, cost)) if cost.ends_with(']') => step.trim(),
            _ => line,
        };
        if line.is_empty() || (!strict && !line.starts_with('(')) {
            continue;
        }
        steps.push(PlanStep::parse(line).ok_or_else(|| (n + 1, raw.to_string()))?);
    }
    Ok(steps)
}

fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// The planner runs in the problem's directory: relative paths would no longer hold there.
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// A pipe read to its end on a thread; the text arrives on the channel.
fn reader(pipe: Option<impl Read + Send + 'static>) -> mpsc::Receiver<String> {
    let (tx, rx) = mpsc::channel();
    if let Some(mut pipe) = pipe {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            let _ = pipe.read_to_end(&mut bytes);
            let _ = tx.send(String::from_utf8_lossy(&bytes).into_owned());
        });
    } else {
        let _ = tx.send(String::new());
    }
    rx
}

/// Kills the planner and, on Unix, the process group it leads (what it started).
fn stop(child: &mut std::process::Child) {
    #[cfg(unix)]
    {
        // Its own group (`process_group(0)`): the group's id is the planner's pid.
        let group = format!("-{}", child.id());
        let _ = Command::new("kill")
            .args(["-s", "KILL", "--", &group])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status();
    }
    let _ = child.kill();
    let _ = child.wait();
}
