//! Saving and loading without losing an accepted update (LANGUAGE.md 6, and the journal).
//!
//! A knowledge base lives in `KB.fs` (canonical text) beside `KB.fs.journal`. Every accepted
//! update is appended to the journal as one JSON line, behind the line's CRC-32, and synced
//! before it counts as accepted; a damaged line is an error, never half an edit; loading reads the text and replays the journal. A save writes a temporary file,
//! syncs it and renames it over `KB.fs` (atomic on POSIX file systems), then starts a fresh
//! journal the same way. The journal's first line holds the length and CRC-32 of the text it
//! extends, so a journal left over by a crash between those two renames (its edits are already
//! in the new text) is recognised and not replayed twice. A torn last line, from a crash in the
//! middle of an append, was never acknowledged and is ignored.

use crate::edit::Edit;
use crate::knowledge::Knowledge;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

#[derive(Debug)]
pub enum StoreError {
    Io(PathBuf, io::Error),
    /// The saved text does not check.
    Text(crate::knowledge::Rejected),
    /// A journal line is not an edit, or its edit no longer applies.
    Journal {
        path: PathBuf,
        line: usize,
        message: String,
    },
}

impl fmt::Display for StoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StoreError::Io(p, e) => write!(f, "{}: {e}", p.display()),
            StoreError::Text(r) => r.fmt(f),
            StoreError::Journal { path, line, message } => write!(f, "{}:{line}: {message}", path.display()),
        }
    }
}

impl std::error::Error for StoreError {}

/// The first line of a journal: which text it extends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
struct Base {
    base_len: usize,
    base_crc32: u32,
}

impl Base {
    fn of(text: &str) -> Base {
        Base { base_len: text.len(), base_crc32: crc32fast::hash(text.as_bytes()) }
    }
}

/// A knowledge base on disk, with its journal.
pub struct Store {
    path: PathBuf,
    journal: PathBuf,
    /// The text the knowledge was read from or last saved as: what a fresh journal extends.
    base: Base,
    /// The journal, open for appending, once this store has written to it.
    open: Option<File>,
    /// The length of the journal's whole lines when it extends the saved text; `None` when it
    /// is missing or left over from before the last save, and must start afresh.
    valid: Option<u64>,
    /// Edits in the journal since the last save.
    pending: usize,
}

fn io_error(path: &Path) -> impl FnOnce(io::Error) -> StoreError + '_ {
    move |e| StoreError::Io(path.to_path_buf(), e)
}

impl Store {
    pub fn journal_path(path: &Path) -> PathBuf {
        let mut name = path.file_name().unwrap_or_default().to_os_string();
        name.push(".journal");
        path.with_file_name(name)
    }

