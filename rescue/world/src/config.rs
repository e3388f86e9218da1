//! The RCRS config files (`config/*.cfg`): a key/value store read the way the RCRS kernel reads
//! it (`rescuecore2.config.Config`), with typed getters that say where a bad value was set.
//!
//! Syntax, line by line: everything from `#` on is a comment; blank lines are skipped;
//! `!include FILE` reads FILE (relative to the including file) at that point; otherwise the line
//! is `key: value`, `key : value` or `key=value` (the first `:` or `=` separates), and
//! `key +: value` appends to the key's value with a space. Later settings override earlier ones,
//! so a file included twice (every RCRS file includes `common.cfg`) is simply read twice.
//! Differences from RCRS, on purpose: an include cycle is an error instead of a stack overflow;
//! `key=value` sets the value (RCRS's regular expression makes it append); `${key}` references
//! are not expanded; a boolean that is none of true/t/yes/y/1/false/f/no/n/0 is an error instead
//! of false.

use crate::error::{Error, Result};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// The file that RCRS's start script hands to the kernel; it includes all the others.
pub const KERNEL_FILE: &str = "kernel.cfg";

/// Config values with the file and line that set each one.
#[derive(Debug, Clone, Default)]
pub struct Config {
    entries: HashMap<String, Entry>,
    /// Every file read, in order; entries point into it.
    files: Vec<PathBuf>,
}

#[derive(Debug, Clone)]
struct Entry {
    value: String,
    /// Index into `files`, or `None` for a value set by [`Config::set`].
    file: Option<usize>,
    line: u32,
}

impl Config {
    /// An empty config: every getter returns its default.
    pub fn new() -> Config {
        Config::default()
    }

    /// Reads a config directory: `kernel.cfg` (and what it includes) when there is one,
    /// otherwise every `*.cfg` directly in it, in file-name order.
    pub fn read_dir(dir: &Path) -> Result<Config> {
        let mut config = Config::new();
        let kernel = dir.join(KERNEL_FILE);
        if kernel.is_file() {
            config.read_file(&kernel)?;
            return Ok(config);
        }
        let listing = std::fs::read_dir(dir).map_err(|source| Error::Io { path: dir.to_path_buf(), source })?;
        let mut files = Vec::new();
        for entry in listing {
            let entry = entry.map_err(|source| Error::Io { path: dir.to_path_buf(), source })?;
            let path = entry.path();
            if path.extension().is_some_and(|e| e == "cfg") && path.is_file() {
                files.push(path);
            }
        }
        files.sort();
        for file in files {
            config.read_file(&file)?;
        }
        Ok(config)
    }

    /// Reads one file and everything it includes, on top of the values already set.
    pub fn read_file(&mut self, path: &Path) -> Result<()> {
        let text = read_text(path)?;
        let mut stack = vec![(canonical(path), path.to_path_buf())];
        self.read_text(&text, path, &mut stack)
    }

    /// Reads config text as if it were the file `path` (includes are relative to its folder).
    pub fn read_str(&mut self, text: &str, path: &Path) -> Result<()> {
        let mut stack = vec![(canonical(path), path.to_path_buf())];
        self.read_text(text, path, &mut stack)
    }

