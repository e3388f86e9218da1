//! The namespace declarations in scope while an XML file is walked: each open element's `xmlns`
//! and `xmlns:p` attributes, matched at once against the URIs a reader knows, so that finding an
//! element's namespace is a look-up of its prefix among a handful.

use std::ops::Range;

/// A namespace as resolved for a name.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Ns {
    /// No prefix, and no default namespace for an element.
    None,
    /// One of the URIs the reader was given.
    Known(&'static str),
    /// Some other URI.
    Other,
}

impl Ns {
    /// Whether this is the known namespace `uri`.
    pub fn is(self, uri: &str) -> bool {
        // The readers pass the same constants they gave, so the pointers usually settle it.
        matches!(self, Ns::Known(known) if std::ptr::eq(known, uri) || known == uri)
    }
}

/// The bindings of the open elements; see the module documentation.
pub(crate) struct Scopes {
    known: &'static [&'static str],
    /// The declared prefixes, one after another; the default namespace's is empty.
    prefixes: Vec<u8>,
    bindings: Vec<(Range<usize>, Ns)>,
    /// For each open element, how many bindings and prefix bytes there were before it.
    opened: Vec<(usize, usize)>,
}

impl Scopes {
    pub fn new(known: &'static [&'static str]) -> Scopes {
        Scopes { known, prefixes: Vec::new(), bindings: Vec::new(), opened: Vec::new() }
    }

    /// The URI `uri` as a namespace.
    pub fn namespace(&self, uri: &str) -> Ns {
        self.known.iter().copied().find(|&k| k == uri).map_or(Ns::Other, Ns::Known)
    }

    /// An element starts: its declarations follow.
    pub fn open(&mut self) {
        self.opened.push((self.bindings.len(), self.prefixes.len()));
    }

    /// Binds `prefix` (empty: the default namespace) to `uri` in the element just opened; an
    /// empty `uri` takes the default namespace away.
    pub fn declare(&mut self, prefix: &[u8], uri: &str) {
        let ns = if uri.is_empty() { Ns::None } else { self.namespace(uri) };
        let start = self.prefixes.len();
        self.prefixes.extend_from_slice(prefix);
        self.bindings.push((start..self.prefixes.len(), ns));
    }

    /// The element last opened ends.
    pub fn close(&mut self) {
        if let Some((bindings, prefixes)) = self.opened.pop() {
            self.bindings.truncate(bindings);
            self.prefixes.truncate(prefixes);
        }
    }

    /// The namespace of an element name with this prefix; `None` if it is not declared.
    pub fn element(&self, prefix: Option<&[u8]>) -> Option<Ns> {
        match prefix {
            None => Some(self.find(b"").unwrap_or(Ns::None)),
            Some(prefix) => self.prefixed(prefix),
        }
    }

    /// The namespace of an attribute name with this prefix (none without one); `None` if it is
    /// not declared.
    pub fn attribute(&self, prefix: Option<&[u8]>) -> Option<Ns> {
        match prefix {
            None => Some(Ns::None),
            Some(prefix) => self.prefixed(prefix),
        }
    }

    fn prefixed(&self, prefix: &[u8]) -> Option<Ns> {
        if prefix == b"xml" {
            return Some(Ns::Other);
        }
        self.find(prefix).filter(|&ns| ns != Ns::None)
    }

    /// The innermost binding of `prefix`.
    fn find(&self, prefix: &[u8]) -> Option<Ns> {
        self.bindings.iter().rev().find(|(p, _)| self.prefixes[p.clone()] == *prefix).map(|&(_, ns)| ns)
    }
}

/// A name's prefix, if it has one, and its local part.
pub(crate) fn split(name: &[u8]) -> (Option<&[u8]>, &[u8]) {
    match name.iter().position(|&b| b == b':') {
        Some(colon) => (Some(&name[..colon]), &name[colon + 1..]),
        None => (None, name),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scopes() {
        let mut s = Scopes::new(&["urn:a", "urn:b"]);
        s.open();
        s.declare(b"a", "urn:a");
        s.declare(b"", "urn:b");
        assert_eq!(s.element(None), Some(Ns::Known("urn:b")));
        assert_eq!(s.attribute(None), Some(Ns::None));
        assert_eq!(s.element(Some(b"a")), Some(Ns::Known("urn:a")));
        s.open();
        s.declare(b"a", "urn:other");
        s.declare(b"", "");
        assert_eq!((s.element(Some(b"a")), s.element(None)), (Some(Ns::Other), Some(Ns::None)));
        assert_eq!(s.element(Some(b"c")), None);
        assert_eq!(s.element(Some(b"xml")), Some(Ns::Other));
        s.close();
        assert_eq!((s.element(Some(b"a")), s.element(None)), (Some(Ns::Known("urn:a")), Some(Ns::Known("urn:b"))));
        s.close();
        assert_eq!(s.element(Some(b"a")), None);
        assert_eq!(split(b"gml:Node"), (Some(&b"gml"[..]), &b"Node"[..]));
    }
}
