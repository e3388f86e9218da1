//! The whole system, step by step: the agents perceive and report over the radio
//! ([`Uplink`]), the command centre reasons over what arrived and sends one command per agent
//! ([`Centre`]), and the simulator moves the world on with those commands. What `rescue run`
//! prints, the summary of a run, and its plot.

use framescript_runtime::goals::State;
use framescript_runtime::live::{Backend, LiveError};
use framescript_runtime::Knowledge;
use rescue_centre::centre::{Centre, CentreError, Failure, StepReport};
use rescue_centre::formulate::Mirror;
use rescue_centre::plan::Planner;
use rescue_centre::Uplink;
use rescue_world::sim::radio::{Budget, Noise};
use rescue_world::sim::{City, HumanKind, Simulation};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::time::Duration;

/// How a run is set up.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The simulation's seed; the radio's noise is seeded from it too.
    pub seed: u64,
    /// Every radio message is lost with this probability, instead of the config's noise.
    pub drop: Option<f64>,
    /// Whose bytes a radio channel's bandwidth limits (`Budget::PerChannel`: as rcrs-server).
    pub budget: Budget,
    pub deadline: Duration,
    /// How long each step plans; by default what is left of a part of the deadline after the
    /// phases before the expansion ([`rescue_centre::centre::STEP_PART_OF_DEADLINE`]).
    pub planning: Option<Duration>,
    pub planner: Planner,
    /// How the centre decides its rules.
    pub decide: Deciding,
}

/// How the centre decides its rules each step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Deciding {
    /// The compiled functions, deciding again only the instances whose inputs changed.
    Compiled,
    /// The reference interpreter, one changed instance at a time.
    Interpreted,
    /// The reference interpreter, every instance every step, one at a time: as the published
    /// system asked each entity's goal anew each step.
    InterpretedEveryStep,
}

impl Deciding {
    pub const ALL: [Deciding; 3] = [Deciding::Compiled, Deciding::Interpreted, Deciding::InterpretedEveryStep];

    pub fn name(self) -> &'static str {
        match self {
            Deciding::Compiled => "compiled",
            Deciding::Interpreted => "interpreted",
            Deciding::InterpretedEveryStep => "interpreted-every-step",
        }
    }

    fn backend(self) -> Backend {
        match self {
            Deciding::Compiled => Backend::Jit,
            Deciding::Interpreted | Deciding::InterpretedEveryStep => Backend::Interpreter,
        }
    }
}

impl Default for RunOptions {
    fn default() -> RunOptions {
        RunOptions {
            seed: 1,
            drop: None,
            budget: Budget::PerSender,
            deadline: rescue_centre::centre::DEFAULT_DEADLINE,
            planning: None,
            planner: Planner::default(),
            decide: Deciding::Compiled,
        }
    }
}

/// The simulator, the agents' reports and the centre, run together.
pub struct System {
    pub sim: Simulation,
    pub uplink: Uplink,
    pub centre: Centre,
    civilians: usize,
    decide: Deciding,
}

/// One step of a run, as printed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StepLine {
    /// The step's time (the world's before the step); the centre's report says it once.
    #[serde(skip)]
    pub time: u32,
    #[serde(flatten)]
    pub centre: StepReport,
    /// Goals created so far, achieved and failed so far.
    pub goals_total: usize,
    pub achieved_total: usize,
    pub failed_total: usize,
    /// Commands sent and refused by the simulator, and why.
    pub commands: usize,
    pub refused: usize,
    #[serde(skip)]
    pub refusals: Vec<rescue_world::sim::Refusal>,
    /// After the step.
    pub score: f64,
    pub civilians_alive: u32,
    /// Civilians alive in a refuge.
    pub civilians_saved: u32,
}

impl System {
    /// A run of these rules on this city.
    pub fn new(city: City, knowledge: Knowledge, options: &RunOptions) -> Result<System, RulesDoNotFit> {
        let sim = Simulation::new(city, options.seed);
        // The radio's noise has a generator of its own: reports never change the world's draws.
        let mut uplink = Uplink::new(sim.city(), options.seed);
        if let Some(drop) = options.drop {
            uplink.radio.set_noise(Noise { drop, corrupt: 0.0 });
        }
        uplink.radio.set_budget(options.budget);
        let mut mirror = Mirror::new(knowledge, sim.city()).map_err(RulesDoNotFit)?;
        mirror.kb_mut().set_backend(options.decide.backend());
        let mut centre = Centre::new(mirror, sim.city())
            .with_planner(sim.city(), options.planner.clone())
            .with_deadline(options.deadline);
        if let Some(planning) = options.planning {
            centre = centre.with_planning(planning);
        }
        let civilians = sim.world().humans.iter().filter(|h| h.kind == HumanKind::Civilian).count();
        Ok(System { sim, uplink, centre, civilians, decide: options.decide })
    }

