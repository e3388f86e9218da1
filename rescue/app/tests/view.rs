//! What the trainer's viewer is given: the map's geometry, and what the centre knows.

use rescue::run::{RunOptions, System};
use rescue::view::{KnownView, MapView};
use rescue_centre::formulate::builtin_knowledge;
use rescue_world::sim::{City, Params};

fn test_city() -> City {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
    City::from_loaded(rescue_world::load(dir).expect("the test map"), Params::default())
}

#[test]
fn the_map_view_holds_every_area_with_its_corners() {
    let city = test_city();
    let view = MapView::of(&city);
    assert_eq!(view.areas.len(), 37 + 58);
    assert_eq!(view.areas.iter().filter(|a| a.kind == "road").count(), 58);
    assert_eq!(view.areas.iter().filter(|a| a.kind == "refuge").count(), 2);
    for (a, area) in view.areas.iter().zip(city.map.areas()) {
        assert_eq!(a.id, area.id);
        assert_eq!(a.polygon.len(), area.edges.len());
        for &[x, y] in &a.polygon {
            assert!((0.0..=view.width).contains(&x) && (0.0..=view.height).contains(&y), "{x}, {y}");
        }
    }
}

#[test]
fn the_known_view_shows_what_the_centre_knows_and_its_goals() {
    let mut s = System::new(test_city(), builtin_knowledge(), &RunOptions::default()).unwrap();
    for _ in 0..6 {
        s.step().unwrap();
    }
    let time = s.sim.world().time;
    let known = &s.uplink.centre;
    let view = KnownView::of(s.sim.city(), known, &s.centre, time);
    assert_eq!(view.buildings.len(), known.buildings().count());
    assert_eq!(view.roads.len(), known.roads().count());
    // Blockades as last seen, each where it lies; a road's debris is theirs.
    assert!(view.roads.iter().any(|r| !r.blockades.is_empty()), "debris is seen in 6 steps");
    for r in &view.roads {
        assert_eq!(r.debris, r.blockades.iter().map(|b| u64::from(b.repair_cost)).sum::<u64>(), "road {}", r.id);
        let area = s.sim.city().map.areas().iter().find(|a| a.id == r.id).unwrap();
        let (xs, ys): (Vec<f64>, Vec<f64>) = area.polygon().map(|p| (p.x as f64 / 1e3, p.y as f64 / 1e3)).unzip();
        let within = |v: f64, vs: &[f64]| {
            vs.iter().cloned().fold(f64::MAX, f64::min) <= v && v <= vs.iter().cloned().fold(f64::MIN, f64::max)
        };
        for b in &r.blockades {
            assert!(within(b.at[0], &xs) && within(b.at[1], &ys), "blockade {} lies on road {}", b.id, r.id);
        }
    }
    assert_eq!(view.humans.len(), known.humans().count());
    assert!(view.humans.iter().any(|h| h.kind == "ambulance_team"));
    let open = s.centre.goals().open().count();
    assert!(view.goals.len() >= open && open > 0);
    // The true world is not shown: what the centre has not heard of is absent.
    assert!(view.buildings.len() < 37, "{} buildings known after 6 steps", view.buildings.len());
    let json = serde_json::to_value(&view).unwrap();
    assert_eq!(json["goals"][0]["state"].as_str().map(|s| !s.is_empty()), Some(true));
}

#[test]
fn a_selected_instance_shows_its_slots_and_why_its_goal_is_what_it_is() {
    let mut s = System::new(test_city(), builtin_knowledge(), &RunOptions::default()).unwrap();
    s.step().unwrap();
    // A building nobody has reported: not scouted, so the rules say scout (the building rules of `docs/language.md`).
    let unknown = s.sim.city().map.buildings().find(|(a, _, _)| s.uplink.centre.building(*a).is_none()).unwrap();
    let name = format!("building_{}", unknown.1.id);
    let view = rescue::view::InstanceView::of(&mut s.centre, &name).unwrap();
    assert_eq!(view.frame, "building");
    assert_eq!(view.slots, [("scouted".to_string(), Some("no".to_string())), ("fieryness".to_string(), None)]);
    assert_eq!(view.goal.value.as_ref().map(|v| v.to_string()).as_deref(), Some("scout"));
    let json = serde_json::to_value(&view.goal).unwrap();
    assert_eq!(json["fired"]["rule"], "if this scouted == no then scout because building1", "{json}");
    assert_eq!(json["cornerstone"]["name"], "building1", "{json}");
    assert_eq!(json["cornerstone"]["values"]["scouted"], "no", "{json}");
    assert!(rescue::view::InstanceView::of(&mut s.centre, "tree_1").is_err());
}
