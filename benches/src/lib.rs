//! Benchmarks of FrameScript decisions. `cargo bench -p framescript-benches` prints, for the
//! rule sets of the language reference and for generated rule bases, nanoseconds per entity
//! for each back end, compile times and a scaling table. The measuring code lives in
//! `framescript_testkit`, shared with `fsc bench`.
