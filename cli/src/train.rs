//! `fsc train`: the trainer's side of knowledge acquisition in a terminal, and the replay of a
//! session file without one.

use framescript::kb::Value;
use framescript_runtime::acquire::Proposal;
use framescript_runtime::reacquire::reacquire;
use framescript_runtime::session::{self, Line, Subject};
use framescript_runtime::store::{write_atomically, Store};
use framescript_runtime::Knowledge;
use std::io::{BufRead, Write};
use std::path::Path;
use std::process::ExitCode;

/// Opens the knowledge base at `path` with its journal, telling of a journal it found
/// orphaned.
fn open(path: &Path) -> Result<(Store, Knowledge), String> {
    let (store, knowledge) = Store::open(path).map_err(|e| e.to_string())?;
    if let Some(orphan) = store.orphaned() {
        eprint!("{}", orphan.notice(path));
    }
    Ok((store, knowledge))
}

/// Replays `script` on the knowledge base at `path` and writes the result to `output`; on any
/// error writes nothing and says where.
pub fn script(path: &Path, script: &Path, output: &Path) -> Result<ExitCode, String> {
    let (_, knowledge) = open(path)?;
    let text = std::fs::read_to_string(script).map_err(|e| format!("cannot read `{}`: {e}", script.display()))?;
    let replay = session::replay(knowledge, &text);
    if let Some(e) = &replay.error {
        eprint!("{}", e.render(&script.display().to_string(), &text));
        match replay.edits.len() {
            0 => eprintln!("error: nothing written"),
            n => eprintln!("error: nothing written; the {n} correction(s) before this line are not kept either"),
        }
        return Ok(ExitCode::from(1));
    }
    write_atomically(output, replay.knowledge.save_text().as_bytes()).map_err(|e| e.to_string())?;
    eprintln!("{} correction(s) replayed; wrote `{}`", replay.edits.len(), output.display());
    Ok(ExitCode::SUCCESS)
}

