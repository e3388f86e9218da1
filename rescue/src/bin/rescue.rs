//! `rescue`, the rescue domain's command line: `map-info`, which loads an RCRS map directory
//! and prints what it holds, and `gen-map`, which generates a city and writes it as one;
//! `sim` and `replay` will join them.

use clap::{Args, Parser, Subcommand};
use rescue::generate::{City, Spec};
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
    /// Generate a city with exactly the given counts and write it as an RCRS map directory.
    GenMap(GenMapArgs),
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

/// Counts come from `--preset` or from `--buildings` and `--roads`; any count given explicitly
/// overrides the preset's (or the defaults scaled to the counts).
#[derive(Args)]
struct GenMapArgs {
    /// A published scenario size: kobe (757 buildings, 1602 roads, 200 civilians, 90 agents) or
    /// montreal (927, 3059, 100, 36), with refuges, centres, gas stations, hydrants and fires.
    #[arg(long)]
    preset: Option<String>,
    /// Buildings, refuges, centres and gas stations included.
    #[arg(long, short = 'b')]
    buildings: Option<usize>,
    /// Road areas: intersections, road pieces and entrance pieces.
    #[arg(long, short = 'r')]
    roads: Option<usize>,
    #[arg(long, short = 'c')]
    civilians: Option<usize>,
    /// Split 40% fire brigades, 30% police forces, 30% ambulance teams.
    #[arg(long, short = 'a')]
    agents: Option<usize>,
    /// The same seed gives the same files; also written as random.seed in config/common.cfg.
    #[arg(long, short = 's', default_value_t = 1)]
    seed: u64,
    #[arg(long)]
    refuges: Option<usize>,
    /// Fire stations, police offices and ambulance centres, dealt in that order.
    #[arg(long)]
    centres: Option<usize>,
    #[arg(long)]
    gas_stations: Option<usize>,
    #[arg(long)]
    hydrants: Option<usize>,
    /// Buildings burning at the start.
    #[arg(long)]
    fires: Option<usize>,
    /// Floors go from 1 to this.
    #[arg(long)]
    max_floor: Option<u32>,
    /// The directory to write: DIR/map/map.gml, DIR/map/scenario.xml and DIR/config/.
    #[arg(long, short = 'o')]
    out: PathBuf,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::MapInfo(args) => map_info(args),
        Command::GenMap(args) => gen_map(args),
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

fn gen_map(args: GenMapArgs) -> Result<(), String> {
    let mut spec = match (&args.preset, args.buildings, args.roads) {
        (Some(name), _, _) => Spec::preset(name)
            .ok_or_else(|| format!("unknown preset {name:?} (known: {})", rescue::generate::PRESETS.join(", ")))?,
        (None, Some(b), Some(r)) => Spec::new(b, r, 0, 0, args.seed),
        (None, _, _) => return Err("gen-map needs --preset, or --buildings and --roads".into()),
    };
    // Explicit counts win over the preset's; the defaults of the others follow --buildings
    // and --roads only without a preset.
    spec.seed = args.seed;
    let set = |slot: &mut usize, value: Option<usize>| {
        if let Some(v) = value {
            *slot = v;
        }
    };
    set(&mut spec.buildings, args.buildings);
    set(&mut spec.roads, args.roads);
    set(&mut spec.civilians, args.civilians);
    set(&mut spec.agents, args.agents);
    set(&mut spec.refuges, args.refuges);
    set(&mut spec.gas_stations, args.gas_stations);
    set(&mut spec.hydrants, args.hydrants);
    set(&mut spec.fires, args.fires);
    if let Some(n) = args.centres {
        spec.fire_stations = n.div_ceil(3);
        spec.police_offices = (n + 1) / 3;
        spec.ambulance_centres = n / 3;
    }
    if let Some(f) = args.max_floor {
        spec.max_floor = f;
    }
    let city = City::generate(&spec).map_err(|e| e.to_string())?;
    city.write(&args.out, &spec.settings()).map_err(|e| e.to_string())?;
    let info = MapInfo::new(&city.map, &city.scenario);
    let l = &city.layout;
    let plan = match l.blocks {
        (0, 0) => format!("one street of {:.0} m", l.block_m),
        (x, y) => format!("{x}x{y} blocks of ~{:.0} m", l.block_m),
    };
    println!(
        "{}: {} buildings ({} refuges, {} centres, {} gas stations), {} roads ({} intersections, {} pieces, {} \
         entrances, {} hydrants), {} civilians, {} agents ({} fire, {} police, {} ambulance), {} fires; {plan}, \
         {:.0} x {:.0} m, seed {}",
        args.out.display(),
        info.buildings,
        info.refuges,
        info.centres,
        info.gas_stations,
        info.roads,
        l.intersections,
        l.pieces,
        l.entrances,
        info.hydrants,
        info.civilians,
        info.fire_brigades + info.police_forces + info.ambulance_teams,
        info.fire_brigades,
        info.police_forces,
        info.ambulance_teams,
        info.fires,
        l.size_m.0,
        l.size_m.1,
        spec.seed,
    );
    Ok(())
}
