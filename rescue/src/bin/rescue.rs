//! `rescue`, the rescue domain's command line. For now `map-info`, which loads an RCRS map
//! directory and prints what it holds; `gen-map`, `sim` and `replay` will join it.

use clap::{Args, Parser, Subcommand};
use rescue::{LoadOptions, MapInfo};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "rescue", version, about = "RoboCup Rescue maps and simulation")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Load an RCRS map directory and print its counts; exit 1 with the located error if it is bad.
    MapInfo(MapInfoArgs),
}

#[derive(Args)]
struct MapInfoArgs {
    /// The folder holding map.gml and scenario.xml, or its parent holding map/ and config/.
    dir: PathBuf,
    /// Print one JSON object instead of `name: value` lines.
    #[arg(long)]
    json: bool,
    /// Another scenario: a path, or a file name inside the map folder.
    #[arg(long)]
    scenario: Option<PathBuf>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::MapInfo(args) => map_info(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

fn map_info(args: MapInfoArgs) -> Result<(), String> {
    // A scenario path that exists from here is meant from here; otherwise it names a file in
    // the map folder (the library's rule for relative paths).
    let scenario = args.scenario.map(|s| match std::env::current_dir() {
        Ok(cwd) if s.is_relative() && s.exists() => cwd.join(s),
        _ => s,
    });
    let loaded =
        rescue::load_with(&args.dir, &LoadOptions { scenario, ..LoadOptions::default() }).map_err(|e| e.to_string())?;
    let info = MapInfo::new(&loaded.map, &loaded.scenario);
    if args.json {
        let json = serde_json::to_string(&info).map_err(|e| e.to_string())?;
        println!("{json}");
    } else {
        print!("{}", info.to_text());
    }
    Ok(())
}
