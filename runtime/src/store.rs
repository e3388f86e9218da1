//! Saving and loading without losing an accepted update (`docs/language.md`, "Saving, journal and sessions").
//!
//! A knowledge base lives in `KB.fs` (canonical text) beside `KB.fs.journal`. Every accepted
//! update is appended to the journal as one JSON line, behind the line's CRC-32, and synced
//! before it counts as accepted; a damaged line is an error, never half an edit; loading reads
//! the text and replays the journal. The journal's first line holds the length and CRC-32 of
//! the text it extends. A torn last line, from a crash in the middle of an append, was never
//! acknowledged and is ignored.
//!
//! A save marks the journal with the length and CRC-32 of the text it is about to write, then
//! writes a temporary file, syncs it and renames it over `KB.fs` (atomic on POSIX file
//! systems), then starts a fresh journal the same way. So a journal that does not extend the
//! text on disk is one of two things:
//!
//! - left over by a crash between those two renames: the text is the one its last mark
//!   announced, every edit before the mark is in it, and the journal is not replayed;
//! - orphaned: the text was changed by hand while the journal held edits. Its edits were made
//!   on another text, so they are not replayed, and the journal is never overwritten or
//!   dropped: it is moved aside to `KB.fs.journal.orphaned-<unix time>` and the store says
//!   which corrections it holds ([`Store::orphaned`]), to be carried out again through
//!   knowledge acquisition ([`crate::reacquire`], `fsc train KB.fs --replay JOURNAL`).

use crate::edit::Edit;
use crate::knowledge::Knowledge;
use serde::{Deserialize, Serialize};
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{}: {}", .0.display(), .1)]
    Io(PathBuf, io::Error),
    /// The saved text does not check.
    #[error("{0}")]
    Text(crate::knowledge::Rejected),
    /// A journal line is not an edit, or its edit no longer applies.
    #[error("{}:{line}: {message}", .path.display())]
    Journal { path: PathBuf, line: usize, message: String },
}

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

/// The mark a save leaves in the journal before it replaces the text: the text it writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Saving {
    saving: Base,
}

/// A line of a journal after its first.
#[derive(Debug, Clone, PartialEq)]
enum Entry {
    Edit(Box<Edit>),
    Saving(Base),
}

/// A journal as read from disk: the text it extends (`None` when its first line is torn), its
/// entries with their line numbers, and the length of its whole lines.
struct Journal {
    base: Option<Base>,
    entries: Vec<(usize, Entry)>,
    whole: u64,
}

/// The edits of a journal that extended another text than the file's, moved aside unreplayed.
#[derive(Debug, Clone, PartialEq)]
pub struct Orphan {
    /// Where the journal was moved.
    pub path: PathBuf,
    pub edits: Vec<Edit>,
}

