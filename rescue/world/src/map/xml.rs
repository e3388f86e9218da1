//! What the GML and scenario readers share: decoding and parsing a file with `roxmltree`, matching
//! elements by namespace URI (prefixes differ between files), and turning a node into an error
//! that names the file, line and column.

use crate::error::{Error, Result};
use roxmltree::{Document, Node};
use std::path::{Path, PathBuf};

/// Reads a whole file.
pub(crate) fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })
}

/// The text of an XML file, which must be UTF-8 (the files declare it).
pub(crate) fn decode<'a>(bytes: &'a [u8], path: &Path) -> Result<&'a str> {
    std::str::from_utf8(bytes).map_err(|e| {
        let valid = &bytes[..e.valid_up_to()];
        let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = valid.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
        let column = String::from_utf8_lossy(&valid[line_start..]).chars().count() + 1;
        Error::Xml {
            path: path.to_path_buf(),
            line: u32::try_from(line).unwrap_or(u32::MAX),
            column: u32::try_from(column).unwrap_or(u32::MAX),
            message: "the file is not valid UTF-8".into(),
        }
    })
}

/// Parses XML; a malformed file gives its first error with its position.
pub(crate) fn parse<'a>(text: &'a str, path: &Path) -> Result<Document<'a>> {
    Document::parse(text).map_err(|e| {
        let mut pos = e.pos();
        if matches!(e, roxmltree::Error::UnclosedRootNode | roxmltree::Error::UnexpectedEndOfStream) {
            // roxmltree puts these at 1:1; the problem is where the text stops.
            let last_line = text.rsplit('\n').next().unwrap_or("");
            let row = text.matches('\n').count() + 1;
            pos = roxmltree::TextPos::new(
                u32::try_from(row).unwrap_or(u32::MAX),
                u32::try_from(last_line.chars().count() + 1).unwrap_or(u32::MAX),
            );
        }
        let mut message = e.to_string();
        // roxmltree ends most messages with " at LINE:COL"; the position goes in front instead.
        let suffix = format!(" at {}:{}", e.pos().row, e.pos().col);
        if message.ends_with(&suffix) {
            message.truncate(message.len() - suffix.len());
        }
        Error::Xml { path: path.to_path_buf(), line: pos.row, column: pos.col, message }
    })
}

/// Whether `node` is the element `name` in namespace `ns`.
pub(crate) fn is(node: Node, ns: &str, name: &str) -> bool {
    node.is_element() && node.tag_name().name() == name && node.tag_name().namespace() == Some(ns)
}

/// The first child element `name` in namespace `ns`.
pub(crate) fn child<'a, 'i>(node: Node<'a, 'i>, ns: &str, name: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|c| is(*c, ns, name))
}

/// The element's name as written, with its prefix.
pub(crate) fn written_name(node: Node) -> String {
    let tag = node.tag_name();
    match tag.namespace().and_then(|ns| node.lookup_prefix(ns)) {
        Some(prefix) if !prefix.is_empty() => format!("{prefix}:{}", tag.name()),
        _ => tag.name().to_string(),
    }
}

/// Builds located errors for one file.
pub(crate) struct Located<'d, 'i> {
    pub doc: &'d Document<'i>,
    pub path: &'d Path,
}

impl Located<'_, '_> {
    /// The line and column where `node` starts.
    pub fn position(&self, node: Node) -> (u32, u32) {
        let pos = self.doc.text_pos_at(node.range().start);
        (pos.row, pos.col)
    }

    /// An error about `node`; `element` names it with its id, e.g. `gml:Edge 103`.
    pub fn invalid(&self, node: Node, element: impl std::fmt::Display, message: impl Into<String>) -> Error {
        let (line, column) = self.position(node);
        Error::Invalid { path: self.path_buf(), line, column, element: element.to_string(), message: message.into() }
    }

    pub fn path_buf(&self) -> PathBuf {
        self.path.to_path_buf()
    }
}

/// Parses an id or count written as a non-negative integer (surrounding spaces allowed).
pub(crate) fn parse_u32(text: &str) -> Option<u32> {
    text.trim().parse().ok()
}
