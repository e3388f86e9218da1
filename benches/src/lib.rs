//! Benchmarks. Not written yet: rule evaluation per entity, recompilation, whole
//! command-centre steps and comparisons with other tools will live here.