impl Orphan {
    /// What a user is told at start: which corrections were not applied, where they are, and
    /// how to apply them to the new text.
    pub fn notice(&self, kb: &Path) -> String {
        let mut out = format!(
            "warning: {} was changed by hand while its journal held {} correction{} not yet saved; \
             they were not applied, and the journal was moved to {}:\n",
            kb.display(),
            self.edits.len(),
            if self.edits.len() == 1 { "" } else { "s" },
            self.path.display()
        );
        for (i, edit) in self.edits.iter().enumerate() {
            out.push_str(&format!("  {}. {}\n", i + 1, edit.describe()));
        }
        out.push_str(&format!(
            "  to apply them to the new text through knowledge acquisition: fsc train {} --replay {}\n",
            kb.display(),
            self.path.display()
        ));
        out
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
    /// The journal found orphaned when this store was opened.
    orphan: Option<Orphan>,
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

    /// Loads `path` and replays its journal. A journal left over by a crash during a save is
    /// not replayed (its edits are in the text); an orphaned one is moved aside (see the
    /// module docs and [`Store::orphaned`]).
    pub fn open(path: &Path) -> Result<(Store, Knowledge), StoreError> {
        let text = fs::read_to_string(path).map_err(io_error(path))?;
        let mut knowledge = Knowledge::parse(&path.display().to_string(), &text).map_err(StoreError::Text)?;
        let journal = Store::journal_path(path);
        let base = Base::of(&text);
        let (mut pending, mut valid, mut orphan) = (0, None, None);
        match Store::read_journal(&journal)? {
            None => {}
            Some(log) if log.base == Some(base) => {
                for (line, entry) in log.entries {
                    if let Entry::Edit(edit) = entry {
                        knowledge = knowledge.apply(&edit).map_err(|e| StoreError::Journal {
                            path: journal.clone(),
                            line,
                            message: e.to_string(),
                        })?;
                        pending += 1;
                    }
                }
                valid = Some(log.whole);
            }
            Some(log) => {
                // Edits after the last mark of a save of this very text are not in it.
                let saved = log.entries.iter().rposition(|(_, e)| *e == Entry::Saving(base)).map_or(0, |i| i + 1);
                let edits: Vec<Edit> = log.entries[saved..]
                    .iter()
                    .filter_map(|(_, e)| match e {
                        Entry::Edit(edit) => Some((**edit).clone()),
                        Entry::Saving(_) => None,
                    })
                    .collect();
                if !edits.is_empty() {
                    orphan = Some(Orphan { path: move_aside(&journal)?, edits });
                }
            }
        }
        let mut store = Store { path: path.to_path_buf(), journal, base, open: None, valid, pending, orphan };
        if store.valid.is_none() && store.journal.exists() {
            // Left by a crash during a save: its edits are in the text. Replaced now, so that a
            // hand edit before the next correction does not take them for unsaved ones. Where
            // it cannot be (a folder without write access), the next correction replaces it.
            let _ = store.write_fresh_journal();
        }
        Ok((store, knowledge))
    }

    /// The edits of any journal (an orphaned one, for instance), whatever text it extends.
    pub fn journal_edits(path: &Path) -> Result<Vec<Edit>, StoreError> {
        let log = Store::read_journal(path)?
            .ok_or_else(|| StoreError::Io(path.to_path_buf(), io::Error::from(io::ErrorKind::NotFound)))?;
        Ok(Store::edits_of(log))
    }

    /// Reads a journal; `None` when there is none.
    fn read_journal(journal: &Path) -> Result<Option<Journal>, StoreError> {
        let log = match fs::read_to_string(journal) {
            Ok(log) => log,
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(StoreError::Io(journal.to_path_buf(), e)),
        };
        let damaged = |line: usize| StoreError::Journal {
            path: journal.to_path_buf(),
            line,
            message: "the line is damaged (its checksum does not match); the journal was not replayed".into(),
        };
        let mut lines = log.split_inclusive('\n').enumerate();
        let header = lines.next().filter(|(_, l)| l.ends_with('\n'));
        let Some((_, header)) = header else { return Ok(Some(Journal { base: None, entries: Vec::new(), whole: 0 })) };
        let json = unseal(header).ok_or_else(|| damaged(1))?;
        let base = serde_json::from_str::<Base>(json).map_err(|_| damaged(1))?;
        let mut whole = header.len() as u64;
        let mut entries = Vec::new();
        for (i, line) in lines {
            if !line.ends_with('\n') {
                break; // torn by a crash during the append: never acknowledged
            }
            whole += line.len() as u64;
            let bad = |message: String| StoreError::Journal { path: journal.to_path_buf(), line: i + 1, message };
            let json = unseal(line).ok_or_else(|| damaged(i + 1))?;
            let entry = match serde_json::from_str::<Saving>(json) {
                Ok(mark) => Entry::Saving(mark.saving),
                Err(_) => Entry::Edit(Box::new(serde_json::from_str(json).map_err(|e| bad(e.to_string()))?)),
            };
            entries.push((i + 1, entry));
        }
        Ok(Some(Journal { base: Some(base), entries, whole }))
    }

    /// The journal this store found orphaned when it was opened: moved aside, its edits not
    /// applied.
    pub fn orphaned(&self) -> Option<&Orphan> {
        self.orphan.as_ref()
    }

    /// Saves `knowledge` as a new file at `path` (replacing one there) with an empty journal.
    /// A journal there that holds edits (its file gone) is moved aside first, as orphaned.
    pub fn create(path: &Path, knowledge: &Knowledge) -> Result<Store, StoreError> {
        let journal = Store::journal_path(path);
        let edits = match Store::read_journal(&journal)? {
            Some(log) => Store::edits_of(log),
            None => Vec::new(),
        };
        let orphan = match edits.is_empty() {
            true => None,
            false => Some(Orphan { path: move_aside(&journal)?, edits }),
        };
        let base = Base::of("");
        let mut store = Store { path: path.to_path_buf(), journal, base, open: None, valid: None, pending: 0, orphan };
        store.save(knowledge)?;
        Ok(store)
    }

    fn edits_of(log: Journal) -> Vec<Edit> {
        log.entries
            .into_iter()
            .filter_map(|(_, e)| match e {
                Entry::Edit(edit) => Some(*edit),
                Entry::Saving(_) => None,
            })
            .collect()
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
        self.append_line(&seal(&serde_json::to_string(edit).expect("an edit always serialises")))?;
        self.pending += 1;
        Ok(())
    }

    /// Appends a whole line to the journal and syncs it; on failure the journal is cut back.
    fn append_line(&mut self, line: &str) -> Result<(), StoreError> {
        let appended = self.append(line);
        if appended.is_err() {
            if let (Some(file), Some(valid)) = (&self.open, self.valid) {
                let _ = file.set_len(valid);
            }
            // Opened afresh, and cut back to `valid`, before the next append.
            self.open = None;
        }
        appended?;
        self.valid = self.valid.map(|v| v + line.len() as u64);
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

    /// Writes the knowledge atomically and starts a fresh journal. A journal holding edits is
    /// first marked with the text about to be written (when it cannot be, nothing is saved), so
    /// that a crash between the two renames is told apart from a hand edit at the next load.
    pub fn save(&mut self, knowledge: &Knowledge) -> Result<(), StoreError> {
        let text = knowledge.save_text();
        let saving = Base::of(&text);
        if self.pending > 0 {
            self.append_line(&seal(&serde_json::to_string(&Saving { saving }).expect("serialises")))?;
        }
        write_atomically(&self.path, text.as_bytes())?;
        // The file holds the new text now: whatever the old journal holds is in it, and the
        // next edit starts a journal of the new text even if starting it here fails.
        self.base = saving;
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

/// Renames an orphaned journal to `JOURNAL.orphaned-<unix time>` (with `-2`, `-3`, ... when
/// that is taken) beside it; gives the new path.
fn move_aside(journal: &Path) -> Result<PathBuf, StoreError> {
    let time = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let name = journal.file_name().unwrap_or_default().to_string_lossy().into_owned();
    let mut aside = journal.with_file_name(format!("{name}.orphaned-{time}"));
    let mut n = 1;
    while aside.exists() {
        n += 1;
        aside = journal.with_file_name(format!("{name}.orphaned-{time}-{n}"));
    }
    fs::rename(journal, &aside).map_err(io_error(journal))?;
    if let Some(dir) = journal.parent().filter(|d| !d.as_os_str().is_empty()) {
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(aside)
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
