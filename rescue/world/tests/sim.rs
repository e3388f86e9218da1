//! The simulator on the test city: deterministic for a seed, its invariants hold every step,
//! history restores any past step exactly, and the built-in policy saves people.

use rescue_world::sim::{City, Params, Policy, Simulation};

fn test_city() -> City {
    let loaded =
        rescue_world::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test")).expect("the test map");
    City::from_loaded(loaded, Params::default())
}

fn run(seed: u64, steps: u32) -> (Simulation, Vec<u64>) {
    let mut sim = Simulation::new(test_city(), seed);
    let policy = Policy;
    let mut digests = vec![sim.world().digest()];
    for _ in 0..steps {
        let commands = policy.commands(sim.city(), sim.world());
        sim.step(&commands);
        sim.world().check(sim.city()).unwrap_or_else(|e| panic!("step {}: {e}", sim.world().time));
        digests.push(sim.world().digest());
    }
    (sim, digests)
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let (_, a) = run(7, 60);
    let (_, b) = run(7, 60);
    assert_eq!(a, b);
    let (_, c) = run(8, 60);
    assert_ne!(a, c, "another seed, another earthquake");
}

#[test]
fn invariants_hold_and_the_dead_stay_dead() {
    let mut sim = Simulation::new(test_city(), 3);
    let policy = Policy;
    let mut dead = std::collections::HashSet::new();
    for _ in 0..300 {
        let commands = policy.commands(sim.city(), sim.world());
        sim.step(&commands);
        let world = sim.world();
        world.check(sim.city()).unwrap_or_else(|e| panic!("step {}: {e}", world.time));
        for h in &world.humans {
            if dead.contains(&h.id) {
                assert_eq!(h.hp, 0, "{} came back to life at step {}", h.id, world.time);
            }
            if !h.alive() {
                dead.insert(h.id);
            }
        }
    }
}

#[test]
fn any_past_step_is_restored_exactly() {
    let (sim, digests) = run(11, 50);
    for t in [0, 1, 15, 16, 17, 31, 32, 49, 50] {
        let world = sim.restore(t).expect("a past step");
        assert_eq!(world.time, t);
        assert_eq!(world.digest(), digests[t as usize], "step {t}");
    }
    assert!(sim.restore(51).is_err());
}

#[test]
fn a_rewound_run_goes_on_as_before() {
    let (mut sim, digests) = run(5, 40);
    sim.rewind(20).unwrap();
    assert_eq!(sim.world().digest(), digests[20]);
    let policy = Policy;
    for (t, &digest) in digests.iter().enumerate().skip(21) {
        let commands = policy.commands(sim.city(), sim.world());
        sim.step(&commands);
        assert_eq!(sim.world().digest(), digest, "step {t}");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 24, ..Default::default() })]

    /// On generated cities of every small shape, with fires, the built-in policy's run keeps
    /// every invariant and the same seed gives the same run.
    #[test]
    fn generated_cities_keep_the_invariants(
        buildings in 0usize..30,
        extra_roads in 1usize..60,
        civilians in 0usize..12,
        agents in 0usize..7,
        fires in 0usize..3,
        seed in 0u64..1000,
    ) {
        let roads = buildings / 30 + 1 + extra_roads;
        let spec = rescue_world::generate::Spec {
            fires: fires.min(buildings),
            ..rescue_world::generate::Spec::new(buildings, roads, civilians, agents, seed)
        };
        let city = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
        let make = || City::new(city.map.clone(), city.scenario.clone(), spec.settings(), Params::default());
        let (mut a, mut b) = (Simulation::new(make(), seed), Simulation::new(make(), seed));
        for _ in 0..40 {
            let commands = Policy.commands(a.city(), a.world());
            a.step(&commands);
            b.step(&Policy.commands(b.city(), b.world()));
            a.world().check(a.city()).map_err(|e| proptest::test_runner::TestCaseError::fail(e.to_string()))?;
            proptest::prop_assert_eq!(a.world().digest(), b.world().digest());
        }
    }
}
