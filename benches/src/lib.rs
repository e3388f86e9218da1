//! Benchmarks of FrameScript decisions. `cargo bench -p framescript-benches` prints, for the
//! rule sets of the language reference and for generated rule bases, nanoseconds per entity
//! for each back end, compile times and a scaling table. The measuring code lives in
//! `framescript_testkit`, shared with `fsc bench`.

use rescue_world::generate::Spec;

/// Generated cities from 5,000 to 100,000 buildings, named `5k` to `100k`, with roads,
/// civilians and agents in the proportions of the 100,000-building city (210,000 roads,
/// 20,000 civilians, 1,000 agents) and a fire per 2,000 buildings.
pub fn scaled_cities() -> Vec<(String, Spec)> {
    [5_000, 20_000, 50_000, 100_000]
        .into_iter()
        .map(|buildings| {
            let spec = Spec {
                fires: buildings / 2_000,
                ..Spec::new(buildings, buildings * 21 / 10, buildings / 5, buildings / 100, 1)
            };
            (format!("{}k", buildings / 1000), spec)
        })
        .collect()
}
pub mod tree_walk;