    /// Civilians in the world.
    pub fn civilians(&self) -> usize {
        self.civilians
    }

    /// How long each step plans.
    pub fn planning(&self) -> Duration {
        self.centre.planning()
    }

    /// One step: reports, the centre's step, the world's.
    pub fn step(&mut self) -> Result<StepLine, CentreError> {
        let time = self.sim.world().time;
        self.uplink.step(self.sim.city(), self.sim.world());
        if self.decide == Deciding::InterpretedEveryStep {
            self.centre.mirror_mut().kb_mut().forget_decisions();
        }
        let report = self.centre.step(self.sim.city(), &self.uplink.centre, time)?;
        let refusals = self.sim.step(&report.commands);
        self.centre.refused(time, &refusals);
        let stats = self.sim.stats();
        let goals = self.centre.goals();
        Ok(StepLine {
            time,
            goals_total: goals.all().len(),
            achieved_total: goals.count(State::Achieved),
            failed_total: goals.count(State::Failed),
            commands: report.commands.len(),
            refused: refusals.len(),
            refusals,
            centre: report,
            score: stats.score,
            civilians_alive: stats.civilians_alive,
            civilians_saved: stats.civilians_in_refuges,
        })
    }
}

/// The column heads of [`line()`].
pub fn header() -> String {
    format!(
        "{:>5} {:>10} {:>6} {:>8} {:>6} {:>7} {:>9} {:>9} {:>11} {:>8}",
        "step", "formulated", "active", "achieved", "failed", "goals", "commands", "centre ms", "civilians", "score"
    )
}

/// One step: goals formulated this step, active after it, achieved and failed this step,
/// goals created so far, commands sent, the centre's time, civilians alive (saved), score.
pub fn line(s: &StepLine, civilians: usize) -> String {
    format!(
        "{:>5} {:>10} {:>6} {:>8} {:>6} {:>7} {:>9} {:>9.3} {:>11} {:>8.3}{}",
        s.time,
        s.centre.formulated,
        s.centre.active,
        s.centre.achieved,
        s.centre.failed,
        s.goals_total,
        s.commands,
        s.centre.micros as f64 / 1e3,
        format!("{}/{civilians} ({})", s.civilians_alive, s.civilians_saved),
        s.score,
        if s.centre.late { "  late" } else { "" }
    )
}

/// A run in numbers.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    pub steps: usize,
    pub goals: usize,
    pub achieved: usize,
    pub failed: usize,
    /// The goals failed, by why.
    pub failed_by: BTreeMap<Failure, usize>,
    pub dropped: usize,
    pub civilians: usize,
    pub civilians_alive: u32,
    pub civilians_saved: u32,
    pub score: f64,
    /// The centre's step time, ms.
    pub step_ms_p50: f64,
    pub step_ms_p99: f64,
    pub step_ms_max: f64,
    pub deadline_ms: f64,
    pub late_steps: usize,
    /// The most a step plans, ms; the goals its planning time left without a
    /// plan for a step, summed over the steps, and the plans the route search made in the
    /// planner's stead.
    pub planning_ms: f64,
    pub unplanned: usize,
    pub routed: usize,
}

impl Summary {
    pub fn of(lines: &[StepLine], civilians: usize, deadline: Duration, planning: Duration) -> Summary {
        let mut ms: Vec<f64> = lines.iter().map(|l| l.centre.micros as f64 / 1e3).collect();
        ms.sort_by(f64::total_cmp);
        let at = |q: f64| rescue_world::stats::quantile(&ms, q).unwrap_or(0.0);
        let last = lines.last();
        Summary {
            steps: lines.len(),
            goals: last.map_or(0, |l| l.goals_total),
            achieved: last.map_or(0, |l| l.achieved_total),
            failed: last.map_or(0, |l| l.failed_total),
            failed_by: lines.iter().flat_map(|l| &l.centre.failed_by).fold(BTreeMap::new(), |mut all, (&why, &n)| {
                *all.entry(why).or_default() += n;
                all
            }),
            dropped: lines.iter().map(|l| l.centre.dropped).sum(),
            civilians,
            civilians_alive: last.map_or(0, |l| l.civilians_alive),
            civilians_saved: last.map_or(0, |l| l.civilians_saved),
            score: last.map_or(0.0, |l| l.score),
            step_ms_p50: at(0.5),
            step_ms_p99: at(0.99),
            step_ms_max: ms.last().copied().unwrap_or(0.0),
            deadline_ms: deadline.as_secs_f64() * 1e3,
            late_steps: lines.iter().filter(|l| l.centre.late).count(),
            planning_ms: planning.as_secs_f64() * 1e3,
            unplanned: lines.iter().map(|l| l.centre.unplanned).sum(),
            routed: lines.iter().map(|l| l.centre.routed).sum(),
        }
    }

