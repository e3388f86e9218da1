//! `rescue`, the rescue domain's command line: `map-info` loads an RCRS map directory and
//! prints what it holds, `gen-map` generates a city and writes it as one, `sim` runs the
//! disaster simulator with the built-in policy, `replay` prints the world at a past step, and
//! `pddl` writes the planning problem of an agent's goal and plans it, `run` runs the whole
//! system (simulator, reports and the command centre's goal reasoning), `paper` the published
//! experiment, and `train` serves the trainer's interface.

use clap::{Args, Parser, Subcommand};
use rescue_centre::plan::{self as planner, external, pddl};
use rescue_world::generate::{GeneratedCity, Spec};
use rescue_world::{LoadOptions, MapInfo};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "rescue", version, about = "RoboCup Rescue maps and simulation")]
struct Cli {
    #[command(subcommand)]
    verb: Verb,
}

#[derive(Subcommand)]
// What `rescue` is asked to do.
enum Verb {
    /// Load an RCRS map directory and print its counts; exit 1 with the located error if it is bad.
    MapInfo(MapInfoArgs),
    /// Generate a city with exactly the given counts and write it as an RCRS map directory.
    GenMap(GenMapArgs),
    /// Run the disaster simulator with the built-in policy; a line per step.
    Sim(SimArgs),
    /// Run as `sim` does up to a step, and print the world at that step, restored from history.
    Replay(ReplayArgs),
    /// Write the PDDL domain and problem of an agent's goal from what the centre knows at a
    /// step, and print the plan (the built-in planner's, or an external planner's).
    Pddl(PddlArgs),
    /// Run the whole system: the simulator, the agents' reports over the radio, and the command
    /// centre's goal reasoning with the rescue rules; a line per step and a summary.
    Run(RunArgs),
    /// The published experiment: rules trained by a scripted trainer on the test city, then
    /// imported and extended on the Kobe preset, then run unchanged on the Montreal preset;
    /// a table beside the paper's Table 2.
    Paper(PaperArgs),
    /// Serve the trainer's interface on 127.0.0.1, with the run under its control
    /// (docs/trainer.md).
    Train(TrainArgs),
    /// Serve the simulator as an RCRS kernel: agents connect with the competition's protocol,
    /// sense each step and send their commands (docs/rcrs.md).
    Kernel(KernelArgs),
    /// Play on an RCRS kernel (this one's or the competition's) as a team: one agent per
    /// entity the kernel gives, the command centre's rules deciding the goals (docs/rcrs.md).
    Team(TeamArgs),
    /// Plan a PDDL domain and problem with the project's planner (docs/planner.md): the plan on
    /// standard output, validated; exit 1 for bad PDDL or no plan, 2 for usage or files, 3 out
    /// of time.
    Plan(PlanArgs),
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum SearchArg {
    /// Greedy best-first search, lazy, with preferred operators: a plan quickly.
    Gbfs,
    /// A*: an optimal plan.
    Astar,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum HeuristicArg {
    Ff,
    Add,
    Max,
    Lmcut,
    Blind,
}

#[derive(Args)]
struct PlanArgs {
    domain: PathBuf,
    problem: PathBuf,
    #[arg(long, value_enum, default_value_t = SearchArg::Gbfs)]
    search: SearchArg,
    /// Default: ff for gbfs, lmcut for astar.
    #[arg(long, value_enum)]
    heuristic: Option<HeuristicArg>,
    /// Give up after this many milliseconds.
    #[arg(long)]
    timeout: Option<u64>,
    /// With gbfs and ff: apply each relaxed plan as far as it applies (a lookahead, as YAHSP
    /// does), as the centre plans.
    #[arg(long)]
    lookahead: bool,
}

/// Whose bytes a radio channel's bandwidth limits.
#[derive(Clone, Copy, clap::ValueEnum)]
enum BandwidthArg {
    Shared,
    PerSender,
}

impl BandwidthArg {
    fn team(self) -> rescue_team::Bandwidth {
        match self {
            BandwidthArg::Shared => rescue_team::Bandwidth::Shared,
            BandwidthArg::PerSender => rescue_team::Bandwidth::PerSender,
        }
    }

    fn budget(self) -> rescue_world::sim::radio::Budget {
        self.team().budget()
    }
}

#[derive(Args)]
struct TeamArgs {
    /// The kernel's host.
    #[arg(long, default_value = "127.0.0.1")]
    host: String,
    /// The kernel's port.
    #[arg(long, short = 'p', default_value_t = rescue_kernel::kernel::DEFAULT_PORT)]
    port: u16,
    /// The rules, a FrameScript knowledge base (default: the built-in rescue rules).
    #[arg(long)]
    kb: Option<PathBuf>,
    /// Seconds to wait for the kernel to listen.
    #[arg(long, default_value_t = 300.0)]
    connect_timeout: f64,
    /// Seconds an agent waits for the kernel's next message, the start of the run included.
    #[arg(long, default_value_t = 600.0)]
    read_timeout: f64,
    /// How the kernel counts a radio channel's bandwidth: shared by all its senders, as
    /// rcrs-server does (the agents then take turns to report), or per sender.
    #[arg(long, value_enum, default_value_t = BandwidthArg::Shared)]
    bandwidth: BandwidthArg,
    #[command(flatten)]
    planning: PlanningArgs,
    /// One JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// How the centre expands its goals: the route search written for this domain, or the PDDL
/// planner over the rescue domain.
#[derive(Args)]
struct PlanningArgs {
    /// Expand goals with the route search written for this domain instead of the PDDL
    /// planner over the shipped rescue domain (rescue/centre/domain/rescue.pddl).
    #[arg(long, conflicts_with = "domain")]
    route_search: bool,
    /// Expand goals with the PDDL planner over this rescue domain instead of the shipped one.
    #[arg(long)]
    domain: Option<PathBuf>,
}

impl PlanningArgs {
    fn planner(&self) -> Result<planner::Planner, String> {
        match (&self.domain, self.route_search) {
            (Some(path), _) => {
                let domain = planner::RescueDomain::read(path).map_err(|e| e.rendered.trim_end().to_string())?;
                Ok(planner::Planner::Pddl(std::sync::Arc::new(domain)))
            }
            (None, true) => Ok(planner::Planner::BuiltIn),
            (None, false) => Ok(planner::Planner::pddl()),
        }
    }
}

#[derive(Args)]
struct KernelArgs {
    #[command(flatten)]
    world: WorldArgs,
    /// The port agents connect to.
    #[arg(long, short = 'p', default_value_t = rescue_kernel::kernel::DEFAULT_PORT)]
    port: u16,
    /// The address to listen on; anything but a loopback address lets other machines connect.
    #[arg(long, default_value = "127.0.0.1")]
    bind: std::net::IpAddr,
    /// Steps to run (default: the config's kernel.timesteps).
    #[arg(long, short = 'n')]
    steps: Option<u32>,
    /// Milliseconds agents have for their commands each step (default: the config's
    /// kernel.agents.think-time).
    #[arg(long)]
    think_ms: Option<u64>,
    /// Seconds to wait for every entity to have an agent before starting anyway.
    #[arg(long, default_value_t = 60.0)]
    start_after: f64,
    /// Seconds an agent has to acknowledge KA_CONNECT_OK before it loses its entity (agents
    /// that precompute over a large map need more).
    #[arg(long, default_value_t = 30.0)]
    acknowledge_within: f64,
    /// End each step's think time once every connected agent has sent its action.
    #[arg(long)]
    step_when_ready: bool,
    /// One JSON object per step and for the summary instead of text.
    #[arg(long)]
    json: bool,
    /// Write what a replay needs (the city's source, the seed, each step's commands and the
    /// world's digest after it); `rescue replay --record FILE --step T` restores a step.
    #[arg(long)]
    record: Option<PathBuf>,
    /// Lose every radio message with this probability, instead of the config's noise (as
    /// `rescue run --drop`).
    #[arg(long)]
    drop: Option<f64>,
    /// Whose bytes a radio channel's bandwidth limits: all its senders' together, first come
    /// first served, as rcrs-server counts it; or each sender's, as `rescue run` does by default.
    #[arg(long, value_enum, default_value_t = BandwidthArg::Shared)]
    bandwidth: BandwidthArg,
}

#[derive(Args)]
struct TrainArgs {
    #[command(flatten)]
    world: WorldArgs,
    /// The rules, a FrameScript knowledge base (default: the built-in rescue rules).
    #[arg(long)]
    kb: Option<PathBuf>,
    /// The port on 127.0.0.1 (0: any free one).
    #[arg(long, default_value_t = 7878)]
    port: u16,
    /// Serve without the secret token of this start: any program on this machine can then
    /// drive the run and overwrite the rules file. For scripts on a trusted machine.
    #[arg(long)]
    no_token: bool,
}

#[derive(Args)]
struct PaperArgs {
    /// The RCRS test map directory (its 2017 scenario is read: it has the fires the training
    /// needs); `../shared/maps/test` when it is there.
    dir: Option<PathBuf>,
    /// The seeds to run the experiment with, each a whole run: the table gives the median and
    /// the range.
    #[arg(long, short = 's', value_delimiter = ',', default_values_t = [1, 2, 3])]
    seeds: Vec<u64>,
    /// A further stage after Montreal, with the rules trained on the first three: an RCRS map
    /// directory, or a preset's name (a generated city). Repeatable.
    #[arg(long, value_name = "DIR")]
    also: Vec<String>,
    /// One JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Write the trained rules, as saved after each stage of the first seed, into this folder.
    #[arg(long)]
    rules_out: Option<PathBuf>,
    #[command(flatten)]
    planning: PlanningArgs,
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    world: WorldArgs,
    /// The rules, a FrameScript knowledge base (default: the built-in rescue rules).
    #[arg(long)]
    kb: Option<PathBuf>,
    /// Steps to run (default: the config's kernel.timesteps).
    #[arg(long, short = 'n')]
    steps: Option<u32>,
    /// One JSON object per step, then the summary, instead of a table.
    #[arg(long)]
    json: bool,
    /// Draw goals and step times over the run into this SVG file.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// An external planner, run with each goal's domain and problem files.
    #[arg(long, conflicts_with_all = ["domain", "route_search"])]
    planner: Option<String>,
    #[command(flatten)]
    planning: PlanningArgs,
    /// The centre's deadline per step, ms.
    #[arg(long, default_value_t = 1000)]
    deadline_ms: u64,
    /// How long each step plans, ms (default: what is left of a quarter of the deadline after
    /// the phases before, at least a twentieth); the goals it has not planned by then wait for
    /// the next step.
    #[arg(long)]
    planning_ms: Option<u64>,
    /// Lose this share (0 to 1) of the radio messages, instead of the config's noise.
    #[arg(long)]
    drop: Option<f64>,
    /// Whose bytes a radio channel's bandwidth limits: each sender's, or all its senders'
    /// together, first come first served, as rcrs-server counts it (the agents then take turns).
    #[arg(long, value_enum, default_value_t = BandwidthArg::PerSender)]
    bandwidth: BandwidthArg,
    /// How the centre decides its rules: the compiled functions; the reference interpreter, one
    /// changed instance at a time; or the interpreter on every instance every step, as the
    /// published system asked each entity anew.
    #[arg(long, value_enum, default_value_t = DecideArg::Compiled)]
    decide: DecideArg,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum DecideArg {
    Compiled,
    Interpreted,
    InterpretedEveryStep,
}

#[derive(Args)]
struct PddlArgs {
    #[command(flatten)]
    world: WorldArgs,
    /// The agent whose goal is expanded (entity id).
    #[arg(long)]
    agent: u32,
    /// What the centre knows at this step: the built-in policy runs until then, its agents
    /// reporting over the radio.
    #[arg(long, short = 't', default_value_t = 10)]
    step: u32,
    /// rescue, clear, douse or scout.
    #[arg(long)]
    goal: String,
    /// The target's entity id: a civilian, a road, a building, any area.
    #[arg(long)]
    target: u32,
    /// With rescue: carry the civilian to a refuge.
    #[arg(long)]
    deliver: bool,
    /// An external planner, run with the domain and problem files; its plan must validate.
    #[arg(long)]
    planner: Option<String>,
    /// Where to write domain.pddl and problem.pddl.
    #[arg(long, short = 'o', default_value = ".")]
    out: PathBuf,
}

/// Where the city comes from: a map directory, or a preset generated in memory.
#[derive(Args)]
struct WorldArgs {
    /// An RCRS map directory (the folder holding map.gml, or its parent holding map/ and config/).
    dir: Option<PathBuf>,
    /// A generated city of a published size instead: kobe or montreal (the default without DIR).
    #[arg(long, conflicts_with = "dir")]
    preset: Option<String>,
    /// With DIR: the scenario file to read instead of the config's (a relative path is taken
    /// inside the map folder), e.g. scenario-2017.xml.
    #[arg(long, requires = "dir")]
    scenario: Option<PathBuf>,
    /// The simulation's seed: the earthquake, the fires, everything drawn at random.
    #[arg(long, short = 's', default_value_t = 1)]
    seed: u64,
}

#[derive(Args)]
struct SimArgs {
    #[command(flatten)]
    world: WorldArgs,
    /// Steps to run (default: the config's kernel.timesteps).
    #[arg(long, short = 'n')]
    steps: Option<u32>,
    /// One JSON object per step instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct ReplayArgs {
    #[command(flatten)]
    world: WorldArgs,
    /// The step to print (0 is the world right after the earthquake).
    #[arg(long, short = 't')]
    step: u32,
    /// Restore the step from the record of a kernel run (`rescue kernel --record`) instead of
    /// running the built-in policy; the record names the city and the seed.
    #[arg(long, conflicts_with_all = ["dir", "preset", "scenario"])]
    record: Option<PathBuf>,
    /// One JSON object instead of text.
    #[arg(long)]
    json: bool,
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
    /// The chance, in percent, that an agent starts inside a plain building or gas station,
    /// where a collapse can bury it (15 by default).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=100))]
    agents_inside: Option<u32>,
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
    let result = match cli.verb {
        Verb::MapInfo(args) => map_info(args),
        Verb::GenMap(args) => gen_map(args),
        Verb::Sim(args) => sim(args),
        Verb::Replay(args) => replay(args),
        Verb::Pddl(args) => pddl_command(args),
        Verb::Run(args) => run(args),
        Verb::Paper(args) => paper(args),
        Verb::Train(args) => train(args),
        Verb::Kernel(args) => kernel(args),
        Verb::Team(args) => team(args),
        Verb::Plan(args) => return plan(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

fn plan(args: PlanArgs) -> ExitCode {
    use pddl_planner::search::{Algorithm, HeuristicKind};
    let algorithm = match args.search {
        SearchArg::Gbfs => Algorithm::Gbfs,
        SearchArg::Astar => Algorithm::Astar,
    };
    let heuristic = match (args.heuristic, algorithm) {
        (Some(HeuristicArg::Ff), _) | (None, Algorithm::Gbfs) => HeuristicKind::Ff,
        (Some(HeuristicArg::Add), _) => HeuristicKind::Add,
        (Some(HeuristicArg::Max), _) => HeuristicKind::Max,
        (Some(HeuristicArg::Lmcut), _) | (None, Algorithm::Astar) => HeuristicKind::LmCut,
        (Some(HeuristicArg::Blind), _) => HeuristicKind::Blind,
    };
    let request = rescue::pddl_plan::Request {
        domain: args.domain,
        problem: args.problem,
        algorithm,
        heuristic,
        timeout: args.timeout.map(std::time::Duration::from_millis),
        lookahead: args.lookahead,
    };
    let (ending, printed) = rescue::pddl_plan::plan(&request);
    eprint!("{}", printed.err);
    if let Err(e) = emit(&printed.out) {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    ExitCode::from(ending as u8)
}

fn map_info(args: MapInfoArgs) -> Result<(), String> {
    // A scenario path that exists from here is meant from here; otherwise it names a file in
    // the map folder (the library's rule for relative paths).
    let scenario = args.scenario.map(|s| match std::env::current_dir() {
        Ok(cwd) if s.is_relative() && s.exists() => cwd.join(s),
        _ => s,
    });
    let loaded = rescue_world::load_with(&args.dir, &LoadOptions { scenario, ..LoadOptions::default() })
        .map_err(|e| e.to_string())?;
    let info = MapInfo::new(&loaded.map, &loaded.scenario);
    if args.json {
        let json = serde_json::to_string(&info).map_err(|e| e.to_string())?;
        emit(&format!("{json}\n"))
    } else {
        emit(&info.to_text())
    }
}

fn gen_map(args: GenMapArgs) -> Result<(), String> {
    let mut spec = match (&args.preset, args.buildings, args.roads) {
        (Some(name), _, _) => Spec::preset(name).ok_or_else(|| {
            format!("unknown preset {name:?} (known: {})", rescue_world::generate::PRESETS.join(", "))
        })?,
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
    if let Some(p) = args.agents_inside {
        spec.agents_inside = p;
    }
    let city = GeneratedCity::generate(&spec).map_err(|e| e.to_string())?;
    city.write(&args.out, &spec.settings()).map_err(|e| e.to_string())?;
    let info = MapInfo::new(&city.map, &city.scenario);
    let l = &city.layout;
    let plan = match l.blocks {
        (0, 0) => format!("one street of {:.0} m", l.block_m),
        (x, y) => format!("{x}x{y} blocks of ~{:.0} m", l.block_m),
    };
    emit(&format!(
        "{}: {} buildings ({} refuges, {} centres, {} gas stations), {} roads ({} intersections, {} pieces, {} \
         entrances, {} hydrants), {} civilians, {} agents ({} fire, {} police, {} ambulance), {} fires; {plan}, \
         {:.0} x {:.0} m, seed {}\n",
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
    ))
}

/// The city, and the config its agents are told: a map directory's own config over the
/// settings' full config, or a preset's.
fn open_city_and_config(
    args: &WorldArgs,
) -> Result<(rescue_world::sim::City, std::collections::BTreeMap<String, String>), String> {
    let city = open_city(args)?;
    let mut config = rescue_world::map::write::config_of(&city.settings).map_err(|e| e.to_string())?;
    if let Some(dir) = &args.dir {
        let options = LoadOptions { scenario: args.scenario.clone(), ..LoadOptions::default() };
        let own = rescue_world::load_with(dir, &options).map_err(|e| e.to_string())?.config;
        for key in own.keys() {
            config.set(key, own.get(key).unwrap_or_default());
        }
    }
    Ok((city, config.keys().map(|k| (k.to_string(), config.get(k).unwrap_or_default().to_string())).collect()))
}

fn kernel(args: KernelArgs) -> Result<(), String> {
    let (city, config) = open_city_and_config(&args.world)?;
    if !args.bind.is_loopback() {
        eprintln!(
            "warning: listening on {}: agents on other machines can connect, and nothing checks who they are",
            args.bind
        );
    }
    if !(args.start_after.is_finite() && args.start_after >= 0.0) {
        return Err(format!("--start-after must be seconds, 0 or more, not {}", args.start_after));
    }
    if !(args.acknowledge_within.is_finite() && args.acknowledge_within > 0.0) {
        return Err(format!("--acknowledge-within must be seconds above 0, not {}", args.acknowledge_within));
    }
    let steps = args.steps.unwrap_or(city.settings.kernel.timesteps);
    let think =
        std::time::Duration::from_millis(args.think_ms.unwrap_or(u64::from(city.settings.kernel.think_time_ms)));
    let mut options = rescue_kernel::KernelOptions::new(steps, think);
    options.bind = args.bind;
    options.port = args.port;
    options.start_after = std::time::Duration::from_secs_f64(args.start_after);
    options.acknowledge_within = std::time::Duration::from_secs_f64(args.acknowledge_within);
    options.step_when_ready = args.step_when_ready;
    if let Some(drop) = args.drop.filter(|d| !(0.0..=1.0).contains(d)) {
        return Err(format!("--drop takes a share from 0 to 1, not {drop}"));
    }
    options.radio_drop = args.drop;
    options.radio_budget = args.bandwidth.budget();
    let kernel = rescue_kernel::Kernel::bind(city, config, args.world.seed, options).map_err(|e| e.to_string())?;
    let mut recorder = match &args.record {
        Some(path) => Some(
            rescue::record::Recorder::create(path, city_source(&args.world)?, args.world.seed, kernel.simulation())
                .map_err(|e| e.to_string())?,
        ),
        None => None,
    };
    eprintln!("kernel: listening on {}", kernel.local_addr());
    let json = args.json;
    let mut record_failed = None;
    let summary = kernel.run(|l| {
        if let Some(r) = recorder.as_mut() {
            if let Err(e) = r.step(l) {
                record_failed = Some(e.to_string());
                recorder = None;
            }
        }
        if json {
            println!("{}", serde_json::to_string(l).unwrap_or_default());
        } else {
            // Which agents' actions came, and which did not: every entity sensed is accounted for.
            let sensed = l.acted.len() + l.missing.len() + l.left.len();
            println!(
                "step {:>3}: {} agents, {} commands received, {} applied, {} refused, {} late, {} ignored, score {:.4}, {} civilians alive, {} saved; {} of {sensed} sensed acted{}{}",
                l.time, l.agents, l.received, l.applied, l.refused, l.late, l.ignored, l.score, l.civilians_alive, l.civilians_saved,
                l.acted.len(), listed("no action from", &l.missing), listed("left without acting", &l.left)
            );
        }
    });
    if json {
        println!("{}", serde_json::to_string(&summary).unwrap_or_default());
    } else {
        println!(
            "{} steps: score {:.4}, {} civilians alive, {} saved; {} connections, at most {} agents at once, {} bad-peer events; digest {}",
            summary.steps, summary.score, summary.civilians_alive, summary.civilians_saved, summary.connections, summary.most_agents, summary.bad_peer_events, summary.digest
        );
        println!(
            "the kernel's own work per step: p50 {:.3} ms, p99 {:.3} ms; {:.1} µs per agent and step",
            summary.work_us_p50 as f64 / 1e3,
            summary.work_us_p99 as f64 / 1e3,
            summary.work_us_per_agent
        );
    }
    match record_failed {
        Some(e) => Err(format!("the record stopped: {e}")),
        None => Ok(()),
    }
}

/// `, LABEL: A B C`, or nothing for no ids.
fn listed(label: &str, ids: &[impl std::fmt::Display]) -> String {
    match ids {
        [] => String::new(),
        _ => format!(", {label}: {}", ids.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" ")),
    }
}

fn team(args: TeamArgs) -> Result<(), String> {
    let knowledge = read_rules(args.kb.as_deref())?;
    let seconds = |s: f64, what: &str| {
        if s.is_finite() && s > 0.0 {
            Ok(std::time::Duration::from_secs_f64(s))
        } else {
            Err(format!("{what} must be seconds above 0, not {s}"))
        }
    };
    use std::net::ToSocketAddrs;
    let kernel = (args.host.as_str(), args.port)
        .to_socket_addrs()
        .map_err(|e| format!("{}:{}: {e}", args.host, args.port))?
        .next()
        .ok_or_else(|| format!("{}:{} has no address", args.host, args.port))?;
    let options = rescue_team::TeamOptions {
        kernel,
        connect_timeout: seconds(args.connect_timeout, "--connect-timeout")?,
        read_timeout: seconds(args.read_timeout, "--read-timeout")?,
        bandwidth: args.bandwidth.team(),
        planner: args.planning.planner()?,
    };
    let run = rescue_team::play(&options, &knowledge).map_err(|e| e.to_string())?;
    let (agent, step) = (run.agent_latencies_us(), run.step_latencies_us());
    let at = rescue_world::stats::quantile;
    if args.json {
        let value = serde_json::json!({
            "agents": run.agents,
            "agent_latency_us_p50": at(&agent, 0.5),
            "agent_latency_us_p99": at(&agent, 0.99),
            "step_latency_us_p50": at(&step, 0.5),
            "step_latency_us_p99": at(&step, 0.99),
        });
        return emit(&format!("{value}\n"));
    }
    let mut text = String::new();
    for a in &run.agents {
        let centre = if a.hosted_centre { ", hosted the centre" } else { "" };
        text.push_str(&format!("{} {}: {} steps, {} actions{centre}\n", a.urn, a.id, a.steps, a.actions));
    }
    let ms = |v: Option<u64>| v.map_or("-".to_string(), |us| format!("{:.3}", us as f64 / 1000.0));
    text.push_str(&format!(
        "{} agents; per step, from the last KA_SENSE read to the last command sent: p50 {} ms, p99 {} ms; \
         per agent and step: p50 {} ms, p99 {} ms\n",
        run.agents.len(),
        ms(at(&step, 0.5)),
        ms(at(&step, 0.99)),
        ms(at(&agent, 0.5)),
        ms(at(&agent, 0.99)),
    ));
    emit(&text)
}

/// Where the city of these arguments comes from, for a record; a map directory by its
/// absolute path.
fn city_source(args: &WorldArgs) -> Result<rescue::record::CitySource, String> {
    Ok(match &args.dir {
        Some(dir) => rescue::record::CitySource::Dir {
            dir: std::fs::canonicalize(dir).map_err(|e| format!("{}: {e}", dir.display()))?,
            scenario: args.scenario.clone(),
        },
        None => rescue::record::CitySource::Preset { name: args.preset.clone().unwrap_or_else(|| "kobe".into()) },
    })
}

/// The city of a map directory, or of a preset generated in memory.
fn open_city(args: &WorldArgs) -> Result<rescue_world::sim::City, String> {
    let params = rescue_world::sim::Params::default();
    if let Some(dir) = &args.dir {
        let options = LoadOptions { scenario: args.scenario.clone(), ..LoadOptions::default() };
        let loaded = rescue_world::load_with(dir, &options).map_err(|e| e.to_string())?;
        return Ok(rescue_world::sim::City::from_loaded(loaded, params));
    }
    let name = args.preset.as_deref().unwrap_or("kobe");
    let spec = Spec::preset(name)
        .ok_or_else(|| format!("unknown preset {name:?} (known: {})", rescue_world::generate::PRESETS.join(", ")))?;
    let city = GeneratedCity::generate(&spec).map_err(|e| e.to_string())?;
    Ok(rescue_world::sim::City::new(city.map, city.scenario, spec.settings(), params))
}

/// Runs the built-in policy for `steps` steps, calling `each` after every step.
fn run_policy(
    sim: &mut rescue_world::sim::Simulation,
    steps: u32,
    mut each: impl FnMut(&rescue_world::sim::Simulation),
) {
    let policy = rescue_world::sim::Policy;
    for _ in 0..steps {
        let commands = policy.commands(sim.city(), sim.world());
        sim.step(&commands);
        each(sim);
    }
}

fn sim(args: SimArgs) -> Result<(), String> {
    use rescue_world::sim::report;
    use std::io::{IsTerminal, Write};
    let city = open_city(&args.world)?;
    let steps = args.steps.unwrap_or(city.settings.kernel.timesteps);
    let mut sim = rescue_world::sim::Simulation::new(city, args.world.seed);
    let civilians = sim.world().humans.iter().filter(|h| !h.kind.is_agent()).count();
    let bar = (!args.json && std::io::stderr().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::new(u64::from(steps));
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} steps, {per_sec}, {eta} left")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    });
    let mut out = std::io::stdout().lock();
    // A line printed above the bar when there is one, so that the two do not mix.
    let say = |line: String, out: &mut std::io::StdoutLock| match &bar {
        Some(bar) if std::io::stdout().is_terminal() => bar.println(line),
        _ => {
            let _ = writeln!(out, "{line}");
        }
    };
    if !args.json {
        say(report::step_header(), &mut out);
    }
    let start = std::time::Instant::now();
    run_policy(&mut sim, steps, |sim| {
        let stats = sim.stats();
        let line = if args.json {
            serde_json::to_string(&stats).unwrap_or_default()
        } else {
            report::step_line(&stats, civilians)
        };
        say(line, &mut out);
        if let Some(bar) = &bar {
            bar.inc(1);
        }
    });
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    if !args.json {
        let stats = sim.stats();
        say(
            format!(
                "after {steps} steps ({:.1} ms): {}; world digest {:016x}",
                start.elapsed().as_secs_f64() * 1e3,
                report::summary(&stats, civilians),
                sim.world().digest()
            ),
            &mut out,
        );
    }
    Ok(())
}

fn replay(args: ReplayArgs) -> Result<(), String> {
    let sim = match &args.record {
        Some(path) => {
            let record = rescue::record::Record::read(path).map_err(|e| e.to_string())?;
            let (dir, scenario, preset) = match &record.header.source {
                rescue::record::CitySource::Dir { dir, scenario } => (Some(dir.clone()), scenario.clone(), None),
                rescue::record::CitySource::Preset { name } => (None, None, Some(name.clone())),
            };
            let city = open_city(&WorldArgs { dir, preset, scenario, seed: record.header.seed })?;
            record.replay(path, city, args.step).map_err(|e| e.to_string())?
        }
        None => {
            let city = open_city(&args.world)?;
            let mut sim = rescue_world::sim::Simulation::new(city, args.world.seed);
            run_policy(&mut sim, args.step, |_| {});
            sim
        }
    };
    let world = sim.restore(args.step).map_err(|e| e.to_string())?;
    if args.json {
        let json = rescue_world::sim::report::world_json(sim.city(), &world);
        emit(&format!("{}\n", serde_json::to_string(&json).map_err(|e| e.to_string())?))
    } else {
        let text = rescue_world::sim::report::world_text(sim.city(), &world);
        emit(&format!("{text}\nworld digest {:016x}\n", world.digest()))
    }
}

fn pddl_command(args: PddlArgs) -> Result<(), String> {
    let city = open_city(&args.world)?;
    let mut sim = rescue_world::sim::Simulation::new(city, args.world.seed);
    let mut uplink = rescue_centre::Uplink::new(sim.city(), args.world.seed);
    run_policy(&mut sim, args.step, |sim| {
        uplink.step(sim.city(), sim.world());
    });
    let goal = rescue_centre::goal::Goal::parse(sim.city(), &args.goal, args.target, args.deliver)
        .map_err(|e| e.to_string())?;
    let (domain, problem) =
        pddl::write_for(sim.city(), &uplink.centre, args.agent, &goal, &args.out).map_err(|e| e.to_string())?;
    let planner = match args.planner {
        Some(command) => planner::Planner::External(external::External {
            command,
            dir: args.out.clone(),
            timeout: external::DEFAULT_TIMEOUT,
        }),
        None => planner::Planner::BuiltIn,
    };
    let expansion =
        planner::expand(sim.city(), &uplink.centre, args.agent, &goal, &planner).map_err(|e| e.to_string())?;
    let mut text = format!("{}\n{}\n", domain.display(), problem.display());
    for step in &expansion.plan {
        text.push_str(&format!("{step}\n"));
    }
    emit(&text)
}

fn run(args: RunArgs) -> Result<(), String> {
    use rescue::run::{self, RunOptions, Summary, System};
    let city = open_city(&args.world)?;
    let steps = args.steps.unwrap_or(city.settings.kernel.timesteps);
    let knowledge = read_rules(args.kb.as_deref())?;
    if let Some(drop) = args.drop.filter(|d| !(0.0..=1.0).contains(d)) {
        return Err(format!("--drop takes a share from 0 to 1, not {drop}"));
    }
    let planner = match args.planner {
        Some(command) => planner::Planner::External(external::External {
            command,
            dir: std::env::temp_dir().join(format!("rescue-run-{}", std::process::id())),
            timeout: external::DEFAULT_TIMEOUT,
        }),
        None => args.planning.planner()?,
    };
    let deadline = std::time::Duration::from_millis(args.deadline_ms);
    let decide = match args.decide {
        DecideArg::Compiled => run::Deciding::Compiled,
        DecideArg::Interpreted => run::Deciding::Interpreted,
        DecideArg::InterpretedEveryStep => run::Deciding::InterpretedEveryStep,
    };
    let options = RunOptions {
        seed: args.world.seed,
        drop: args.drop,
        budget: args.bandwidth.budget(),
        deadline,
        planning: args.planning_ms.map(std::time::Duration::from_millis),
        planner,
        decide,
    };
    let mut system = System::new(city, knowledge, &options).map_err(|e| e.to_string())?;
    let civilians = system.civilians();
    let mut text = String::new();
    if !args.json {
        text.push_str(&run::header());
        text.push('\n');
    }
    let mut lines = Vec::new();
    for _ in 0..steps {
        let line = system.step().map_err(|e| e.to_string())?;
        if args.json {
            text.push_str(&serde_json::to_string(&line).map_err(|e| e.to_string())?);
        } else {
            text.push_str(&run::line(&line, civilians));
        }
        text.push('\n');
        emit(&std::mem::take(&mut text))?;
        lines.push(line);
    }
    let summary = Summary::of(&lines, civilians, deadline, system.planning());
    if let Some(path) = &args.plot {
        let title = args
            .world
            .dir
            .as_ref()
            .map_or_else(|| args.world.preset.clone().unwrap_or_else(|| "kobe".into()), |d| d.display().to_string());
        run::plot(&lines, path, &title).map_err(|e| e.to_string())?;
    }
    if args.json {
        emit(&format!("{}\n", serde_json::json!({ "summary": summary })))
    } else {
        emit(&format!("\n{}", summary.table()))
    }
}

/// The rules in a file, or the built-in ones.
fn read_rules(path: Option<&std::path::Path>) -> Result<framescript_runtime::Knowledge, String> {
    match path {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            framescript_runtime::Knowledge::parse(&path.display().to_string(), &text).map_err(|e| e.to_string())
        }
        None => Ok(rescue_centre::formulate::builtin_knowledge()),
    }
}

/// The trainer's knowledge base with its journal (corrections accepted after the last save
/// come back; a journal orphaned by a hand edit is moved aside, and the user told what it
/// holds); a file that does not exist yet is made from the built-in rules.
fn open_or_create_rules(
    path: &std::path::Path,
) -> Result<(framescript_runtime::store::Store, framescript_runtime::Knowledge), String> {
    use framescript_runtime::store::Store;
    if path.exists() {
        let (store, knowledge) = Store::open(path).map_err(|e| e.to_string())?;
        if let Some(orphan) = store.orphaned() {
            eprint!("{}", orphan.notice(path));
        }
        return Ok((store, knowledge));
    }
    let knowledge = rescue_centre::formulate::builtin_knowledge();
    let store = Store::create(path, &knowledge).map_err(|e| e.to_string())?;
    eprintln!("{} did not exist: it now holds the built-in rules", path.display());
    if let Some(orphan) = store.orphaned() {
        eprint!("{}", orphan.notice(path));
    }
    Ok((store, knowledge))
}

fn train(args: TrainArgs) -> Result<(), String> {
    use rescue::{rewind::RewindableRun, run};
    let city = open_city(&args.world)?;
    let options = run::RunOptions { seed: args.world.seed, ..run::RunOptions::default() };
    let (store, knowledge) = match &args.kb {
        Some(path) => {
            let (store, knowledge) = open_or_create_rules(path)?;
            (Some(store), knowledge)
        }
        None => (None, rescue_centre::formulate::builtin_knowledge()),
    };
    let mut system = run::System::new(city, knowledge, &options).map_err(|e| e.to_string())?;
    if let Some(store) = store {
        system.centre.mirror_mut().kb_mut().keep_in(store);
    }
    let state = rescue::web::Session::new(RewindableRun::new(system));
    let runtime = tokio::runtime::Runtime::new().map_err(|e| format!("cannot start the server: {e}"))?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(("127.0.0.1", args.port))
            .await
            .map_err(|e| format!("cannot listen on 127.0.0.1:{}: {e}", args.port))?;
        let address = listener.local_addr().map_err(|e| e.to_string())?;
        let access = if args.no_token {
            eprintln!(
                "warning: --no-token: any program on this machine can drive the run and overwrite the rules file"
            );
            rescue::web::Access::with_token(address, None)
        } else {
            rescue::web::Access::new(address).map_err(|e| e.to_string())?
        };
        println!("serving the trainer's interface on {}", access.url());
        tokio::spawn(rescue::web::drive(state.clone()));
        let router = rescue::web::router(state, access);
        axum::serve(listener, router).await.map_err(|e| format!("the server stopped: {e}"))
    })
}

fn paper(args: PaperArgs) -> Result<(), String> {
    use rescue::paper::{self, StageCity};
    use rescue::run::RunOptions;
    let dir = match &args.dir {
        Some(dir) => dir.clone(),
        None => {
            let shared = PathBuf::from("../shared/maps/test");
            if !shared.is_dir() {
                return Err("rescue paper needs the RCRS test map: give its directory (the folder holding map/ and \
                            config/, with scenario-2017.xml), or run it where ../shared/maps/test is"
                    .into());
            }
            shared
        }
    };
    let world = |dir: Option<PathBuf>, preset: Option<String>, scenario: Option<PathBuf>| {
        open_city(&WorldArgs { dir, preset, scenario, seed: 1 })
    };
    let mut further = Vec::new();
    for also in &args.also {
        let path = PathBuf::from(also);
        let city = if path.is_dir() {
            world(Some(path), None, None)?
        } else if rescue_world::generate::PRESETS.contains(&also.as_str()) {
            world(None, Some(also.clone()), None)?
        } else {
            return Err(format!(
                "--also {also}: neither a map directory nor a preset (known: {})",
                rescue_world::generate::PRESETS.join(", ")
            ));
        };
        further.push((also.clone(), city));
    }
    let mut runs = Vec::new();
    for &seed in &args.seeds {
        let test = world(Some(dir.clone()), None, Some(PathBuf::from("scenario-2017.xml")))?;
        let kobe = world(None, Some("kobe".into()), None)?;
        let montreal = world(None, Some("montreal".into()), None)?;
        let mut cities = StageCity::published(test, kobe, montreal);
        for (name, city) in &further {
            cities.push(StageCity { name: name.clone(), city: city.clone(), steps: paper::FURTHER_STEPS });
        }
        let options = RunOptions { seed, planner: args.planning.planner()?, ..RunOptions::default() };
        eprintln!("seed {seed}: {} stages, then the other teams on each", cities.len());
        let mut run = paper::run(cities.clone(), &options).map_err(|e| format!("seed {seed}: {e}"))?;
        paper::compare_teams(&mut run, cities, &options).map_err(|e| format!("seed {seed}: {e}"))?;
        runs.push(run);
    }
    let experiment = paper::Experiment { runs };
    if let (Some(out), Some(first)) = (&args.rules_out, experiment.runs.first()) {
        std::fs::create_dir_all(out).map_err(|e| format!("cannot make {}: {e}", out.display()))?;
        for (i, stage) in first.stages.iter().enumerate() {
            let name: String = stage
                .city
                .chars()
                .map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' })
                .collect();
            let path = out.join(format!("{}-after-{}.fs", i + 1, name.trim_matches('-')));
            std::fs::write(&path, &stage.rules).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        }
    }
    if args.json {
        emit(&format!("{}\n", serde_json::to_string(&experiment).map_err(|e| e.to_string())?))
    } else {
        emit(&experiment.table())
    }
}

/// Writes to standard output; a reader that went away (`rescue replay ... | head`) ends the
/// output quietly, not with a panic.
fn emit(text: &str) -> Result<(), String> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(format!("cannot write the output: {e}")),
        _ => Ok(()),
    }
}
