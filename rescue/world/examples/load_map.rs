//! Loads an RCRS map directory and says how long that took, to measure the loader:
//! `cargo run --release -p rescue-world --example load_map -- DIR` (run it under
//! `/usr/bin/time -v` for the peak memory).

use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let Some(dir) = std::env::args_os().nth(1) else {
        eprintln!("usage: load_map DIR");
        return ExitCode::from(2);
    };
    let start = Instant::now();
    match rescue_world::load(&dir) {
        Ok(loaded) => {
            let (map, scenario) = (&loaded.map, &loaded.scenario);
            println!(
                "loaded in {:.3} s: {} buildings, {} roads, {} nodes, {} edges, {} civilians",
                start.elapsed().as_secs_f64(),
                map.building_count(),
                map.road_count(),
                map.nodes().len(),
                map.edges().len(),
                scenario.civilians.len()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
