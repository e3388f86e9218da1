//! What a run under the trainer's control keeps to rewind grows by about the same each step,
//! however long it has run: `rescue train` steps until it is paused, so anything kept per step
//! that grows with the steps run makes its memory grow with their square.
//!
//! The bytes live are counted by this test's own allocator: it is the only test of this file,
//! so nothing else allocates meanwhile but the run's threads.

use rescue::rewind::RewindableRun;
use rescue::run::{RunOptions, System};
use std::alloc::{GlobalAlloc, Layout, System as Heap};
use std::sync::atomic::{AtomicIsize, Ordering};

/// The heap, counting the bytes allocated and not yet freed.
struct Counting;

static LIVE: AtomicIsize = AtomicIsize::new(0);

// SAFETY: every call goes to the system allocator with the same arguments; the count is all
// that is added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size() as isize, Ordering::Relaxed);
        unsafe { Heap.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size() as isize, Ordering::Relaxed);
        unsafe { Heap.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        LIVE.fetch_add(size as isize - layout.size() as isize, Ordering::Relaxed);
        unsafe { Heap.realloc(ptr, layout, size) }
    }
}

#[global_allocator]
static HEAP: Counting = Counting;

/// The bytes live after each of `steps` more steps.
fn live_after_steps(run: &mut RewindableRun, steps: usize) -> Vec<isize> {
    (0..steps)
        .map(|_| {
            run.step().unwrap();
            LIVE.load(Ordering::Relaxed)
        })
        .collect()
}

#[test]
fn what_a_trainers_run_keeps_per_step_does_not_grow_with_the_steps_run() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
    let city = rescue_world::sim::City::from_loaded(rescue_world::load(dir).unwrap(), Default::default());
    let system = System::new(city, rescue_centre::formulate::builtin_knowledge(), &RunOptions::default()).unwrap();
    let mut run = RewindableRun::new(system);
    live_after_steps(&mut run, 200);
    // Per step, over 200 steps early in the run and 200 steps after 1,000 more.
    let per_step = |live: &[isize]| (live[live.len() - 1] - live[0]) as f64 / (live.len() - 1) as f64;
    let early = per_step(&live_after_steps(&mut run, 200));
    live_after_steps(&mut run, 1_000);
    let late = per_step(&live_after_steps(&mut run, 200));
    eprintln!("kept per step: {early:.0} bytes at step 300, {late:.0} bytes at step 1,500");
    assert!(late < early * 1.5 + 1024.0, "{late:.0} bytes a step at step 1,500 against {early:.0} at step 300");
}
