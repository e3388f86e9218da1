//! The published experiment (Table 2 of the paper), measured: rules trained by demonstration
//! on a small city, then imported into larger ones, with the simulated expert
//! ([`Expert`], `docs/expert.md`) watching every step of every stage.
//!
//! 1. **Test city**, 300 steps: training starts from nothing (`rules/untrained.fs`: `if true
//!    then none` for every goal slot and an empty goal order). The city is the RCRS test map
//!    with its 2017 scenario, which has fires and an aftershock (the newer scenario has neither).
//! 2. **Kobe** preset, 270 steps: the rules saved after the test city, imported.
//! 3. **Montreal** preset, 270 steps: the rules saved after Kobe.
//! 4. Any further stages (`--also`): the rules saved after Montreal, on other maps. The
//!    corrections still needed there measure how far the training carries.
//!
//! Every stage is watched, so a stage with no corrections measured none. The experiment runs
//! once per seed; [`Experiment::table`] gives each figure's median and range over the seeds,
//! beside the paper's goal counts, which are quoted, not reproduced.

use crate::expert::{Correction, Expert, ExpertError};
use crate::run::{RulesDoNotFit, RunOptions, StepLine, Summary, System};
use framescript_runtime::knowledge::Rejected;
use framescript_runtime::Knowledge;
use rescue_centre::centre::CentreError;
use rescue_world::sim::{City, Policy, Simulation};
use std::fmt::Write;

/// The rules before training.
pub const UNTRAINED: &str = include_str!("../rules/untrained.fs");

/// Goals created and steps of the paper's Table 2 (quoted): test city, Kobe, Montreal.
pub const PUBLISHED: [(&str, usize, u32); 3] = [("test city", 99, 300), ("Kobe", 1305, 270), ("Montreal", 1380, 270)];

/// Steps of a further stage.
pub const FURTHER_STEPS: u32 = 300;

/// A city to run a stage on.
#[derive(Clone)]
pub struct StageCity {
    pub name: String,
    pub city: City,
    pub steps: u32,
}

impl StageCity {
    /// The three cities of the paper, in its order, with its step counts.
    pub fn published(test_city: City, kobe: City, montreal: City) -> Vec<StageCity> {
        [test_city, kobe, montreal]
            .into_iter()
            .zip(PUBLISHED)
            .map(|(city, (name, _, steps))| StageCity { name: name.to_string(), city, steps })
            .collect()
    }
}

/// How a city stands at the end of a stage's steps.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Outcome {
    pub civilians_alive: u32,
    pub civilians_saved: u32,
    pub score: f64,
}

impl Outcome {
    fn of(stats: &rescue_world::sim::Stats) -> Outcome {
        Outcome {
            civilians_alive: stats.civilians_alive,
            civilians_saved: stats.civilians_in_refuges,
            score: stats.score,
        }
    }
}

/// The same city, seed and steps with other teams, to tell whether the agents matter: no
/// commands at all; the centre on the untrained rules; the centre on the rules as trained at
/// the end of every stage, with no one correcting them; and the simulator's own policy, which
/// sees the true world.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Teams {
    pub idle: Outcome,
    pub untrained: Outcome,
    pub trained: Outcome,
    pub all_seeing: Outcome,
}

/// One stage of one seed's run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Stage {
    pub city: String,
    pub steps: u32,
    /// The paper's goals created on this city, for the same number of steps (quoted).
    pub published_goals: Option<usize>,
    pub summary: Summary,
    /// The corrections the expert made here.
    pub corrections: Vec<Correction>,
    /// The steps the expert watched here.
    pub watched: usize,
    /// Corrections the expert wanted and could not make.
    pub set_aside: usize,
    /// The other teams on the same city, when compared ([`compare_teams`]).
    pub teams: Option<Teams>,
    /// The rules as saved after the stage.
    #[serde(skip)]
    pub rules: String,
    #[serde(skip)]
    pub lines: Vec<StepLine>,
}

/// The stages of one seed.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SeedRun {
    pub seed: u64,
    pub stages: Vec<Stage>,
}

/// Every seed's run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Experiment {
    pub runs: Vec<SeedRun>,
}

