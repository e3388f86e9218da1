//! The grammar of tags that quick-xml leaves unchecked: names made of name characters (a
//! prefix and a local part), white space between attributes, `=` and quotes around values,
//! nothing after an end tag's name; and attribute values with their entities replaced and
//! white space normalised. Each check gives the byte position, in what it was given, and the
//! message of a fault. Names are checked a byte at a time through a table, since every tag of a
//! file of millions goes through here.

use std::ops::Range;

/// A fault: where, in the checked bytes, and what.
pub(crate) type Fault = (usize, String);

/// An attribute of a start tag, by byte ranges in the tag.
pub(crate) struct Span {
    pub name: Range<usize>,
    pub value: Range<usize>,
    /// The value has no entity reference and no white space to normalise: it is its text.
    pub plain: bool,
}

/// Checks a start tag's content, `name attr="value" ...` (between `<` and `>` or `/>`), and
/// gives the end of its name; its attributes go to `spans`.
pub(crate) fn start_tag(tag: &[u8], spans: &mut Vec<Span>) -> Result<usize, Fault> {
    let name_end = name(tag, 0)?;
    let mut i = name_end;
    loop {
        let after_space = skip_space(tag, i);
        if after_space == tag.len() {
            return Ok(name_end);
        }
        if after_space == i {
            return Err((i, format!("expected a whitespace not '{}'", char_at(tag, i))));
        }
        let name_start = after_space;
        i = name(tag, name_start)?;
        let name_range = name_start..i;
        i = skip_space(tag, i);
        if tag.get(i) != Some(&b'=') {
            return Err((i, format!("expected '=' not '{}'", char_at(tag, i))));
        }
        i = skip_space(tag, i + 1);
        let quote = match tag.get(i) {
            Some(&q @ (b'"' | b'\'')) => q,
            _ => return Err((i, format!("expected a quote not '{}'", char_at(tag, i)))),
        };
        let start = i + 1;
        let mut plain = true;
        let mut end = start;
        loop {
            match tag.get(end) {
                None => return Err((tag.len(), "unexpected end of stream".into())),
                Some(&b) if b == quote => break,
                Some(b'<') => return Err((end, format!("expected '{}' not '<'", char::from(quote)))),
                Some(b'&' | b'\t' | b'\n' | b'\r') => plain = false,
                Some(_) => {}
            }
            end += 1;
        }
        spans.push(Span { name: name_range, value: start..end, plain });
        i = end + 1;
    }
}

/// Checks an end tag's content (between `</` and `>`): a name, then only white space.
pub(crate) fn end_tag(tag: &[u8]) -> Result<(), Fault> {
    let i = skip_space(tag, name(tag, 0)?);
    match tag.get(i) {
        None => Ok(()),
        Some(_) => Err((i, format!("expected '>' not '{}'", char_at(tag, i)))),
    }
}

/// Checks an XML declaration's content after `<?xml` (up to `?>`): attributes, the version first.
pub(crate) fn declaration(content: &[u8]) -> Result<(), Fault> {
    let start = skip_space(content, 0);
    if !content[start..].starts_with(b"version") || start == 0 {
        return Err((start, "expected 'version'".into()));
    }
    // The same grammar as a tag's attributes, after a stand-in name.
    let mut tag = b"xml".to_vec();
    tag.extend_from_slice(content);
    start_tag(&tag, &mut Vec::new()).map(|_| ()).map_err(|(i, m)| (i.saturating_sub(3), m))
}

/// Checks a processing instruction's content: a name first.
pub(crate) fn target(content: &[u8]) -> Result<(), Fault> {
    let end = name(content, 0)?;
    match content.get(end) {
        None => Ok(()),
        Some(b) if b.is_ascii_whitespace() => Ok(()),
        Some(_) => Err((0, "invalid name token".into())),
    }
}

