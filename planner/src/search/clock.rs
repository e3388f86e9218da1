//! The deadline, looked at rarely enough to cost nothing.

use std::time::Instant;

/// How often, in states taken from the open list, a search looks at the clock: rarely enough
/// to cost nothing, often enough to stop soon after the deadline.
const CLOCK_INTERVAL: u64 = 256;

/// Whether the deadline has passed, looked up every [`CLOCK_INTERVAL`] steps (step 0 included,
/// so a deadline already past stops a search before it starts).
pub fn out_of_time(step: u64, deadline: Option<Instant>) -> bool {
    step % CLOCK_INTERVAL == 0 && deadline.is_some_and(|d| Instant::now() >= d)
}