/// Why a stage of the experiment could not run.
#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    #[error(transparent)]
    Rules(#[from] Box<Rejected>),
    #[error(transparent)]
    Fit(#[from] RulesDoNotFit),
    #[error(transparent)]
    Step(#[from] CentreError),
    #[error(transparent)]
    Expert(#[from] ExpertError),
}

/// Runs one stage: `steps` steps of `city` with these rules, the expert watching after every
/// step.
fn stage(city: StageCity, rules: &str, expert: &mut Expert, options: &RunOptions) -> Result<Stage, PaperError> {
    let knowledge = Knowledge::parse(&format!("the rules for {}", city.name), rules).map_err(Box::new)?;
    let mut system = System::new(city.city, knowledge, options)?;
    let mut lines = Vec::with_capacity(city.steps as usize);
    let (made, aside, looked) = (expert.corrections().len(), expert.set_aside().len(), expert.looks());
    expert.new_city();
    for _ in 0..city.steps {
        let line = system.step()?;
        expert.watch(&mut system.centre, &system.uplink.centre, line.time)?;
        lines.push(line);
    }
    Ok(Stage {
        published_goals: PUBLISHED.iter().find(|p| p.0 == city.name).map(|p| p.1),
        city: city.name,
        steps: city.steps,
        summary: Summary::of(&lines, system.civilians(), options.deadline, system.planning()),
        corrections: expert.corrections()[made..].to_vec(),
        watched: expert.looks() - looked,
        set_aside: expert.set_aside().len() - aside,
        teams: None,
        rules: system.centre.mirror().kb().knowledge().save_text(),
        lines,
    })
}

/// One seed: the stages in order, from the untrained rules, each stage's rules those saved
/// after the one before, one expert watching them all.
pub fn run(cities: Vec<StageCity>, options: &RunOptions) -> Result<SeedRun, PaperError> {
    let mut expert = Expert::new();
    let mut rules = UNTRAINED.to_string();
    let mut stages = Vec::with_capacity(cities.len());
    for city in cities {
        let s = stage(city, &rules, &mut expert, options)?;
        rules = s.rules.clone();
        stages.push(s);
    }
    Ok(SeedRun { seed: options.seed, stages })
}

/// Runs the other teams ([`Teams`]) on each stage's city, with the seed's options: the
/// trained rules are those saved after the last stage.
pub fn compare_teams(run: &mut SeedRun, cities: Vec<StageCity>, options: &RunOptions) -> Result<(), PaperError> {
    let trained = run.stages.last().map_or_else(|| UNTRAINED.to_string(), |s| s.rules.clone());
    for (stage, city) in run.stages.iter_mut().zip(cities) {
        let simulated = |commands: &dyn Fn(&Simulation) -> Vec<rescue_world::sim::Command>| {
            let mut sim = Simulation::new(city.city.clone(), options.seed);
            for _ in 0..city.steps {
                let c = commands(&sim);
                sim.step(&c);
            }
            Outcome::of(&sim.stats())
        };
        let centred = |rules: &str| -> Result<Outcome, PaperError> {
            let knowledge = Knowledge::parse("the rules compared", rules).map_err(Box::new)?;
            let mut system = System::new(city.city.clone(), knowledge, options)?;
            for _ in 0..city.steps {
                system.step()?;
            }
            Ok(Outcome::of(&system.sim.stats()))
        };
        stage.teams = Some(Teams {
            idle: simulated(&|_| Vec::new()),
            untrained: centred(UNTRAINED)?,
            trained: centred(&trained)?,
            all_seeing: simulated(&|sim| Policy.commands(sim.city(), sim.world())),
        });
    }
    Ok(())
}

const NO_OUTCOME: Outcome = Outcome { civilians_alive: 0, civilians_saved: 0, score: 0.0 };

/// The median and the range of some figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Spread {
        let mut v: Vec<f64> = values.into_iter().collect();
        v.sort_by(f64::total_cmp);
        let median = match v.len() {
            0 => 0.0,
            n if n % 2 == 1 => v[n / 2],
            n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
        };
        Spread { median, min: v.first().copied().unwrap_or(0.0), max: v.last().copied().unwrap_or(0.0) }
    }

    /// `median` alone when every seed gave it, else `median (min–max)`.
    pub fn show(&self, decimals: usize) -> String {
        if self.min == self.max {
            format!("{:.*}", decimals, self.median)
        } else {
            format!("{:.*} ({:.*}–{:.*})", decimals, self.median, decimals, self.min, decimals, self.max)
        }
    }
}

impl Experiment {
    /// The stages' names, in order (every seed runs the same).
    fn stage_names(&self) -> Vec<&str> {
        self.runs.first().map_or_else(Vec::new, |r| r.stages.iter().map(|s| s.city.as_str()).collect())
    }

    /// One figure of one stage over the seeds.
    pub fn spread(&self, stage: usize, figure: impl Fn(&Stage) -> f64) -> Spread {
        Spread::of(self.runs.iter().filter_map(|r| r.stages.get(stage)).map(figure))
    }

    /// The table: per stage, median and range over the seeds, the paper's goals beside ours;
    /// then the corrections by slot and conclusion, and each seed's corrections.
    pub fn table(&self) -> String {
        let mut o = String::new();
        let seeds: Vec<String> = self.runs.iter().map(|r| r.seed.to_string()).collect();
        let _ = writeln!(
            o,
            "measured over seeds {}: median (range); the paper's goals are quoted from its Table 2\n",
            seeds.join(", ")
        );
        let _ = writeln!(
            o,
            "{:<12} {:>5} {:>16} {:>12} {:>16} {:>14} {:>14} {:>20} {:>9} {:>9} {:>9}",
            "city",
            "steps",
            "corrections",
            "goals paper",
            "goals ours",
            "alive",
            "saved",
            "score",
            "p50 ms",
            "p99 ms",
            "max ms"
        );
        for (i, name) in self.stage_names().into_iter().enumerate() {
            let first = &self.runs[0].stages[i];
            let civilians = first.summary.civilians;
            let _ = writeln!(
                o,
                "{:<12} {:>5} {:>16} {:>12} {:>16} {:>14} {:>14} {:>20} {:>9} {:>9} {:>9}",
                name,
                first.steps,
                self.spread(i, |s| s.corrections.len() as f64).show(0),
                first.published_goals.map_or("—".to_string(), |g| g.to_string()),
                self.spread(i, |s| s.summary.goals as f64).show(0),
                format!("{}/{civilians}", self.spread(i, |s| f64::from(s.summary.civilians_alive)).show(0)),
                format!("{}/{civilians}", self.spread(i, |s| f64::from(s.summary.civilians_saved)).show(0)),
                self.spread(i, |s| s.summary.score).show(3),
                self.spread(i, |s| s.summary.step_ms_p50).show(2),
                self.spread(i, |s| s.summary.step_ms_p99).show(2),
                self.spread(i, |s| s.summary.step_ms_max).show(2),
            );
        }
        let deadline = self.runs.first().and_then(|r| r.stages.first()).map_or(1000.0, |s| s.summary.deadline_ms);
        let late: usize = self.runs.iter().flat_map(|r| &r.stages).map(|s| s.summary.late_steps).sum();
        let _ = writeln!(
            o,
            "\nthe limit is {deadline:.0} ms a step ({late} steps over it); alive and saved count civilians, saved \
             those alive in a refuge"
        );
        let _ = writeln!(
            o,
            "every figure but the paper's goals is measured in this run; they differ from the paper's because Kobe \
             and Montreal are generated cities of the published sizes, not the real maps, run in this project's \
             simulator, not RCRS's, and trained by a simulated expert that wants more than the published rules \
             (docs/centre.md)"
        );
        if self.runs.iter().all(|r| r.stages.iter().all(|s| s.teams.is_some())) {
            let _ = writeln!(
                o,
                "\nthe same cities with other teams: civilians alive / saved / score, median over the seeds"
            );
            let _ = writeln!(
                o,
                "{:<12} {:>22} {:>22} {:>22} {:>22} {:>22}",
                "city", "idle", "untrained rules", "watched (above)", "trained rules", "all-seeing policy"
            );
            for (i, name) in self.stage_names().into_iter().enumerate() {
                let show = |f: &dyn Fn(&Stage) -> Outcome| {
                    let alive = self.spread(i, |s| f64::from(f(s).civilians_alive)).median;
                    let saved = self.spread(i, |s| f64::from(f(s).civilians_saved)).median;
                    let score = self.spread(i, |s| f(s).score).median;
                    format!("{alive:.0} / {saved:.0} / {score:.3}")
                };
                let team = |pick: fn(&Teams) -> Outcome| move |s: &Stage| s.teams.map_or(NO_OUTCOME, |t| pick(&t));
                let watched = |s: &Stage| Outcome {
                    civilians_alive: s.summary.civilians_alive,
                    civilians_saved: s.summary.civilians_saved,
                    score: s.summary.score,
                };
                let _ = writeln!(
                    o,
                    "{:<12} {:>22} {:>22} {:>22} {:>22} {:>22}",
                    name,
                    show(&team(|t| t.idle)),
                    show(&team(|t| t.untrained)),
                    show(&watched),
                    show(&team(|t| t.trained)),
                    show(&team(|t| t.all_seeing)),
                );
            }
            let _ = writeln!(
                o,
                "(idle: no commands; untrained: the centre on rules/untrained.fs; watched: the stage above, its \
                 rules trained as it ran; trained: the rules saved after the last stage, with no one correcting; \
                 all-seeing: the simulator's own policy over the true world)"
            );
        }
        let _ = writeln!(o, "\ncorrections by slot and conclusion, median (range) over the seeds:");
        let mut kinds: Vec<(String, String, String)> = Vec::new();
        for r in &self.runs {
            for s in &r.stages {
                kinds.extend(crate::expert::tally(&s.corrections).into_keys());
            }
        }
        kinds.sort();
        kinds.dedup();
        let names = self.stage_names();
        let _ = write!(o, "  {:<32}", "");
        for n in &names {
            let _ = write!(o, " {n:>14}");
        }
        let _ = writeln!(o);
        for k in &kinds {
            let _ = write!(o, "  {:<32}", format!("{} {} = {}", k.0, k.1, k.2));
            for i in 0..names.len() {
                let n = self.spread(i, |s| crate::expert::tally(&s.corrections).get(k).copied().unwrap_or(0) as f64);
                let _ = write!(o, " {:>14}", n.show(0));
            }
            let _ = writeln!(o);
        }
        for r in &self.runs {
            let _ = writeln!(o, "\nseed {}:", r.seed);
            for s in &r.stages {
                let _ = writeln!(o, "  corrected on {}:", s.city);
                if s.corrections.is_empty() {
                    let _ = writeln!(o, "    nothing");
                }
                for c in &s.corrections {
                    let _ = writeln!(o, "    step {:>3}: {}   ({})", c.time, c.session_line(), c.line);
                }
                if s.set_aside > 0 {
                    let _ = writeln!(o, "    set aside: {} corrections it could not make", s.set_aside);
                }
            }
        }
        o
    }
}