    /// The summary table.
    pub fn table(&self) -> String {
        let mut o = String::new();
        let mut rows: Vec<(String, String)> = vec![
            ("steps".into(), self.steps.to_string()),
            ("goals created".into(), self.goals.to_string()),
            ("achieved / failed / dropped".into(), format!("{} / {} / {}", self.achieved, self.failed, self.dropped)),
        ];
        // Each reason for failing under the count, indented.
        rows.extend(self.failed_by.iter().map(|(why, n)| (format!("  {}", why.describe()), n.to_string())));
        let more = [
            ("civilians alive", format!("{} of {}", self.civilians_alive, self.civilians)),
            ("civilians saved (alive in a refuge)", self.civilians_saved.to_string()),
            ("score", format!("{:.3}", self.score)),
            (
                "centre step p50 / p99 / max",
                format!("{:.3} / {:.3} / {:.3} ms", self.step_ms_p50, self.step_ms_p99, self.step_ms_max),
            ),
            ("deadline", format!("{:.0} ms", self.deadline_ms)),
            ("late steps", self.late_steps.to_string()),
            ("planning per step, at most", format!("{:.0} ms", self.planning_ms)),
            ("  goals left for the next step", self.unplanned.to_string()),
            ("  plans made by the route search in the planner's stead", self.routed.to_string()),
        ];
        rows.extend(more.map(|(k, v)| (k.to_string(), v)));
        let width = rows.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
        for (k, v) in rows {
            let _ = writeln!(o, "{k:<width$}  {v}");
        }
        o
    }
}

/// Draws goals (created, active, achieved, failed) and the centre's step time over the run,
/// as an SVG file.
pub fn plot(lines: &[StepLine], path: &std::path::Path, title: &str) -> Result<(), PlotError> {
    use plotters::prelude::*;
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::new(path, (960, 720)).into_drawing_area();
        root.fill(&WHITE)?;
        let (top, bottom) = root.split_vertically(400);
        let steps = lines.last().map_or(1, |l| l.time + 1);
        let goals_max = lines.iter().map(|l| l.goals_total).max().unwrap_or(1).max(1);
        let mut chart = ChartBuilder::on(&top)
            .caption(format!("{title}: goals"), ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(0u32..steps, 0usize..goals_max + goals_max / 10 + 1)?;
        chart.configure_mesh().x_desc("step").y_desc("goals").draw()?;
        type Series = (&'static str, RGBColor, fn(&StepLine) -> usize);
        let series: [Series; 4] = [
            ("created", BLUE, |l| l.goals_total),
            ("active", MAGENTA, |l| l.centre.active),
            ("achieved", GREEN, |l| l.achieved_total),
            ("failed", RED, |l| l.failed_total),
        ];
        for (name, colour, of) in series {
            chart
                .draw_series(LineSeries::new(lines.iter().map(|l| (l.time, of(l))), colour.stroke_width(2)))?
                .label(name)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
        }
        chart.configure_series_labels().border_style(BLACK).background_style(WHITE).draw()?;
        let ms_max = lines.iter().map(|l| l.centre.micros as f64 / 1e3).fold(0.0, f64::max).max(0.001);
        let mut chart = ChartBuilder::on(&bottom)
            .caption("centre step time", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(0u32..steps, 0.0..ms_max * 1.1)?;
        chart.configure_mesh().x_desc("step").y_desc("ms").draw()?;
        chart.draw_series(LineSeries::new(lines.iter().map(|l| (l.time, l.centre.micros as f64 / 1e3)), BLACK))?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| PlotError { path: path.to_path_buf(), reason: e.to_string() })
}

/// The rules cannot mirror the city (an instance they cannot hold).
#[derive(Debug, thiserror::Error)]
#[error("the rules cannot hold the city: {0}")]
pub struct RulesDoNotFit(#[source] pub LiveError);

/// The plot could not be drawn or written; `reason` is the drawing library's message.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {}: {reason}", path.display())]
pub struct PlotError {
    pub path: std::path::PathBuf,
    pub reason: String,
}
