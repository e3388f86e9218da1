//! What the compiler's tests and benchmarks share: generated rule bases, random input columns
//! and the instances they stand for, all drawn from one seeded [`SplitMix64`] so that they
//! repeat exactly; every question a knowledge base can be asked of its instances; the measurement of decision speed built on them, which `fsc bench` and
//! `benches/` print; and what the kill tests share ([`crash`]). The compiler library itself
//! holds no fixtures.

pub mod crash;
pub mod inputs;
pub mod queries;
pub mod rule_bases;
pub mod speed;

pub use inputs::{instances, random_columns};
pub use queries::{every_query, golden_knowledge_bases, Query};
pub use rule_bases::{generated_rule_base, long_chain};
pub use speed::{interpreter_ns, interpreter_rows, measure, scaling, time, MeasureError, Report};
pub use splitmix::SplitMix64;
