//! Damaged input never panics: random byte changes, cuts, insertions and digit edits of the
//! test map (and scenario) give `Ok` or a located `Err`, nothing else. Deterministic: the
//! mutations come from a fixed seed, so a failure is reproducible by its iteration number.

use rescue_world::map::{gml, scenario};
use rescue_world::settings::Settings;
use splitmix::SplitMix64;
use std::path::Path;

const TEST_MAP: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test/map");

fn mutate(rng: &mut SplitMix64, original: &[u8]) -> Vec<u8> {
    let mut bytes = original.to_vec();
    let rounds = 1 + rng.below(4);
    for _ in 0..rounds {
        if bytes.is_empty() {
            break;
        }
        let at = rng.below(bytes.len() as u64) as usize;
        match rng.below(6) {
            0 => bytes[at] = rng.next_u64() as u8,
            1 => bytes.truncate(at),
            2 => {
                let end = (at + 1 + rng.below(200) as usize).min(bytes.len());
                bytes.drain(at..end);
            }
            3 => bytes.insert(at, b"<>\"#,-+/=:0123456789 \n"[rng.below(22) as usize]),
            4 => {
                // Edit a digit: keeps the XML well-formed, breaks ids, coordinates and numbers.
                if let Some(p) = (at..bytes.len()).chain(0..at).find(|&i| bytes[i].is_ascii_digit()) {
                    bytes[p] = b"0123456789-.,x#"[rng.below(15) as usize];
                }
            }
            _ => {
                let end = (at + rng.below(300) as usize).min(bytes.len());
                let chunk = bytes[at..end].to_vec();
                let to = rng.below(bytes.len() as u64) as usize;
                bytes.splice(to..to, chunk);
            }
        }
    }
    bytes
}

#[test]
fn mutated_maps_never_panic() {
    let original = std::fs::read(Path::new(TEST_MAP).join("map.gml")).unwrap();
    let path = Path::new("map.gml");
    let mut rng = SplitMix64::new(2024);
    let (mut ok, mut err) = (0, 0);
    for _ in 0..600 {
        let bytes = mutate(&mut rng, &original);
        match gml::parse(&bytes, path) {
            Ok(_) => ok += 1,
            Err(e) => {
                assert!(e.to_string().starts_with("map.gml"), "{e}");
                err += 1;
            }
        }
    }
    assert!(err > 100, "only {err} of {} mutations were rejected", ok + err);
}

#[test]
fn mutated_scenarios_never_panic() {
    let map = gml::read_file(&Path::new(TEST_MAP).join("map.gml")).unwrap();
    let gis = Settings::default().gis;
    let mut rng = SplitMix64::new(7);
    for name in ["scenario.xml", "scenario-2017.xml"] {
        let original = std::fs::read(Path::new(TEST_MAP).join(name)).unwrap();
        for _ in 0..400 {
            let bytes = mutate(&mut rng, &original);
            let mut copy = map.clone();
            let before = copy.areas().to_vec();
            if scenario::parse(&bytes, Path::new(name), &mut copy, &gis).is_err() {
                assert_eq!(copy.areas(), &before[..], "a rejected scenario changed the map");
            }
        }
    }
}
