//! The GML reader gives the same map however a file is laid out: the compact form the writer
//! produces (whose round trip `generate.rs` checks), the same indented with CRLF line ends, a
//! byte order mark and comments, and the lists in reverse order (which the reader takes one
//! kind of list at a time).

use rescue_world::generate::{generate, Spec};
use rescue_world::map::write::write_gml;
use rescue_world::map::{gml, Map};
use std::path::Path;

/// Compared part by part: a difference in maps of thousands of areas is too long to print.
fn same_map(a: &Map, b: &Map) {
    assert!(a.nodes() == b.nodes(), "nodes differ");
    assert!(a.edges() == b.edges(), "edges differ");
    assert!(a.areas() == b.areas(), "areas differ");
    assert_eq!(a.bounds(), b.bounds());
    assert!(a.area_indices().all(|i| a.neighbours(i) == b.neighbours(i)), "neighbours differ");
}

/// The generated kobe-sized city's GML, as the writer writes it, and the map read from it.
fn compact() -> (Map, String) {
    let (map, _) = generate(&Spec::preset("kobe").unwrap()).unwrap();
    let mut bytes = Vec::new();
    write_gml(&mut bytes, &map).unwrap();
    (gml::parse(&bytes, Path::new("map.gml")).unwrap(), String::from_utf8(bytes).unwrap())
}

/// The part of `text` from `<rcr:NAME>` to `</rcr:NAME>`, both included.
fn list<'a>(text: &'a str, name: &str) -> &'a str {
    let start = text.find(&format!("<rcr:{name}>")).unwrap();
    let end = text.find(&format!("</rcr:{name}>")).unwrap() + name.len() + 7;
    &text[start..end]
}

#[test]
fn indentation_line_ends_and_comments_change_nothing() {
    let (map, text) = compact();
    let indented = text.replace("><", ">\r\n    <").replace('\n', "\n  <!-- a comment -->\n").replace("\r\n", "\n");
    let mut bytes = b"\xef\xbb\xbf".to_vec();
    bytes.extend(indented.replace('\n', "\r\n").bytes());
    same_map(&map, &gml::parse(&bytes, Path::new("map.gml")).unwrap());
}

#[test]
fn lists_in_any_order() {
    let (map, text) = compact();
    let lists = ["nodelist", "edgelist", "buildinglist", "roadlist"];
    let head = &text[..text.find("<rcr:nodelist>").unwrap()];
    let mut reversed = head.to_string();
    for name in lists.iter().rev() {
        reversed.push_str(list(&text, name));
        reversed.push('\n');
    }
    reversed.push_str("</rcr:map>\n");
    same_map(&map, &gml::parse(reversed.as_bytes(), Path::new("map.gml")).unwrap());
    // An error is still the one the usual order gives: a node defined twice.
    let ids: Vec<&str> = reversed
        .match_indices("<gml:Node gml:id=\"")
        .take(2)
        .map(|(at, _)| {
            let rest = &reversed[at + 18..];
            &rest[..rest.find('"').unwrap()]
        })
        .collect();
    let second = format!("<gml:Node gml:id=\"{}\">", ids[1]);
    let twice = reversed.replacen(&second, &format!("<gml:Node gml:id=\"{}\">", ids[0]), 1);
    let message = gml::parse(twice.as_bytes(), Path::new("map.gml")).unwrap_err().to_string();
    let expected = format!("gml:Node {}: duplicate id (first defined at line", ids[0]);
    assert!(message.contains(&expected), "{message}");
}

#[test]
fn a_byte_order_mark_is_no_column() {
    let text = "\u{feff}<rcr:map xmlns:rcr=\"urn:roborescue:map:gml\"><oops></rcr:map>\n";
    let message = gml::parse(text.as_bytes(), Path::new("map.gml")).unwrap_err().to_string();
    assert_eq!(message, "map.gml:1:51: malformed XML: expected 'oops' tag, not 'rcr:map'");
}