/// Carries the corrections of `journal` out again on the knowledge base at `path`, through
/// knowledge acquisition: each one kept is journaled at once, each one refused is reported with
/// its reason, and the knowledge base is saved at the end. Exit 1 when any was refused.
pub fn replay(path: &Path, journal: &Path) -> Result<ExitCode, String> {
    let (mut store, mut knowledge) = open(path)?;
    let edits = Store::journal_edits(journal).map_err(|e| e.to_string())?;
    let mut refused = 0;
    for (i, edit) in edits.iter().enumerate() {
        match reacquire(&knowledge, edit) {
            Ok((kept, made)) => {
                store.record(&made).map_err(|e| format!("the correction could not be journaled: {e}"))?;
                knowledge = kept;
                println!("kept {}: {}", i + 1, made.describe());
            }
            Err(why) => {
                refused += 1;
                println!("refused {}: {}\n  {}", i + 1, edit.describe(), why.to_string().replace('\n', "\n  "));
            }
        }
    }
    store.save(&knowledge).map_err(|e| e.to_string())?;
    let kept = edits.len() - refused;
    eprintln!("{kept} of {} correction(s) kept, {refused} refused; saved `{}`", edits.len(), path.display());
    Ok(if refused == 0 { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

const HELP: &str = "\
commands:
  frame(ID, [FRAME], [SLOT: VALUE, ...]);     add an instance (or replace the one named ID)
  ask ID SLOT | ask SLOT(A, B)               the decided value and why
  correct ID SLOT = VALUE                    teach: shows the cases, you pick the differences
  correct ID SLOT = VALUE pick COND [and COND ...] [because CASE] [accept]
                                             the same in one line, as in a session file
  rules                                      the knowledge base as it would be saved
  save                                       save now (every kept rule is journaled anyway)
  quit                                       save and leave (also at the end of input)
";

/// The interactive trainer over standard input and output.
pub fn interactive(path: &Path) -> Result<ExitCode, String> {
    let (mut store, mut knowledge) = open(path)?;
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let mut out = std::io::stdout();
    let rules: usize = knowledge
        .kb()
        .frames
        .iter()
        .flat_map(|f| &f.slots)
        .filter_map(|s| s.rule.as_ref())
        .map(|r| r.rules.len())
        .sum();
    let _ = writeln!(
        out,
        "training `{}`: {rules} rules, {} cases{}; `help` lists the commands",
        path.display(),
        knowledge.kb().cases.len(),
        if store.pending() > 0 {
            format!(", {} unsaved corrections recovered from the journal", store.pending())
        } else {
            String::new()
        }
    );
    while let Some(line) = prompt(&mut input, &mut out, "> ") {
        let command = line.trim();
        match command.split_whitespace().next().unwrap_or("") {
            "" => continue,
            "quit" | "exit" => break,
            "help" => {
                let _ = write!(out, "{HELP}");
            }
            "rules" => {
                let _ = write!(out, "{}", knowledge.save_text());
            }
            "save" => match store.save(&knowledge) {
                Ok(()) => {
                    let _ = writeln!(out, "saved `{}`", path.display());
                }
                Err(e) => {
                    let _ = writeln!(out, "error: {e}");
                }
            },
            "ask" => ask(&knowledge, command, &mut out),
            _ => match session::parse_line(command, 0) {
                Err(e) => {
                    let _ = write!(out, "{}", e.render("input", command));
                }
                Ok(Line::Nothing) => {}
                Ok(Line::Instance(decl)) => {
                    let id = decl.id.text.clone();
                    match knowledge.with_instance(decl) {
                        Ok(k) => {
                            knowledge = k;
                            let _ = writeln!(out, "added `{id}`");
                        }
                        Err(r) => {
                            let _ = write!(out, "{r}");
                        }
                    }
                }
                Ok(Line::Correct(c)) => {
                    if let Some(k) = correct(&knowledge, &c, &mut store, &mut input, &mut out) {
                        knowledge = k;
                    }
                }
            },
        }
    }
    if store.pending() > 0 {
        store.save(&knowledge).map_err(|e| e.to_string())?;
        let _ = writeln!(out, "saved `{}`", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn prompt(input: &mut impl BufRead, out: &mut impl Write, text: &str) -> Option<String> {
    let _ = write!(out, "{text}");
    let _ = out.flush();
    let mut line = String::new();
    match input.read_line(&mut line) {
        Ok(0) | Err(_) => None,
        Ok(_) => Some(line),
    }
}

fn ask(knowledge: &Knowledge, command: &str, out: &mut impl Write) {
    let rest = command.strip_prefix("ask").unwrap_or("").trim();
    // The same subjects as a correction: `ask ID SLOT` or `ask SLOT(A, B)`.
    let correction = session::parse_line(&format!("correct {rest} = x pick x"), 0);
    let target = match correction {
        Ok(Line::Correct(c)) => knowledge.target(&c).map_err(|e| e.to_string()),
        _ => Err("expected `ask ID SLOT` or `ask SLOT(A, B)`".to_string()),
    };
    match target.and_then(|t| {
        framescript_runtime::explain::explain(knowledge.kb(), &t.instance, &t.slot, &t.args).map_err(|e| e.to_string())
    }) {
        Ok(e) => {
            let value = e.value.as_ref().map_or("no value".to_string(), Value::to_string);
            let _ = write!(out, "{} = {value}\n{e}", rest);
        }
        Err(m) => {
            let _ = writeln!(out, "error: {m}");
        }
    }
}

/// One correction, asking what the line does not say; the new knowledge when it is kept.
fn correct(
    knowledge: &Knowledge,
    c: &session::Correction,
    store: &mut Store,
    input: &mut impl BufRead,
    out: &mut impl Write,
) -> Option<Knowledge> {
    let proposal = match knowledge.propose_correction(c) {
        Ok(p) => p,
        Err(m) => {
            let _ = writeln!(out, "error: {m}");
            return None;
        }
    };
    show(&proposal, c, out);
    let picks = match &c.picks {
        Some(written) => match written.iter().map(|p| proposal.find(p)).collect::<Result<Vec<_>, _>>() {
            Ok(p) => p,
            Err(e) => {
                let _ = writeln!(out, "error: {e}");
                return None;
            }
        },
        None => loop {
            let line = prompt(input, out, "pick the differences by number (e.g. `1 3`; empty cancels): ")?;
            if line.trim().is_empty() {
                let _ = writeln!(out, "cancelled; nothing changed");
                return None;
            }
            let numbers: Result<Vec<usize>, _> = line
                .split(|ch: char| ch == ',' || ch.is_whitespace())
                .filter(|w| !w.is_empty())
                .map(str::parse::<usize>)
                .collect();
            match numbers {
                Ok(n) if !n.is_empty() && n.iter().all(|&k| k >= 1 && k <= proposal.differences.len()) => {
                    break n.into_iter().map(|k| k - 1).collect();
                }
                _ => {
                    let _ = writeln!(out, "give numbers between 1 and {}", proposal.differences.len());
                }
            }
        },
    };
    // Ask for a case name only when the line left the rest to ask too.
    let case = match (&c.because, c.picks.is_none() && proposal.target.args.is_empty()) {
        (Some(id), _) => Some(id.clone()),
        (None, false) => None,
        (None, true) => {
            let line = prompt(input, out, "name of the new cornerstone case (empty for a fresh one): ")?;
            Some(line.trim().to_string()).filter(|s| !s.is_empty())
        }
    };
    let update = match proposal.apply(knowledge, &picks, case.as_deref()) {
        Ok(u) => u,
        Err(e) => {
            let _ = writeln!(out, "error: {e}");
            return None;
        }
    };
    let _ = writeln!(out, "new rule, as {}:\n  {}", update.edit.placement, update.rule_text);
    let scripted = c.picks.is_some();
    if !update.changes.is_empty() {
        let _ = writeln!(out, "it changes the answers of stored cases:");
        for change in &update.changes {
            let _ = writeln!(out, "  {change}");
        }
        let accepted = if scripted { c.accept } else { yes(input, out, "accept these changes? [y/n] ")? };
        if !accepted {
            let _ = writeln!(out, "refused; nothing changed");
            return None;
        }
    }
    if !scripted && !yes(input, out, "keep it? [y/n] ")? {
        let _ = writeln!(out, "nothing changed");
        return None;
    }
    if let Err(e) = store.record(&update.edit) {
        let _ = writeln!(out, "error: the rule could not be journaled, so it is not kept: {e}");
        return None;
    }
    let _ = writeln!(out, "kept");
    Some(update.knowledge)
}

fn yes(input: &mut impl BufRead, out: &mut impl Write, question: &str) -> Option<bool> {
    loop {
        let answer = prompt(input, out, question)?;
        match answer.trim() {
            "y" | "yes" => return Some(true),
            "n" | "no" => return Some(false),
            _ => {}
        }
    }
}

/// The case beside the cornerstone case, and the numbered differences.
fn show(p: &Proposal, c: &session::Correction, out: &mut impl Write) {
    let show = |v: &Option<Value>| v.as_ref().map_or("-".to_string(), Value::to_string);
    let subject = match &c.subject {
        Subject::Instance(i) => format!("{i}.{}", p.slot),
        Subject::Relation(args) => format!("{}({})", p.slot, args.join(", ")),
    };
    let _ = writeln!(
        out,
        "{subject} is {}, should be {}; the last rule evaluated is rule {} ({}): {}",
        show(&p.old),
        p.new,
        p.last,
        p.last_held,
        p.last_rule
    );
    let corner = p.cornerstone.clone().unwrap_or_else(|| "(none)".into());
    let width = p.comparison.iter().map(|c| c.slot.len()).max().unwrap_or(4).max(4);
    let cw = p.comparison.iter().map(|c| show(&c.current).len()).max().unwrap_or(0).max("this case".len());
    let _ = writeln!(out, "  {:width$}  {:cw$}  cornerstone {corner}", "slot", "this case");
    for row in &p.comparison {
        let _ = writeln!(out, "  {:width$}  {:cw$}  {}", row.slot, show(&row.current), show(&row.cornerstone));
    }
    if p.differences.is_empty() {
        let _ = writeln!(out, "no differences: the cases agree on every slot offered");
    } else {
        let _ = writeln!(out, "differences:");
        for (i, d) in p.differences.iter().enumerate() {
            let _ = writeln!(out, "  {}. {}", i + 1, d.text);
        }
    }
}