/// An attribute value with entities replaced and white space normalised, appended to `out`;
/// a fault's position counts in `value`.
pub(crate) fn normalize(value: &str, out: &mut String) -> Result<(), Fault> {
    let mut rest = value;
    while let Some(i) = rest.find(['&', '\t', '\n', '\r']) {
        out.push_str(&rest[..i]);
        let at = value.len() - rest.len() + i;
        match rest.as_bytes()[i] {
            b'&' => {
                let Some(length) = rest[i..].find(';') else {
                    return Err((at, "malformed entity reference".into()));
                };
                out.push(entity(&rest[i + 1..i + length]).map_err(|m| (at, m))?);
                rest = &rest[i + length + 1..];
                continue;
            }
            // A line end written "\r\n" is one space.
            b'\r' if rest.as_bytes().get(i + 1) == Some(&b'\n') => {
                out.push(' ');
                rest = &rest[i + 2..];
                continue;
            }
            _ => out.push(' '),
        }
        rest = &rest[i + 1..];
    }
    out.push_str(rest);
    Ok(())
}

/// What the entity reference `&name;` stands for.
pub(crate) fn entity(name: &str) -> Result<char, String> {
    let replaced = match name {
        "lt" => Some('<'),
        "gt" => Some('>'),
        "amp" => Some('&'),
        "apos" => Some('\''),
        "quot" => Some('"'),
        _ => name
            .strip_prefix('#')
            .and_then(|n| match n.strip_prefix('x') {
                Some(hex) => u32::from_str_radix(hex, 16).ok(),
                None => n.parse().ok(),
            })
            .and_then(char::from_u32),
    };
    match replaced {
        Some(c) if is_xml_char(c) => Ok(c),
        Some(c) => Err(format!("a non-XML character {c:?} found")),
        None if name.starts_with('#') => Err("malformed entity reference".into()),
        None => Err(format!("unknown entity reference '{name}'")),
    }
}

/// Whether XML allows `c` in a document.
fn is_xml_char(c: char) -> bool {
    matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{d7ff}' | '\u{e000}'..='\u{fffd}' | '\u{10000}'..)
}

/// How an ASCII byte may appear in a name part.
const START: u8 = 1;
const INSIDE: u8 = 2;

const ASCII_NAME: [u8; 128] = {
    let mut table = [0; 128];
    let mut b = 0;
    while b < 128 {
        let c = b as u8;
        table[b] = if c.is_ascii_alphabetic() || c == b'_' {
            START | INSIDE
        } else if c.is_ascii_digit() || c == b'-' || c == b'.' {
            INSIDE
        } else {
            0
        };
        b += 1;
    }
    table
};

/// The end of the name, `prefix:local` or `local`, that starts at `start`.
fn name(bytes: &[u8], start: usize) -> Result<usize, Fault> {
    let invalid = || (start, "invalid name token".to_string());
    let end = part(bytes, start).ok_or_else(invalid)?;
    if bytes.get(end) != Some(&b':') {
        return Ok(end);
    }
    let end = part(bytes, end + 1).ok_or_else(invalid)?;
    if bytes.get(end) == Some(&b':') {
        return Err(invalid());
    }
    Ok(end)
}

/// The end of the name part (no colon) that starts at `start`, if one does.
fn part(bytes: &[u8], start: usize) -> Option<usize> {
    let rest = bytes.get(start..)?;
    let mut i = match *rest.first()? {
        b if b < 0x80 => usize::from(ASCII_NAME[usize::from(b)] & START != 0),
        _ => char_from(rest, 0).filter(|&(c, _)| is_name_start(c)).map_or(0, |(_, length)| length),
    };
    if i == 0 {
        return None;
    }
    loop {
        // Runs of ASCII name characters, the common case, a table look-up each.
        i += rest[i..].iter().take_while(|&&b| b < 0x80 && ASCII_NAME[usize::from(b)] & INSIDE != 0).count();
        match rest.get(i) {
            Some(&b) if b >= 0x80 => match char_from(rest, i) {
                Some((c, length)) if is_name_char(c) => i += length,
                _ => break,
            },
            _ => break,
        }
    }
    Some(start + i)
}

/// The character that starts at byte `i` of UTF-8 text, and its length.
fn char_from(bytes: &[u8], i: usize) -> Option<(char, usize)> {
    let length = match bytes[i] {
        0xc0..=0xdf => 2,
        0xe0..=0xef => 3,
        _ => 4,
    };
    let c = std::str::from_utf8(bytes.get(i..i + length)?).ok()?.chars().next()?;
    Some((c, length))
}

