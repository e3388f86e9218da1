//! The record of a kernel run: what a replay needs to restore any step. A JSON-lines file: a
//! header (where the city came from, the seed and the world's digest at the start), then per
//! step the commands the simulator was given and the world's digest after it. Replaying checks
//! every digest, so a record made with another map, seed or simulator says so rather than
//! restoring a different world.

use rescue_kernel::StepLine;
use rescue_world::sim::{City, Command, Simulation};
use std::io::{BufRead, BufWriter, Write};
use std::path::{Path, PathBuf};

/// What the first line of a record says it is.
pub const RECORD_KIND: &str = "rescue kernel record";
pub const RECORD_VERSION: u32 = 1;

/// Where a run's city came from.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CitySource {
    /// A map directory, with the scenario read instead of the config's.
    Dir { dir: PathBuf, scenario: Option<PathBuf> },
    /// A generated city of a preset.
    Preset { name: String },
}

/// The first line of a record.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RecordHeader {
    pub record: String,
    pub version: u32,
    pub source: CitySource,
    pub seed: u64,
    /// The world's digest at time 0, in hex.
    pub start_digest: String,
}

/// One step of a record.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepRecord {
    pub time: u32,
    pub commands: Vec<Command>,
    pub digest: String,
}

/// A record, read.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub header: RecordHeader,
    pub steps: Vec<StepRecord>,
}

/// Why a record cannot be written, read or replayed.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{}: {error}", .path.display())]
    Io { path: PathBuf, error: std::io::Error },
    #[error("{}:{line}: {message}", .path.display())]
    Bad { path: PathBuf, line: usize, message: String },
    #[error("{}: the record holds steps up to {has}, not {asked}", .path.display())]
    TooShort { path: PathBuf, asked: u32, has: u32 },
    #[error(
        "{}: at step {time} the world's digest is {found}, the record says {recorded}: it was made with another map, \
         seed or simulator",
        .path.display()
    )]
    Diverged { path: PathBuf, time: u32, found: String, recorded: String },
}

/// Writes a record as the run goes.
pub struct Recorder {
    path: PathBuf,
    out: BufWriter<std::fs::File>,
}

impl Recorder {
    pub fn create(path: &Path, source: CitySource, seed: u64, start: &Simulation) -> Result<Recorder, RecordError> {
        let io = |error| RecordError::Io { path: path.to_path_buf(), error };
        let mut r =
            Recorder { path: path.to_path_buf(), out: BufWriter::new(std::fs::File::create(path).map_err(io)?) };
        let header = RecordHeader {
            record: RECORD_KIND.into(),
            version: RECORD_VERSION,
            source,
            seed,
            start_digest: format!("{:016x}", start.world().digest()),
        };
        r.line(&header)?;
        Ok(r)
    }

    /// Records a step, and flushes it: a run cut short keeps the steps it made.
    pub fn step(&mut self, line: &StepLine) -> Result<(), RecordError> {
        let step = StepRecord { time: line.time, commands: line.commands.clone(), digest: line.digest.clone() };
        self.line(&step)
    }

    fn line(&mut self, value: &impl serde::Serialize) -> Result<(), RecordError> {
        let io = |error| RecordError::Io { path: self.path.clone(), error };
        let text = serde_json::to_string(value).map_err(|e| io(std::io::Error::other(e)))?;
        writeln!(self.out, "{text}").and_then(|()| self.out.flush()).map_err(io)
    }
}

impl Record {
    pub fn read(path: &Path) -> Result<Record, RecordError> {
        let file = std::fs::File::open(path).map_err(|error| RecordError::Io { path: path.to_path_buf(), error })?;
        let bad = |line: usize, message: String| RecordError::Bad { path: path.to_path_buf(), line, message };
        let mut lines = std::io::BufReader::new(file).lines();
        let first = match lines.next() {
            Some(l) => l.map_err(|error| RecordError::Io { path: path.to_path_buf(), error })?,
            None => return Err(bad(1, "empty: not a record of `rescue kernel --record`".into())),
        };
        let header: RecordHeader = serde_json::from_str(&first)
            .map_err(|e| bad(1, format!("not a record of `rescue kernel --record`: {e}")))?;
        if header.record != RECORD_KIND || header.version != RECORD_VERSION {
            return Err(bad(
                1,
                format!(
                    "a {:?} of version {}, not a {RECORD_KIND:?} of version {RECORD_VERSION}",
                    header.record, header.version
                ),
            ));
        }
        let mut steps = Vec::new();
        for (i, l) in lines.enumerate() {
            let l = l.map_err(|error| RecordError::Io { path: path.to_path_buf(), error })?;
            let step: StepRecord = serde_json::from_str(&l).map_err(|e| bad(i + 2, e.to_string()))?;
            if step.time != steps.len() as u32 + 1 {
                return Err(bad(i + 2, format!("step {} where step {} was due", step.time, steps.len() + 1)));
            }
            steps.push(step);
        }
        Ok(Record { header, steps })
    }

    /// The simulation of `city` replayed up to step `to`, every digest checked.
    pub fn replay(&self, path: &Path, city: City, to: u32) -> Result<Simulation, RecordError> {
        let has = self.steps.len() as u32;
        if to > has {
            return Err(RecordError::TooShort { path: path.to_path_buf(), asked: to, has });
        }
        let mut sim = Simulation::new(city, self.header.seed);
        let diverged = |time: u32, sim: &Simulation, recorded: &str| {
            let found = format!("{:016x}", sim.world().digest());
            (found != recorded).then(|| RecordError::Diverged {
                path: path.to_path_buf(),
                time,
                found,
                recorded: recorded.into(),
            })
        };
        if let Some(e) = diverged(0, &sim, &self.header.start_digest) {
            return Err(e);
        }
        for step in &self.steps[..to as usize] {
            sim.step(&step.commands);
            if let Some(e) = diverged(step.time, &sim, &step.digest) {
                return Err(e);
            }
        }
        Ok(sim)
    }
}
