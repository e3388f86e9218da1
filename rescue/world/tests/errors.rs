//! Every kind of bad input gives one exact, located message (file, line, column, element, id),
//! never a panic. Each case writes a small hand-made map directory to a temporary folder; the
//! folder's path is replaced by `DIR` in the messages.

use rescue_world::{load, load_with, LoadOptions};
use std::fs;
use std::path::Path;

const HEAD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<rcr:map xmlns:rcr="urn:roborescue:map:gml" xmlns:xlink="http://www.w3.org/1999/xlink" xmlns:gml="http://www.opengis.net/gml">"#;

fn node(id: u32, xy: &str) -> String {
    format!(
        r#"    <gml:Node gml:id="{id}"><gml:pointProperty><gml:Point><gml:coordinates>{xy}</gml:coordinates></gml:Point></gml:pointProperty></gml:Node>"#
    )
}

fn edge(id: u32, start: u32, end: u32) -> String {
    format!(
        r##"    <gml:Edge gml:id="{id}"><gml:directedNode orientation="-" xlink:href="#{start}"/><gml:directedNode orientation="+" xlink:href="#{end}"/></gml:Edge>"##
    )
}

fn side(edge: u32, orientation: &str, neighbour: Option<u32>) -> String {
    let n = neighbour.map_or(String::new(), |n| format!(r#" rcr:neighbour="{n}""#));
    format!(r##"      <gml:directedEdge orientation="{orientation}" xlink:href="#{edge}"{n}/>"##)
}

/// A building (100, x 0..1) and a road (101, x 1..2) sharing edge 12; one line per element:
/// nodes on lines 4–9, edges on 12–18, the building on 21 with its sides on 22–25, the road on
/// 29 with its sides on 30–33.
fn base() -> String {
    let mut lines = vec![HEAD.to_string(), "  <rcr:nodelist>".into()];
    for (id, xy) in [(1, "0,0"), (2, "1,0"), (3, "1,1"), (4, "0,1"), (5, "2,0"), (6, "2,1")] {
        lines.push(node(id, xy));
    }
    lines.push("  </rcr:nodelist>".into());
    lines.push("  <rcr:edgelist>".into());
    for (id, s, e) in [(10, 1, 2), (11, 4, 1), (12, 2, 3), (13, 3, 4), (14, 2, 5), (15, 5, 6), (16, 6, 3)] {
        lines.push(edge(id, s, e));
    }
    lines.push("  </rcr:edgelist>".into());
    lines.push("  <rcr:buildinglist>".into());
    lines.push(r#"    <rcr:building gml:id="100"><gml:Face rcr:floors="2">"#.into());
    lines.push(side(10, "+", None));
    lines.push(side(12, "+", Some(101)));
    lines.push(side(13, "+", None));
    lines.push(side(11, "+", None));
    lines.push("    </gml:Face></rcr:building>".into());
    lines.push("  </rcr:buildinglist>".into());
    lines.push("  <rcr:roadlist>".into());
    lines.push(r#"    <rcr:road gml:id="101"><gml:Face>"#.into());
    lines.push(side(14, "+", None));
    lines.push(side(15, "+", None));
    lines.push(side(16, "+", None));
    lines.push(side(12, "-", Some(100)));
    lines.push("    </gml:Face></rcr:road>".into());
    lines.push("  </rcr:roadlist>".into());
    lines.push("  <rcr:spacelist/>".into());
    lines.push("</rcr:map>".into());
    lines.join("\n") + "\n"
}

const SCENARIO: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<scenario:scenario xmlns:scenario="urn:roborescue:map:scenario">
  <scenario:refuge scenario:location="100" scenario:bedCapacity="4"/>
  <scenario:civilian scenario:location="101"/>
  <scenario:firebrigade scenario:location="101"/>
</scenario:scenario>
"#;

/// Writes `DIR/map/map.gml`, `DIR/map/scenario.xml` and the config files, loads `DIR`, and
/// returns the error message with the folder replaced by `DIR`.
fn error_of(gml: &str, scenario: &str, configs: &[(&str, &str)]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("map");
    fs::create_dir(&map).unwrap();
    fs::write(map.join("map.gml"), gml).unwrap();
    fs::write(map.join("scenario.xml"), scenario).unwrap();
    for (name, text) in configs {
        let path = dir.path().join("config").join(name);
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(path, text).unwrap();
    }
    let message = load(dir.path()).expect_err("the input should be rejected").to_string();
    message.replace(&dir.path().display().to_string(), "DIR")
}

fn gml_error(gml: &str) -> String {
    error_of(gml, SCENARIO, &[])
}

fn scenario_error(scenario: &str) -> String {
    error_of(&base(), scenario, &[])
}

/// The base map with one line (1-based) replaced.
fn with_line(number: usize, line: &str) -> String {
    let mut lines: Vec<String> = base().lines().map(String::from).collect();
    lines[number - 1] = line.to_string();
    lines.join("\n") + "\n"
}

#[test]
fn the_base_map_loads() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("map.gml"), base()).unwrap();
    fs::write(dir.path().join("scenario.xml"), SCENARIO).unwrap();
    let loaded = load(dir.path()).unwrap();
    assert_eq!((loaded.map.building_count(), loaded.map.road_count()), (1, 1));
    assert_eq!(loaded.scenario.civilians.len(), 1);
    assert_eq!(loaded.map.areas()[0].building().unwrap().floors, 2);
    assert_eq!(loaded.map.areas()[0].total_area(), 2);
    assert!(loaded.paths.config_dir.is_none());
}

#[test]
fn namespaces_match_by_uri_not_prefix() {
    // Other prefixes, and gml redeclared on a node, as some RCRS files do.
    let gml = base()
        .replace("rcr:", "r:")
        .replace("xmlns:rcr=", "xmlns:r=")
        .replace(r#"<gml:Node gml:id="1">"#, r#"<g:Node xmlns:g="http://www.opengis.net/gml" g:id="1">"#)
        .replacen("<gml:pointProperty><gml:Point><gml:coordinates>0,0</gml:coordinates></gml:Point></gml:pointProperty></gml:Node>",
            "<g:pointProperty><g:Point><g:coordinates>0,0</g:coordinates></g:Point></g:pointProperty></g:Node>", 1);
    let scenario = SCENARIO.replace("scenario:", "rcr:").replace("xmlns:scenario", "xmlns:rcr");
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("map.gml"), gml).unwrap();
    fs::write(dir.path().join("scenario.xml"), scenario).unwrap();
    let loaded = load(dir.path()).unwrap();
    assert_eq!(loaded.map.nodes().len(), 6);
    assert_eq!(loaded.scenario.fire_brigades.len(), 1);
    // A wrong URI is not the right namespace, whatever the prefix.
    let wrong = base().replace("urn:roborescue:map:gml", "urn:example");
    assert_eq!(
        gml_error(&wrong),
        "DIR/map/map.gml:2:1: rcr:map: the root element must be rcr:map (namespace urn:roborescue:map:gml)"
    );
}

#[test]
fn missing_files_and_folders() {
    let dir = tempfile::tempdir().unwrap();
    fs::create_dir(dir.path().join("map")).unwrap();
    let replace = |m: String| m.replace(&dir.path().display().to_string(), "DIR");
    assert_eq!(
        replace(load(dir.path()).unwrap_err().to_string()),
        "DIR/map/map.gml: cannot read: No such file or directory (os error 2)"
    );
    assert_eq!(
        replace(load(dir.path().join("map")).unwrap_err().to_string()),
        "DIR/map: not an RCRS map directory: it holds neither map.gml nor a map/ folder"
    );
    assert_eq!(
        replace(load(dir.path().join("nothing")).unwrap_err().to_string()),
        "DIR/nothing: cannot read: No such file or directory (os error 2)"
    );
    // The default scenario may be absent (an empty scenario), a chosen one may not.
    fs::write(dir.path().join("map/map.gml"), base()).unwrap();
    assert!(load(dir.path()).unwrap().scenario.civilians.is_empty());
    let options = LoadOptions { scenario: Some("other.xml".into()), ..LoadOptions::default() };
    assert_eq!(
        replace(load_with(dir.path(), &options).unwrap_err().to_string()),
        "DIR/map/other.xml: cannot read: No such file or directory (os error 2)"
    );
}

#[test]
fn malformed_xml() {
    // Cut after line 6 and in the middle of a tag: both are reported where the text stops.
    let cut: String = base().lines().take(6).map(|l| format!("{l}\n")).collect();
    assert_eq!(gml_error(&cut), "DIR/map/map.gml:7:1: malformed XML: the root node was opened but never closed");
    assert_eq!(gml_error(&cut[..cut.len() - 20]), "DIR/map/map.gml:6:118: malformed XML: unexpected end of stream");
    assert_eq!(
        gml_error(&with_line(5, "    <gml:Node gml:id=\"2\"></gml:Nod>")),
        "DIR/map/map.gml:5:26: malformed XML: expected 'gml:Node' tag, not 'gml:Nod'"
    );
    let mut bytes = base().into_bytes();
    bytes[300] = 0xff;
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("map.gml"), bytes).unwrap();
    let message = load(dir.path()).unwrap_err().to_string().replace(&dir.path().display().to_string(), "DIR");
    assert_eq!(message, "DIR/map.gml:4:118: malformed XML: the file is not valid UTF-8");
}

#[test]
fn bad_nodes() {
    assert_eq!(
        gml_error(&with_line(5, r#"    <gml:Node gml:id="2"><gml:pointProperty/></gml:Node>"#)),
        "DIR/map/map.gml:5:5: gml:Node 2: no gml:pointProperty/gml:Point/gml:coordinates"
    );
    assert_eq!(
        gml_error(&with_line(5, &node(2, "1;0"))),
        "DIR/map/map.gml:5:56: gml:Node 2: coordinates \"1;0\" are not two numbers \"x,y\""
    );
    assert_eq!(
        gml_error(&with_line(5, &node(2, "1,0,3"))),
        "DIR/map/map.gml:5:56: gml:Node 2: coordinates \"1,0,3\" are not two numbers \"x,y\""
    );
    assert_eq!(
        gml_error(&with_line(5, &node(2, "inf,0"))),
        "DIR/map/map.gml:5:56: gml:Node 2: coordinates \"inf,0\" are not two numbers \"x,y\""
    );
    assert_eq!(
        gml_error(&with_line(5, &node(1, "1,0"))),
        "DIR/map/map.gml:5:5: gml:Node 1: duplicate id (first defined at line 4, column 5)"
    );
    assert_eq!(
        gml_error(&with_line(5, &node(1, "1,0").replace("gml:id=\"1\"", "gml:id=\"x2\""))),
        "DIR/map/map.gml:5:5: gml:Node: gml:id \"x2\" is not a non-negative integer"
    );
    assert_eq!(
        gml_error(&with_line(5, &node(1, "1,0").replace(" gml:id=\"1\"", ""))),
        "DIR/map/map.gml:5:5: gml:Node: missing gml:id"
    );
}

#[test]
fn bad_edges() {
    let three = r##"    <gml:Edge gml:id="10"><gml:directedNode orientation="-" xlink:href="#1"/><gml:directedNode orientation="+" xlink:href="#2"/><gml:directedNode orientation="+" xlink:href="#3"/></gml:Edge>"##;
    assert_eq!(
        gml_error(&with_line(12, three)),
        "DIR/map/map.gml:12:5: gml:Edge 10: has 3 gml:directedNode element(s); expected exactly 2 (\"-\" start, \"+\" end)"
    );
    let one = r##"    <gml:Edge gml:id="10"><gml:directedNode orientation="-" xlink:href="#1"/></gml:Edge>"##;
    assert_eq!(
        gml_error(&with_line(12, one)),
        "DIR/map/map.gml:12:5: gml:Edge 10: has 1 gml:directedNode element(s); expected exactly 2 (\"-\" start, \"+\" end)"
    );
    assert_eq!(
        gml_error(&with_line(12, &edge(10, 1, 2).replace("\"-\"", "\"+\""))),
        "DIR/map/map.gml:12:5: gml:Edge 10: the two gml:directedNode elements must have orientations \"-\" (start) and \"+\" (end)"
    );
    assert_eq!(
        gml_error(&with_line(12, &edge(10, 1, 2).replace("\"-\"", "\"?\""))),
        "DIR/map/map.gml:12:27: gml:Edge 10: gml:directedNode has orientation \"?\"; expected \"+\" or \"-\""
    );
    assert_eq!(
        gml_error(&with_line(12, &edge(10, 1, 99))),
        "DIR/map/map.gml:12:78: gml:Edge 10: end node 99 does not exist"
    );
    assert_eq!(
        gml_error(&with_line(12, &edge(10, 1, 2).replace("#1", "1"))),
        "DIR/map/map.gml:12:27: gml:Edge 10: xlink:href \"1\" is not \"#<id>\""
    );
    assert_eq!(
        gml_error(&with_line(13, &edge(10, 4, 1))),
        "DIR/map/map.gml:13:5: gml:Edge 10: duplicate id (first defined at line 12, column 5)"
    );
}

#[test]
fn bad_faces() {
    assert_eq!(
        gml_error(&with_line(23, &side(99, "+", None))),
        "DIR/map/map.gml:23:7: rcr:building 100: directed edge 2 refers to unknown edge 99"
    );
    assert_eq!(
        gml_error(&with_line(24, &side(13, "-", None))),
        "DIR/map/map.gml:23:7: rcr:building 100: the face does not close: directed edge 2 (edge 12) ends at node 3 \
         but the next one (edge 13) starts at node 4"
    );
    assert_eq!(
        gml_error(&with_line(24, &side(13, "+", Some(555)))),
        "DIR/map/map.gml:24:7: rcr:building 100: directed edge 3 names neighbour 555, which is not a building or road"
    );
    assert_eq!(
        gml_error(&with_line(24, &side(13, "+", Some(100)))),
        "DIR/map/map.gml:24:7: rcr:building 100: directed edge 3 names the area itself as its neighbour"
    );
    assert_eq!(
        gml_error(&with_line(24, &side(13, "+", None).replace("/>", " rcr:neighbour=\"next door\"/>"))),
        "DIR/map/map.gml:24:7: rcr:building 100: rcr:neighbour=\"next door\" is not an area id"
    );
    assert_eq!(
        gml_error(&with_line(21, r#"    <rcr:building gml:id="100"><gml:Face rcr:floors="two">"#)),
        "DIR/map/map.gml:21:32: rcr:building 100: rcr:floors=\"two\" is not a non-negative integer"
    );
    assert_eq!(
        gml_error(&with_line(21, r#"    <rcr:building gml:id="100"><gml:Face rcr:buildingcode="-1">"#)),
        "DIR/map/map.gml:21:32: rcr:building 100: rcr:buildingcode=\"-1\" is not a non-negative integer"
    );
    assert_eq!(
        gml_error(&with_line(29, r#"    <rcr:road gml:id="100"><gml:Face>"#)),
        "DIR/map/map.gml:29:5: rcr:road 100: duplicate id (first defined at line 21, column 5)"
    );
    let bare = base().replace(&format!("{}\n{}\n", side(15, "+", None), side(16, "+", None)), "");
    assert_eq!(
        gml_error(&bare),
        "DIR/map/map.gml:29:28: rcr:road 101: the face has 2 directed edge(s); a polygon needs at least 3"
    );
    let faceless = base().replace(r#"<rcr:road gml:id="101"><gml:Face>"#, r#"<rcr:road gml:id="101"><gml:Fac>"#);
    assert_eq!(
        gml_error(&faceless.replace("</gml:Face></rcr:road>", "</gml:Fac></rcr:road>")),
        "DIR/map/map.gml:29:5: rcr:road 101: has no gml:Face"
    );
}

#[test]
fn bad_scenarios() {
    let with = |line: &str| SCENARIO.replace("  <scenario:civilian scenario:location=\"101\"/>", line);
    assert_eq!(
        scenario_error(&with(r#"  <scenario:civilian scenario:location="999"/>"#)),
        "DIR/map/scenario.xml:4:3: scenario:civilian: location 999 is not an area of the map"
    );
    assert_eq!(
        scenario_error(&with(r#"  <scenario:fire scenario:location="101"/>"#)),
        "DIR/map/scenario.xml:4:3: scenario:fire: location 101 is a road; a fire must be a building"
    );
    assert_eq!(
        scenario_error(&with(r#"  <scenario:ambulancecentre scenario:location="101"/>"#)),
        "DIR/map/scenario.xml:4:3: scenario:ambulancecentre: location 101 is a road; a ambulancecentre must be a building"
    );
    assert_eq!(
        scenario_error(&with(r#"  <scenario:hydrant scenario:location="100"/>"#)),
        "DIR/map/scenario.xml:4:3: scenario:hydrant: location 100 is a building; a hydrant must be a road"
    );
    assert_eq!(
        scenario_error(&with(r#"  <scenario:gasstation scenario:location="100"/>"#)),
        "DIR/map/scenario.xml:4:3: scenario:gasstation: building 100 is already a refuge (line 3)"
    );
    assert_eq!(
        scenario_error(&with(r#"  <scenario:civilian/>"#)),
        "DIR/map/scenario.xml:4:3: scenario:civilian: missing location"
    );
    assert_eq!(
        scenario_error(&with(r##"  <scenario:civilian scenario:location="#101"/>"##)),
        "DIR/map/scenario.xml:4:3: scenario:civilian: location=\"#101\" is not a non-negative integer"
    );
    assert_eq!(
        scenario_error(&with(r#"  <scenario:aftershock scenario:time="5" scenario:intensity="big"/>"#)),
        "DIR/map/scenario.xml:4:3: scenario:aftershock: intensity=\"big\" is not a number"
    );
    assert_eq!(
        scenario_error(&with(r#"  <scenario:civillian scenario:location="101"/>"#)),
        "DIR/map/scenario.xml:4:3: scenario:civillian: unknown scenario element"
    );
    assert_eq!(
        scenario_error(&SCENARIO.replace("bedCapacity=\"4\"", "bedCapacity=\"many\"")),
        "DIR/map/scenario.xml:3:3: scenario:refuge: bedCapacity=\"many\" is not a non-negative integer"
    );
    assert_eq!(
        scenario_error("<scenario/>"),
        "DIR/map/scenario.xml:1:1: scenario: the root element must be scenario (namespace urn:roborescue:map:scenario)"
    );
}

#[test]
fn bad_configs() {
    let config_error = |configs: &[(&str, &str)]| error_of(&base(), SCENARIO, configs);
    assert_eq!(
        config_error(&[
            ("kernel.cfg", "!include a.cfg\n"),
            ("a.cfg", "# a\n!include b.cfg\n"),
            ("b.cfg", "!include a.cfg\n")
        ]),
        "DIR/config/b.cfg:1: !include a.cfg: include cycle: DIR/config/a.cfg -> DIR/config/b.cfg -> DIR/config/a.cfg"
    );
    assert_eq!(
        config_error(&[("kernel.cfg", "x: 1\n!include gone.cfg\n")]),
        "DIR/config/kernel.cfg:2: !include gone.cfg: DIR/config/gone.cfg: cannot read: No such file or directory (os error 2)"
    );
    assert_eq!(
        config_error(&[("kernel.cfg", "!include sub/common.cfg\n"), ("sub/common.cfg", "kernel.timesteps: soon\n")]),
        "DIR/config/sub/common.cfg:1: kernel.timesteps: expected a non-negative integer, found \"soon\""
    );
    assert_eq!(
        config_error(&[("gis.cfg", "gis.map.building-code-placement.random: perhaps\n")]),
        "DIR/config/gis.cfg:1: gis.map.building-code-placement.random: expected a boolean (true or false), found \"perhaps\""
    );
    // Without kernel.cfg every *.cfg is read; includes are relative to the including file.
    let dir = tempfile::tempdir().unwrap();
    fs::create_dir_all(dir.path().join("map")).unwrap();
    fs::create_dir_all(dir.path().join("config/comms")).unwrap();
    fs::write(dir.path().join("map/map.gml"), base()).unwrap();
    fs::write(dir.path().join("config/a.cfg"), "kernel.timesteps=10\n!include comms/c.cfg\n").unwrap();
    fs::write(dir.path().join("config/b.cfg"), "kernel.agents.think-time : 5\n").unwrap();
    fs::write(dir.path().join("config/comms/c.cfg"), "comms.channels.max.centre:7\n").unwrap();
    let settings = load(dir.path()).unwrap().settings;
    assert_eq!((settings.kernel.timesteps, settings.kernel.think_time_ms, settings.comms.max_centre), (10, 5, 7));
    assert_eq!(Path::new(&settings.gis.map_file), Path::new("map.gml"));
}