fn skip_space(bytes: &[u8], mut i: usize) -> usize {
    while bytes.get(i).is_some_and(|b| matches!(b, b' ' | b'\t' | b'\n' | b'\r')) {
        i += 1;
    }
    i
}

/// The character at byte `i`, for a message; `>` past the end, where the tag closed.
fn char_at(bytes: &[u8], i: usize) -> char {
    bytes.get(i..).and_then(|rest| String::from_utf8_lossy(rest).chars().next()).unwrap_or('>')
}

/// A character that may start a name part, beyond ASCII.
fn is_name_start(c: char) -> bool {
    matches!(c,
        'A'..='Z' | '_' | 'a'..='z' | '\u{c0}'..='\u{d6}' | '\u{d8}'..='\u{f6}' | '\u{f8}'..='\u{2ff}'
        | '\u{370}'..='\u{37d}' | '\u{37f}'..='\u{1fff}' | '\u{200c}'..='\u{200d}' | '\u{2070}'..='\u{218f}'
        | '\u{2c00}'..='\u{2fef}' | '\u{3001}'..='\u{d7ff}' | '\u{f900}'..='\u{fdcf}' | '\u{fdf0}'..='\u{fffd}'
        | '\u{10000}'..='\u{effff}')
}

fn is_name_char(c: char) -> bool {
    is_name_start(c) || matches!(c, '-' | '.' | '0'..='9' | '\u{b7}' | '\u{300}'..='\u{36f}' | '\u{203f}'..='\u{2040}')
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(tag: &str) -> Result<Vec<(String, String, bool)>, Fault> {
        let mut spans = Vec::new();
        start_tag(tag.as_bytes(), &mut spans)?;
        Ok(spans.into_iter().map(|s| (tag[s.name].to_string(), tag[s.value].to_string(), s.plain)).collect())
    }

    #[test]
    fn tags() {
        let attribute = |n: &str, v: &str, plain| (n.to_string(), v.to_string(), plain);
        assert_eq!(check("gml:Node"), Ok(vec![]));
        assert_eq!(
            check("gml:Node gml:id=\"1\" a = 'x&amp;'"),
            Ok(vec![attribute("gml:id", "1", true), attribute("a", "x&amp;", false)])
        );
        assert_eq!(check("straße größe=\"1\""), Ok(vec![attribute("größe", "1", true)]));
        assert_eq!(check("a b=\"1\"c=\"2\""), Err((7, "expected a whitespace not 'c'".into())));
        assert_eq!(check("1a"), Err((0, "invalid name token".into())));
        assert_eq!(check("a b"), Err((3, "expected '=' not '>'".into())));
        assert_eq!(check("a b=1"), Err((4, "expected a quote not '1'".into())));
        assert_eq!(check("a b=\"<\""), Err((5, "expected '\"' not '<'".into())));
        assert_eq!(check("a b:1c=\"\""), Err((2, "invalid name token".into())));
        assert_eq!(check("a:b:c"), Err((0, "invalid name token".into())));
        assert_eq!(end_tag(b"gml:Node "), Ok(()));
        assert_eq!(end_tag(b"gml:Nod\n <gml:Point"), Err((9, "expected '>' not '<'".into())));
        assert_eq!(declaration(b" version=\"1.0\" encoding=\"UTF-8\""), Ok(()));
        assert_eq!(declaration(b" versio=\"1.0\""), Err((1, "expected 'version'".into())));
    }

    #[test]
    fn values() {
        let normalized = |v: &str| {
            let mut out = String::new();
            normalize(v, &mut out).map(|()| out)
        };
        assert_eq!(normalized("a\tb\r\nc\rd"), Ok("a b c d".into()));
        assert_eq!(normalized("&lt;&#x41;&#66;&quot;"), Ok("<AB\"".into()));
        assert_eq!(normalized("x&nbsp;"), Err((1, "unknown entity reference 'nbsp'".into())));
        assert_eq!(normalized("x&amp"), Err((1, "malformed entity reference".into())));
        assert_eq!(normalized("&#1;"), Err((0, "a non-XML character '\\u{1}' found".into())));
    }
}