    /// Loads `path` and replays its journal.
    pub fn open(path: &Path) -> Result<(Store, Knowledge), StoreError> {
        let text = fs::read_to_string(path).map_err(io_error(path))?;
        let mut knowledge = Knowledge::parse(&path.display().to_string(), &text).map_err(StoreError::Text)?;
        let journal = Store::journal_path(path);
        let (mut pending, mut valid) = (0, None);
        match fs::read_to_string(&journal) {
            Ok(log) => {
                let mut lines = log.split_inclusive('\n').enumerate();
                let damaged = |line: usize| StoreError::Journal {
                    path: journal.clone(),
                    line,
                    message: "the line is damaged (its checksum does not match); the journal was not replayed".into(),
                };
                let header = lines.next().filter(|(_, l)| l.ends_with('\n'));
                let base = match header {
                    Some((_, l)) => {
                        let json = unseal(l).ok_or_else(|| damaged(1))?;
                        Some(serde_json::from_str::<Base>(json).map_err(|_| damaged(1))?)
                    }
                    None => None,
                };
                if base == Some(Base::of(&text)) {
                    let mut whole = header.map_or(0, |(_, l)| l.len());
                    for (i, line) in lines {
                        if !line.ends_with('\n') {
                            break; // torn by a crash during the append: never acknowledged
                        }
                        whole += line.len();
                        let bad = |message: String| StoreError::Journal { path: journal.clone(), line: i + 1, message };
                        let json = unseal(line).ok_or_else(|| damaged(i + 1))?;
                        let edit: Edit = serde_json::from_str(json).map_err(|e| bad(e.to_string()))?;
                        knowledge = knowledge.apply(&edit).map_err(|e| bad(e.to_string()))?;
                        pending += 1;
                    }
                    valid = Some(whole as u64);
                }
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(e) => return Err(StoreError::Io(journal, e)),
        }
        let base = Base::of(&text);
        Ok((Store { path: path.to_path_buf(), journal, base, open: None, valid, pending }, knowledge))
    }

    /// Saves `knowledge` as a new file at `path` (replacing one there) with an empty journal.
    pub fn create(path: &Path, knowledge: &Knowledge) -> Result<Store, StoreError> {
        let journal = Store::journal_path(path);
        let base = Base::of("");
        let mut store = Store { path: path.to_path_buf(), journal, base, open: None, valid: None, pending: 0 };
        store.save(knowledge)?;
        Ok(store)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Edits journaled since the last save.
    pub fn pending(&self) -> usize {
        self.pending
    }

    /// Appends an accepted edit to the journal and syncs it; when this returns, the edit
    /// survives a crash. When it fails, the journal is cut back to its last whole line (or,
    /// failing that, will be at the next append), so a half-written edit is never replayed.
    pub fn record(&mut self, edit: &Edit) -> Result<(), StoreError> {
        let line = seal(&serde_json::to_string(edit).expect("an edit always serialises"));
        let appended = self.append(&line);
        if appended.is_err() {
            if let (Some(file), Some(valid)) = (&self.open, self.valid) {
                let _ = file.set_len(valid);
            }
            // Opened afresh, and cut back to `valid`, before the next append.
            self.open = None;
        }
        appended?;
        self.valid = self.valid.map(|v| v + line.len() as u64);
        self.pending += 1;
        Ok(())
    }

    fn append(&mut self, line: &str) -> Result<(), StoreError> {
        if self.open.is_none() {
            if self.valid.is_none() {
                self.write_fresh_journal()?;
            }
            let journal = &self.journal;
            let file = OpenOptions::new().append(true).open(journal).map_err(io_error(journal))?;
            // Drop a torn last line before appending after it.
            file.set_len(self.valid.expect("set above")).map_err(io_error(journal))?;
            self.open = Some(file);
        }
        let file = self.open.as_mut().expect("opened above");
        file.write_all(line.as_bytes()).map_err(io_error(&self.journal))?;
        file.sync_data().map_err(io_error(&self.journal))
    }

    /// Writes the knowledge atomically and starts a fresh journal.
    pub fn save(&mut self, knowledge: &Knowledge) -> Result<(), StoreError> {
        let text = knowledge.save_text();
        write_atomically(&self.path, text.as_bytes())?;
        // The file holds the new text now: whatever the old journal holds is in it, and the
        // next edit starts a journal of the new text even if starting it here fails.
        self.base = Base::of(&text);
        self.open = None;
        self.valid = None;
        self.pending = 0;
        self.write_fresh_journal()
    }

    fn write_fresh_journal(&mut self) -> Result<(), StoreError> {
        let header = seal(&serde_json::to_string(&self.base).expect("serialises"));
        write_atomically(&self.journal, header.as_bytes())?;
        self.valid = Some(header.len() as u64);
        Ok(())
    }
}

/// A journal line: the CRC-32 of its JSON in hex, a space, the JSON, a newline.
fn seal(json: &str) -> String {
    format!("{:08x} {json}\n", crc32fast::hash(json.as_bytes()))
}

/// The JSON of a whole journal line whose checksum matches.
fn unseal(line: &str) -> Option<&str> {
    let (crc, json) = line.strip_suffix('\n')?.split_once(' ')?;
    (u32::from_str_radix(crc, 16).ok()? == crc32fast::hash(json.as_bytes())).then_some(json)
}

/// Writes `bytes` to a temporary file beside `path`, syncs it, renames it over `path` and syncs
/// the directory, so that `path` holds either the old content or the new, never a mixture.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".tmp{}", std::process::id()));
    let tmp = dir.join(name);
    let mut file = File::create(&tmp).map_err(io_error(&tmp))?;
    file.write_all(bytes).map_err(io_error(&tmp))?;
    file.sync_all().map_err(io_error(&tmp))?;
    drop(file);
    fs::rename(&tmp, path).map_err(io_error(path))?;
    // The rename itself is durable once the directory is synced (where directories can be).
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}
