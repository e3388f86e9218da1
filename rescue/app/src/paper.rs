//! The published experiment (Table 2 of the paper): rules trained by demonstration on a small
//! city, then imported into larger ones.
//!
//! 1. **Test city**, 300 steps: the rules start untrained (`rules/untrained.fs`: the human rule
//!    of the rescue example (`docs/language.md`), and defaults elsewhere), and the scripted trainer
//!    ([`ScriptedTrainer::first_map`]) teaches 9.3, the first rule of 9.4 and 9.5 as the situations
//!    arise. The city is the RCRS test map with its 2017 scenario, which has the fire and the
//!    aftershock the training needs (the newer scenario has neither).
//! 2. **Kobe** preset, 270 steps: the rules are saved and imported, and the trainer teaches
//!    the second rule of 9.4 ([`ScriptedTrainer::second_map`]) and what the test city did not show.
//! 3. **Montreal** preset, 270 steps: the rules saved after Kobe, unchanged, no trainer.
//!
//! Each stage reports the goals created beside the paper's, civilians saved, score and the
//! centre's step times against the one-second limit.

use crate::run::{RulesDoNotFit, RunOptions, StepLine, Summary, System};
use crate::scripted_trainer::{CorrectionRefused, ScriptedTrainer, Taught};
use framescript_runtime::knowledge::Rejected;
use framescript_runtime::Knowledge;
use rescue_centre::centre::CentreError;
use rescue_world::sim::City;
use std::fmt::Write;

/// The rules before training.
pub const UNTRAINED: &str = include_str!("../rules/untrained.fs");

/// Goals created and steps of the paper's Table 2: test city, Kobe, Montreal.
pub const PUBLISHED: [(&str, usize, u32); 3] = [("test city", 99, 300), ("Kobe", 1305, 270), ("Montreal", 1380, 270)];

/// One stage of the experiment.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Stage {
    pub city: String,
    pub steps: u32,
    /// The paper's goals created, for the same number of steps.
    pub published_goals: usize,
    pub summary: Summary,
    /// The corrections the trainer made here.
    pub taught: Vec<Taught>,
    /// The rules as saved after the stage.
    #[serde(skip)]
    pub rules: String,
    #[serde(skip)]
    pub lines: Vec<StepLine>,
}

/// The three stages.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Experiment {
    pub stages: Vec<Stage>,
    /// Lessons no city showed.
    pub untaught: Vec<String>,
}

/// Runs one stage: `steps` steps of `city` with these rules, the trainer watching after every
/// step when there is one.
fn stage(
    name: &str,
    city: City,
    rules: &str,
    steps: u32,
    trainer: Option<&mut ScriptedTrainer>,
    options: &RunOptions,
) -> Result<Stage, PaperError> {
    let knowledge = Knowledge::parse(&format!("the rules for {name}"), rules).map_err(Box::new)?;
    let mut system = System::new(city, knowledge, options)?;
    let mut lines = Vec::with_capacity(steps as usize);
    let mut trainer = trainer;
    let before = trainer.as_ref().map_or(0, |t| t.taught().len());
    for _ in 0..steps {
        let line = system.step()?;
        if let Some(t) = trainer.as_deref_mut() {
            t.watch(&mut system.centre, line.time)?;
        }
        lines.push(line);
    }
    let published = PUBLISHED.iter().find(|p| p.0 == name).map_or(0, |p| p.1);
    Ok(Stage {
        city: name.to_string(),
        steps,
        published_goals: published,
        summary: Summary::of(&lines, system.civilians(), options.deadline),
        taught: trainer.map_or_else(Vec::new, |t| t.taught()[before..].to_vec()),
        rules: system.centre.mirror().kb().knowledge().save_text(),
        lines,
    })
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
    Trainer(#[from] CorrectionRefused),
}

/// The whole experiment on these three cities.
pub fn run(test_city: City, kobe: City, montreal: City, options: &RunOptions) -> Result<Experiment, PaperError> {
    let mut first = ScriptedTrainer::first_map();
    let test = stage(PUBLISHED[0].0, test_city, UNTRAINED, PUBLISHED[0].2, Some(&mut first), options)?;
    let mut second = ScriptedTrainer::second_map(&first);
    let k = stage(PUBLISHED[1].0, kobe, &test.rules, PUBLISHED[1].2, Some(&mut second), options)?;
    let m = stage(PUBLISHED[2].0, montreal, &k.rules, PUBLISHED[2].2, None, options)?;
    Ok(Experiment { untaught: second.untaught(), stages: vec![test, k, m] })
}

impl Experiment {
    /// The table beside the paper's, then what was taught where.
    pub fn table(&self) -> String {
        let mut o = String::new();
        let _ = writeln!(
            o,
            "{:<10} {:>5} {:>13} {:>13} {:>15} {:>15} {:>9} {:>9} {:>9} {:>9} {:>5}",
            "city",
            "steps",
            "goals (paper)",
            "goals (ours)",
            "civilians alive",
            "civilians saved",
            "score",
            "p50 ms",
            "p99 ms",
            "max ms",
            "late"
        );
        for s in &self.stages {
            let m = &s.summary;
            let _ = writeln!(
                o,
                "{:<10} {:>5} {:>13} {:>13} {:>15} {:>15} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>5}",
                s.city,
                s.steps,
                s.published_goals,
                m.goals,
                format!("{}/{}", m.civilians_alive, m.civilians),
                format!("{}/{}", m.civilians_saved, m.civilians),
                m.score,
                m.step_ms_p50,
                m.step_ms_p99,
                m.step_ms_max,
                m.late_steps
            );
        }
        let _ = writeln!(
            o,
            "\nthe limit is {:.0} ms a step; civilians saved are those alive in a refuge",
            self.stages.first().map_or(1000.0, |s| s.summary.deadline_ms)
        );
        for s in &self.stages {
            let _ = writeln!(o, "\ntaught on {}:", s.city);
            if s.taught.is_empty() {
                let _ = writeln!(o, "  nothing");
            }
            for t in &s.taught {
                let _ = writeln!(o, "  step {:>3}: {}", t.time, t.line);
            }
        }
        if !self.untaught.is_empty() {
            let _ = writeln!(o, "\nnever shown, so never taught:");
            for u in &self.untaught {
                let _ = writeln!(o, "  {u}");
            }
        }
        o
    }
}