    /// `stack` holds the files being read, outermost first, as (identity, path as written).
    fn read_text(&mut self, text: &str, path: &Path, stack: &mut Vec<(PathBuf, PathBuf)>) -> Result<()> {
        let file = self.files.len();
        self.files.push(path.to_path_buf());
        for (number, raw) in text.lines().enumerate() {
            let line = u32::try_from(number + 1).unwrap_or(u32::MAX);
            let content = raw.split('#').next().unwrap_or("").trim();
            if content.is_empty() {
                continue;
            }
            let error = |message: String| Error::Config { path: path.to_path_buf(), line, message };
            if let Some(target) = content.strip_prefix("!include") {
                let target = target.trim();
                if target.is_empty() {
                    return Err(error("!include without a file name".into()));
                }
                let included = path.parent().unwrap_or(Path::new("")).join(target);
                let key = canonical(&included);
                if let Some(start) = stack.iter().position(|(p, _)| *p == key) {
                    let cycle: Vec<String> = stack[start..]
                        .iter()
                        .map(|(_, shown)| shown)
                        .chain([&included])
                        .map(|p| p.display().to_string())
                        .collect();
                    return Err(error(format!("!include {target}: include cycle: {}", cycle.join(" -> "))));
                }
                let text = read_text(&included).map_err(|e| error(format!("!include {target}: {e}")))?;
                stack.push((key, included.clone()));
                self.read_text(&text, &included, stack)?;
                stack.pop();
                continue;
            }
            let Some(at) = content.find([':', '=']) else {
                return Err(error(format!("not a config line (expected `key: value`): {content}")));
            };
            let (mut key, value) = (content[..at].trim(), content[at + 1..].trim());
            let append = key.ends_with('+');
            if append {
                key = key[..key.len() - 1].trim_end();
            }
            if key.is_empty() {
                return Err(error(format!("empty key: {content}")));
            }
            if value.is_empty() {
                return Err(error(format!("{key}: empty value")));
            }
            let value = match self.entries.get(key) {
                Some(old) if append && !old.value.is_empty() => format!("{} {value}", old.value),
                _ => value.to_string(),
            };
            self.entries.insert(key.to_string(), Entry { value, file: Some(file), line });
        }
        Ok(())
    }

    /// Sets a value by hand (e.g. from the command line); it overrides the files.
    pub fn set(&mut self, key: &str, value: &str) {
        self.entries.insert(key.to_string(), Entry { value: value.to_string(), file: None, line: 0 });
    }

    /// The raw value of a key.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.entries.get(key).map(|e| e.value.as_str())
    }

    /// Whether the key is set.
    pub fn contains(&self, key: &str) -> bool {
        self.entries.contains_key(key)
    }

    /// The raw value of a key, or `default`.
    pub fn str_or<'a>(&'a self, key: &str, default: &'a str) -> &'a str {
        self.get(key).unwrap_or(default)
    }

    /// Where a key was last set: the file and the line (`None` if unset or set by hand).
    pub fn location(&self, key: &str) -> Option<(&Path, u32)> {
        let entry = self.entries.get(key)?;
        Some((self.files.get(entry.file?)?.as_path(), entry.line))
    }

    /// Every file read, in reading order (a file included twice appears twice).
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }

    /// The number of keys set.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no key is set.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// All keys, in no particular order.
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.entries.keys().map(String::as_str)
    }

    /// A value parsed as `T`; `expected` describes `T` in the error message.
    pub fn parse<T: FromStr>(&self, key: &str, expected: &str) -> Result<Option<T>> {
        let Some(value) = self.get(key) else { return Ok(None) };
        value.parse().map(Some).map_err(|_| self.bad_value(key, value, expected))
    }

    /// A value parsed as `T`, or `default` when the key is unset.
    pub fn parse_or<T: FromStr>(&self, key: &str, default: T, expected: &str) -> Result<T> {
        Ok(self.parse(key, expected)?.unwrap_or(default))
    }

    /// An integer value.
    pub fn int(&self, key: &str) -> Result<Option<i64>> {
        self.parse(key, "an integer")
    }

    /// An integer value, or `default`.
    pub fn int_or(&self, key: &str, default: i64) -> Result<i64> {
        Ok(self.int(key)?.unwrap_or(default))
    }

    /// A non-negative integer that fits in 32 bits (distances in mm, counts, rates), or `default`.
    pub fn u32_or(&self, key: &str, default: u32) -> Result<u32> {
        self.parse_or(key, default, "a non-negative integer")
    }

    /// A floating-point value.
    pub fn float(&self, key: &str) -> Result<Option<f64>> {
        let value = self.parse::<f64>(key, "a number")?;
        match value {
            Some(v) if !v.is_finite() => Err(self.bad_value(key, self.get(key).unwrap_or(""), "a finite number")),
            _ => Ok(value),
        }
    }

    /// A floating-point value, or `default`.
    pub fn float_or(&self, key: &str, default: f64) -> Result<f64> {
        Ok(self.float(key)?.unwrap_or(default))
    }

    /// A boolean: true/t/yes/y/1 or false/f/no/n/0, in any case.
    pub fn bool(&self, key: &str) -> Result<Option<bool>> {
        let Some(value) = self.get(key) else { return Ok(None) };
        match value.to_ascii_lowercase().as_str() {
            "true" | "t" | "yes" | "y" | "1" => Ok(Some(true)),
            "false" | "f" | "no" | "n" | "0" => Ok(Some(false)),
            _ => Err(self.bad_value(key, value, "a boolean (true or false)")),
        }
    }

    /// A boolean, or `default`.
    pub fn bool_or(&self, key: &str, default: bool) -> Result<bool> {
        Ok(self.bool(key)?.unwrap_or(default))
    }

    /// An error about `key`, located where the key was set.
    pub fn error_at(&self, key: &str, message: String) -> Error {
        match self.location(key) {
            Some((path, line)) => Error::Config { path: path.to_path_buf(), line, message },
            None => Error::Config { path: PathBuf::from("<config>"), line: 0, message },
        }
    }

    fn bad_value(&self, key: &str, value: &str, expected: &str) -> Error {
        self.error_at(key, format!("{key}: expected {expected}, found {value:?}"))
    }
}

