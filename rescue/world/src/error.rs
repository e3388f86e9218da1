//! The loader's error type. Every error names the file it comes from and, when the input is at
//! fault, the line, the column and the element (with its id), so that a map can be fixed by hand
//! without a debugger. Loading never panics: anything a file can contain ends up here.

use std::path::PathBuf;

/// Why a map directory, a map, a scenario or a config could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read (missing, unreadable, a directory...).
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The directory holds neither the map file nor a `map/` folder.
    #[error("{}: not an RCRS map directory: it holds neither {file} nor a map/ folder", dir.display())]
    NotAMapDir { dir: PathBuf, file: String },
    /// The file is not well-formed XML (or not UTF-8).
    #[error("{}:{line}:{column}: malformed XML: {message}", path.display())]
    Xml { path: PathBuf, line: u32, column: u32, message: String },
    /// A well-formed file whose content is wrong: `element` is the element and its id, e.g.
    /// `gml:Edge 103` or `scenario:refuge`.
    #[error("{}:{line}:{column}: {element}: {message}", path.display())]
    Invalid { path: PathBuf, line: u32, column: u32, element: String, message: String },
    /// A problem of a whole file rather than of one element (e.g. a map too large for millimetres).
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
    /// A config line that cannot be parsed, a bad include, or a value of the wrong type; `line` is
    /// the line that set the value.
    #[error("{}:{line}: {message}", path.display())]
    Config { path: PathBuf, line: u32, message: String },
}

/// The loader's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