/// A file's text; bytes that are not UTF-8 are replaced (RCRS reads with the platform charset).
fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    Ok(String::from_utf8(bytes).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned()))
}

/// The identity of a file for cycle detection (the path itself when it cannot be resolved).
fn canonical(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Config> {
        let mut config = Config::new();
        config.read_str(text, Path::new("/nowhere/test.cfg"))?;
        Ok(config)
    }

    #[test]
    fn separators_comments_and_append() {
        let c = parse(
            "# comment\n a: 1 # trailing\nb=2\nc : three words\nd +: x\nd +: y\n\n  e:f:g\nf = yes\n#!include x.cfg\n",
        )
        .unwrap();
        assert_eq!(c.get("a"), Some("1"));
        assert_eq!(c.get("b"), Some("2"));
        assert_eq!(c.get("c"), Some("three words"));
        assert_eq!(c.get("d"), Some("x y"));
        assert_eq!(c.get("e"), Some("f:g"));
        assert!(c.bool_or("f", false).unwrap());
        assert_eq!(c.int_or("a", 0).unwrap(), 1);
        assert_eq!(c.int_or("missing", 7).unwrap(), 7);
        assert_eq!(c.location("b"), Some((Path::new("/nowhere/test.cfg"), 3)));
        assert_eq!(c.len(), 6);
    }

    #[test]
    fn later_values_override() {
        let c = parse("a: 1\na: 2\n").unwrap();
        assert_eq!(c.int_or("a", 0).unwrap(), 2);
        assert_eq!(c.location("a").map(|l| l.1), Some(2));
    }

    #[test]
    fn bad_lines_and_values() {
        let err = |t: &str| parse(t).unwrap_err().to_string();
        assert_eq!(err("a: 1\nnonsense\n"), "/nowhere/test.cfg:2: not a config line (expected `key: value`): nonsense");
        assert_eq!(err(": 1\n"), "/nowhere/test.cfg:1: empty key: : 1");
        assert_eq!(err("a:\n"), "/nowhere/test.cfg:1: a: empty value");
        assert_eq!(err("!include\n"), "/nowhere/test.cfg:1: !include without a file name");
        let c = parse("n: 1.5\nb: maybe\nf: NaN\n").unwrap();
        assert_eq!(c.int("n").unwrap_err().to_string(), "/nowhere/test.cfg:1: n: expected an integer, found \"1.5\"");
        assert_eq!(c.float_or("n", 0.0).unwrap(), 1.5);
        assert_eq!(
            c.bool("b").unwrap_err().to_string(),
            "/nowhere/test.cfg:2: b: expected a boolean (true or false), found \"maybe\""
        );
        assert_eq!(
            c.float("f").unwrap_err().to_string(),
            "/nowhere/test.cfg:3: f: expected a finite number, found \"NaN\""
        );
        assert_eq!(
            c.u32_or("n", 0).unwrap_err().to_string(),
            "/nowhere/test.cfg:1: n: expected a non-negative integer, found \"1.5\""
        );
    }
}
