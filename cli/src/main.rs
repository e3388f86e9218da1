//! `fsc`, the FrameScript compiler's command line.

mod train;

use clap::{Parser, Subcommand, ValueEnum};
use framescript::check::{check_source, Checked};
use framescript::diagnostic::{Diagnostic, SourceFile};
use framescript::kb::{Instance, KnowledgeBase, Value};
use framescript::{format, interp};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "fsc",
    version,
    about = "The FrameScript compiler: check, format and evaluate knowledge bases of frames and Ripple-Down Rules"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum MessageFormat {
    Human,
    Json,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum Backend {
    /// The reference interpreter.
    Interp,
    /// Native code from the Cranelift JIT, one batch over columns.
    Jit,
    /// Every back end; any disagreement is an error naming the case.
    All,
}

#[derive(Subcommand)]
enum Command {
    /// Check files: every error and warning at once. Exit 0 without errors, 1 with.
    Check {
        /// The files to check; each is a knowledge base of its own.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// `human` (rustc-style, on stderr) or `json` (one object per diagnostic, on stdout).
        #[arg(long, value_enum, default_value = "human")]
        message_format: MessageFormat,
    },
    /// Print a file in the canonical layout.
    Fmt {
        /// The knowledge base (`.fs`).
        file: PathBuf,
        /// Exit 1 if the file is not in canonical layout; print nothing else on success.
        #[arg(long, conflicts_with = "write")]
        check: bool,
        /// Rewrite the file in place.
        #[arg(long)]
        write: bool,
    },
    /// Ask a slot of an instance; prints its value alone.
    Query {
        /// The knowledge base (`.fs`).
        file: PathBuf,
        /// The instance (`frame(...)`) or cornerstone case (`case(...)`) to ask.
        #[arg(long)]
        instance: String,
        /// The slot, with arguments for a relation slot: `goal`, `before(g1, g2)`.
        #[arg(long)]
        slot: String,
        /// Also print the rules tried, the rule that fired and its cornerstone case.
        #[arg(long)]
        explain: bool,
        /// With `--explain`: the explanation as one JSON object.
        #[arg(long, requires = "explain")]
        json: bool,
    },
    /// Decide a slot for a batch of cases, one JSON object of slot values per input line.
    Eval {
        /// The knowledge base (`.fs`).
        file: PathBuf,
        /// The generic frame the cases are instances of.
        #[arg(long)]
        frame: String,
        /// The slot to decide (its `if_needed` rules, else its default).
        #[arg(long)]
        slot: String,
        /// A JSON Lines file; a missing key is a missing value; `-` reads standard input.
        #[arg(long)]
        cases: PathBuf,
        #[arg(long, value_enum, default_value = "interp")]
        backend: Backend,
    },
    /// Write the knowledge base as Rust source (enums, structs, decision functions), for build
    /// scripts; the `frames!` macro generates the same code.
    EmitRust {
        /// The knowledge base (`.fs`).
        file: PathBuf,
        /// Where to write the source (standard output without it).
        #[arg(short = 'o', long = "output")]
        output: Option<PathBuf>,
    },
    /// Teach a knowledge base by correcting its decisions: interactively, by replaying a
    /// session file (`--script`), or by carrying out again the corrections of a journal
    /// (`--replay`). Kept rules are journaled beside the file at once.
    Train {
        /// The knowledge base (`.fs`); its journal (`.fs.journal`) is replayed first.
        file: PathBuf,
        /// Replay this session file instead of asking, and write the result to `-o`.
        #[arg(long, requires = "output", conflicts_with = "replay")]
        script: Option<PathBuf>,
        /// Where `--script` writes the trained knowledge base.
        #[arg(short = 'o', long = "output", requires = "script")]
        output: Option<PathBuf>,
        /// Carry out the corrections of this journal (one moved aside as orphaned, when the
        /// file was edited by hand) through knowledge acquisition, keep those that still
        /// apply, say why the others do not, and save.
        #[arg(long, value_name = "JOURNAL")]
        replay: Option<PathBuf>,
    },
    /// Check and query the built-in rescue knowledge base (the examples of the language reference).
    Demo,
    /// Compile every rule set to C-ABI decision functions in an object file, with a C header.
    Build {
        /// The knowledge base (`.fs`).
        file: PathBuf,
        /// The object file to write.
        #[arg(short = 'o', long = "output")]
        output: Option<PathBuf>,
        /// The C header to write.
        #[arg(long)]
        header: Option<PathBuf>,
    },
    /// Measure a slot's rule set on random instances: ns per entity for each back end, and
    /// the compile time. Build with `--release` for meaningful figures.
    Bench {
        /// The knowledge base (`.fs`).
        file: PathBuf,
        #[arg(long)]
        frame: String,
        #[arg(long)]
        slot: String,
        /// How many random instances.
        #[arg(long, default_value_t = 1_000_000)]
        entities: usize,
        /// Also print ns per entity for 10^3 to 10^7 instances.
        #[arg(long)]
        scaling: bool,
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Serve the Language Server Protocol over standard input and output, for editors: the
    /// diagnostics of `fsc check` as you type, hover, navigation, completion and formatting.
    Lsp,
}

/// A failure that is the user's invocation or the file system, not the program: exit 2.
struct UsageError(String);

type Outcome = Result<ExitCode, UsageError>;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Command::Check { files, message_format } => check(&files, message_format),
        Command::Fmt { file, check, write } => fmt(&file, check, write),
        Command::Lsp => lsp(),
        Command::Query { file, instance, slot, explain, json } => query(&file, &instance, &slot, explain, json),
        Command::Eval { file, frame, slot, cases, backend } => eval(&file, &frame, &slot, &cases, backend),
        Command::Demo => demo(),
        Command::EmitRust { file, output } => emit_rust(&file, output.as_deref()),
        Command::Train { file, script, output, replay } => match (script, output, replay) {
            (Some(script), Some(output), _) => train::script(&file, &script, &output).map_err(UsageError),
            (_, _, Some(journal)) => train::replay(&file, &journal).map_err(UsageError),
            _ => train::interactive(&file).map_err(UsageError),
        },
        Command::Build { file, output, header } => build(&file, output.as_deref(), header.as_deref()),
        Command::Bench { file, frame, slot, entities, scaling, seed } => {
            bench(&file, &frame, &slot, entities, scaling, seed)
        }
    };
    match outcome {
        Ok(code) => code,
        Err(UsageError(message)) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}

/// The text of a file, or of standard input for `-`.
fn read_text(path: &Path) -> Result<String, UsageError> {
    if path == Path::new("-") {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut s)
            .map_err(|e| UsageError(format!("cannot read standard input: {e}")))?;
        return Ok(s);
    }
    std::fs::read_to_string(path).map_err(|e| UsageError(format!("cannot read `{}`: {e}", path.display())))
}

fn read(path: &Path) -> Result<SourceFile, UsageError> {
    Ok(SourceFile::new(path.display().to_string(), read_text(path)?))
}

fn print_human(file: &SourceFile, diagnostics: &[Diagnostic]) {
    let color = std::io::stderr().is_terminal();
    eprint!("{}", file.render_all(diagnostics, color));
}

fn summary(name: &str, diagnostics: &[Diagnostic]) {
    let errors = diagnostics.iter().filter(|d| d.is_error()).count();
    let warnings = diagnostics.len() - errors;
    let plural = |n: usize, w: &str| {
        if n == 1 {
            format!("1 {w}")
        } else {
            format!("{n} {w}s")
        }
    };
    if errors > 0 {
        eprintln!(
            "error: `{name}` has {}{}",
            plural(errors, "error"),
            if warnings > 0 { format!(" and {}", plural(warnings, "warning")) } else { String::new() }
        );
    } else if warnings > 0 {
        eprintln!("warning: `{name}` has {}", plural(warnings, "warning"));
    }
}

/// Reads and checks a file; on errors prints them and gives `Err(exit 1)`.
fn load(path: &Path) -> Result<Result<(SourceFile, Checked), ExitCode>, UsageError> {
    let file = read(path)?;
    let (_, checked) = check_source(&file.text);
    if checked.has_errors() {
        print_human(&file, &checked.diagnostics);
        summary(&file.name, &checked.diagnostics);
        return Ok(Err(ExitCode::from(1)));
    }
    let warnings: Vec<Diagnostic> = checked.diagnostics.clone();
    if !warnings.is_empty() {
        print_human(&file, &warnings);
    }
    Ok(Ok((file, checked)))
}

fn check(files: &[PathBuf], message_format: MessageFormat) -> Outcome {
    let mut failed = false;
    let mut sources = Vec::new();
    for path in files {
        sources.push(read(path)?);
    }
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    for file in &sources {
        let (_, checked) = check_source(&file.text);
        failed |= checked.has_errors();
        match message_format {
            MessageFormat::Human => {
                print_human(file, &checked.diagnostics);
                summary(&file.name, &checked.diagnostics);
            }
            MessageFormat::Json => {
                for d in &checked.diagnostics {
                    let line = serde_json::to_string(&file.to_json(d)).expect("diagnostics serialise");
                    let _ = writeln!(out, "{line}");
                }
            }
        }
    }
    Ok(ExitCode::from(u8::from(failed)))
}

fn lsp() -> Outcome {
    match framescript_lsp::run_stdio() {
        Ok(framescript_lsp::Ended::Cleanly) => Ok(ExitCode::SUCCESS),
        // The protocol's exit code for `exit` without `shutdown`.
        Ok(framescript_lsp::Ended::Abruptly) => Ok(ExitCode::from(1)),
        Err(e) => Err(UsageError(format!("the client's connection failed: {e}"))),
    }
}

fn fmt(path: &Path, check: bool, write: bool) -> Outcome {
    let file = read(path)?;
    let (program, diagnostics) = framescript::syntax::parse(&file.text);
    if diagnostics.iter().any(Diagnostic::is_error) {
        print_human(&file, &diagnostics);
        eprintln!("error: `{}` cannot be formatted until it parses", file.name);
        return Ok(ExitCode::from(1));
    }
    let formatted = format::format_program(&program);
    if check {
        if formatted != file.text {
            let line = first_difference(&file.text, &formatted);
            eprintln!(
                "`{}` is not in canonical layout (first difference at line {line}); run `fsc fmt --write {}`",
                file.name, file.name
            );
            return Ok(ExitCode::from(1));
        }
        return Ok(ExitCode::SUCCESS);
    }
    if write {
        if formatted != file.text {
            std::fs::write(path, &formatted)
                .map_err(|e| UsageError(format!("cannot write `{}`: {e}", path.display())))?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    print!("{formatted}");
    Ok(ExitCode::SUCCESS)
}

fn first_difference(a: &str, b: &str) -> usize {
    a.lines().zip(b.lines()).position(|(x, y)| x != y).unwrap_or_else(|| a.lines().count().min(b.lines().count())) + 1
}

/// `goal` or `before(g1, g2)`.
fn parse_slot(text: &str) -> Result<(String, Vec<String>), UsageError> {
    let text = text.trim();
    let Some(open) = text.find('(') else {
        return Ok((text.to_string(), Vec::new()));
    };
    let Some(inner) = text[open + 1..].strip_suffix(')') else {
        return Err(UsageError(format!("`{text}`: a relation slot is written `NAME(ARG, ...)`")));
    };
    let args = inner.split(',').map(|a| a.trim().to_string()).filter(|a| !a.is_empty()).collect();
    Ok((text[..open].trim().to_string(), args))
}

fn find_instance<'k>(kb: &'k KnowledgeBase, name: &str) -> Result<&'k Instance, UsageError> {
    kb.instance(name).or_else(|| kb.case(name)).ok_or_else(|| {
        let names: Vec<&str> = kb.instances.iter().chain(kb.cases.iter()).map(|i| i.name.as_str()).collect();
        let hint = framescript::check::suggest::nearest(name, names.iter().copied())
            .map(|c| format!("; did you mean `{c}`?"))
            .unwrap_or_default();
        UsageError(format!("no instance or case named `{name}`{hint}"))
    })
}

fn query(path: &Path, instance: &str, slot: &str, explain: bool, json: bool) -> Outcome {
    let (_, checked) = match load(path)? {
        Ok(ok) => ok,
        Err(code) => return Ok(code),
    };
    let kb = &checked.kb;
    let this = find_instance(kb, instance)?;
    let (slot, arg_names) = parse_slot(slot)?;
    let interpreter = interp::Interpreter::new(kb);
    let args = arg_names
        .iter()
        .map(|a| interpreter.argument(a))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| UsageError(e.to_string()))?;
    let decision = interpreter.query(this, &slot, &args).map_err(|e| UsageError(e.to_string()))?;
    match &decision.value {
        _ if json => {}
        Some(v) => println!("{v}"),
        None => eprintln!("note: `{slot}` of `{instance}` has no value"),
    }
    if explain {
        let e = framescript_runtime::explain::explanation(kb, this, &slot, &args, &decision);
        if json {
            println!("{}", serde_json::to_string(&e).expect("explanations serialise"));
        } else {
            print!("{e}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// A JSON value as a slot value of a case, checked against the slot's range.
fn json_value(kb: &KnowledgeBase, frame: usize, key: &str, v: &serde_json::Value) -> Result<Option<Value>, String> {
    let Some((_, slot)) = kb.slot(frame, key) else {
        return Err(format!("`{}` has no slot `{key}`", kb.frames[frame].name));
    };
    use framescript::kb::Range;
    let value = match v {
        serde_json::Value::Null => return Ok(None),
        serde_json::Value::Number(n) => Value::Number(n.as_f64().unwrap_or(f64::NAN)),
        serde_json::Value::String(s) => match &slot.range {
            Range::Frame(_) => Value::Ref(s.clone()),
            _ => Value::Atom(s.clone()),
        },
        serde_json::Value::Bool(b) => Value::Atom(b.to_string()),
        other => return Err(format!("slot `{key}`: cannot use {other} as a value")),
    };
    if !slot.range.admits(kb, &value) {
        let range = match &slot.range {
            Range::Enum(_) | Range::Frame(_) => slot.range.phrase(kb),
            _ => "a number in its range".to_string(),
        };
        return Err(format!("slot `{key}` must be {range}, not {v}"));
    }
    Ok(Some(value))
}

fn json_of(v: &Value) -> serde_json::Value {
    match v {
        Value::Number(n) => serde_json::json!(n),
        other => serde_json::Value::String(other.to_string()),
    }
}

/// One input line of `fsc eval`: an instance of the frame and the arguments of the slot.
struct Case {
    line: usize,
    instance: Instance,
    args: Vec<Value>,
}

fn parse_case(
    kb: &KnowledgeBase,
    frame: usize,
    slot: &str,
    params: &[(String, usize)],
    interpreter: &interp::Interpreter<'_>,
    line: usize,
    text: &str,
) -> Result<Case, String> {
    let object: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(text).map_err(|e| format!("not a JSON object: {e}"))?;
    let mut instance =
        Instance { name: format!("case {line}"), frames: vec![frame], values: Vec::new(), span: Default::default() };
    let mut args = vec![None; params.len()];
    for (key, v) in &object {
        if let Some(i) = params.iter().position(|(p, _)| p == key) {
            let name = v.as_str().ok_or_else(|| format!("argument `{key}` must name an instance or frame"))?;
            args[i] = Some(interpreter.argument(name).map_err(|e| e.to_string())?);
            continue;
        }
        if let Some(value) = json_value(kb, frame, key, v)? {
            instance.values.push((key.clone(), value));
        }
    }
    let args = args
        .into_iter()
        .zip(params)
        .map(|(a, (p, _))| a.ok_or_else(|| format!("argument `{p}` of `{slot}` is missing")))
        .collect::<Result<_, _>>()?;
    Ok(Case { line, instance, args })
}

fn eval(path: &Path, frame_name: &str, slot: &str, cases: &Path, backend: Backend) -> Outcome {
    let (_, checked) = match load(path)? {
        Ok(ok) => ok,
        Err(code) => return Ok(code),
    };
    let kb = &checked.kb;
    let frame = kb.frame(frame_name).ok_or_else(|| UsageError(format!("no generic frame named `{frame_name}`")))?;
    let Some((_, decl)) = kb.slot(frame, slot) else {
        return Err(UsageError(format!("`{frame_name}` has no slot `{slot}`")));
    };
    let params = decl.params.clone();
    let input = read_text(cases)?;
    let interpreter = interp::Interpreter::new(kb);
    let parsed: Vec<Result<Case, (usize, String)>> = input
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(n, l)| parse_case(kb, frame, slot, &params, &interpreter, n + 1, l).map_err(|e| (n + 1, e)))
        .collect();
    let good: Vec<&Case> = parsed.iter().filter_map(|c| c.as_ref().ok()).collect();
    let native = if backend == Backend::Interp {
        None
    } else {
        let plan = framescript::batch::Plan::new(kb, frame, slot, framescript::jit::Options::default())
            .map_err(|e| UsageError(format!("`{frame_name}.{slot}` cannot run on the JIT: {e}")))?;
        let rows: Vec<framescript::batch::Row> = good
            .iter()
            .map(|c| framescript::batch::Row { values: c.instance.values.clone(), args: c.args.clone() })
            .collect();
        Some(plan.decide(kb, &rows).map_err(|e| UsageError(e.to_string()))?)
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut failed = false;
    let mut k = 0;
    for case in &parsed {
        let case = match case {
            Ok(case) => case,
            Err((line, e)) => {
                failed = true;
                eprintln!("error: {}:{line}: {e}", cases.display());
                let _ = writeln!(out, "{}", serde_json::json!({"case": line, "error": e}));
                continue;
            }
        };
        let jit_value = native.as_ref().map(|v| v[k].clone());
        k += 1;
        let mut obj = serde_json::Map::new();
        obj.insert("case".into(), serde_json::json!(case.line));
        if backend == Backend::Jit {
            obj.insert("conclusion".into(), jit_value.flatten().as_ref().map_or(serde_json::Value::Null, json_of));
            let _ = writeln!(out, "{}", serde_json::Value::Object(obj));
            continue;
        }
        let decision = match interpreter.query(&case.instance, slot, &case.args) {
            Ok(d) => d,
            Err(e) => {
                failed = true;
                eprintln!("error: {}:{}: {e}", cases.display(), case.line);
                continue;
            }
        };
        if let Some(jit) = jit_value {
            if jit != decision.value {
                let show = |v: &Option<Value>| v.as_ref().map_or("no value".to_string(), |v| v.to_string());
                eprintln!(
                    "error: back ends disagree on case {} ({}:{}): interp gives {}, jit gives {}",
                    case.line,
                    cases.display(),
                    case.line,
                    show(&decision.value),
                    show(&jit)
                );
                failed = true;
            }
        }
        obj.insert("conclusion".into(), decision.value.as_ref().map_or(serde_json::Value::Null, json_of));
        obj.insert("source".into(), serde_json::to_value(decision.source).expect("serialises"));
        if let Some(trace) = &decision.trace {
            let rules = decl.rule.as_ref().expect("a trace comes from rules");
            obj.insert(
                "rule".into(),
                trace.fired.map_or(serde_json::Value::Null, |r| serde_json::json!(rules.rules[r].number)),
            );
            obj.insert(
                "cornerstone".into(),
                trace.cornerstone.clone().map_or(serde_json::Value::Null, serde_json::Value::String),
            );
        }
        let _ = writeln!(out, "{}", serde_json::Value::Object(obj));
    }
    Ok(ExitCode::from(u8::from(failed)))
}

fn build(path: &Path, output: Option<&Path>, header: Option<&Path>) -> Outcome {
    if output.is_none() && header.is_none() {
        return Err(UsageError("say what to write: `-o OUT.o`, `--header OUT.h`, or both".into()));
    }
    let (file, checked) = match load(path)? {
        Ok(ok) => ok,
        Err(code) => return Ok(code),
    };
    let name = Path::new(&file.name).file_name().map_or("rules".into(), |n| n.to_string_lossy().into_owned());
    let artifact =
        framescript::object::build(&checked.kb, &name).map_err(|e| UsageError(format!("cannot compile: {e}")))?;
    for (slot, why) in &artifact.skipped {
        eprintln!("warning: `{slot}` is left out of the object file: it has no native form yet ({why})");
    }
    let write = |p: &Path, bytes: &[u8]| {
        std::fs::write(p, bytes).map_err(|e| UsageError(format!("cannot write `{}`: {e}", p.display())))
    };
    if let Some(o) = output {
        write(o, &artifact.object)?;
    }
    if let Some(h) = header {
        write(h, artifact.header.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}

fn bench(path: &Path, frame_name: &str, slot: &str, entities: usize, scaling: bool, seed: u64) -> Outcome {
    let (_, checked) = match load(path)? {
        Ok(ok) => ok,
        Err(code) => return Ok(code),
    };
    let kb = &checked.kb;
    let frame = kb.frame(frame_name).ok_or_else(|| UsageError(format!("no generic frame named `{frame_name}`")))?;
    if entities == 0 {
        return Err(UsageError("--entities must be at least 1".into()));
    }
    let r = framescript_testkit::measure(kb, frame, slot, entities, seed).map_err(|e| UsageError(e.to_string()))?;
    if cfg!(debug_assertions) {
        println!("note: a debug build; build with --release for meaningful figures");
    }
    println!(
        "{frame_name}.{slot}: {} rules, {} tests, {} entities, {:?} form chosen",
        r.rules, r.tests, r.entities, r.form
    );
    println!("  compile          {:>10.3} ms (median of 15)", r.compile.as_secs_f64() * 1e3);
    println!("  compile, quick   {:>10.3} ms (median of 15)", r.compile_quick.as_secs_f64() * 1e3);
    println!(
        "  cost model       {:>10.3} ns/entity selecting, {:.3} branching (estimates)",
        r.estimates.0, r.estimates.1
    );
    println!("  interpreter      {:>10.3} ns/entity", r.interp_ns);
    println!("  interpreter, explained {:>4.3} ns/entity (every rule tried recorded)", r.interp_explained_ns);
    println!("  jit batch        {:>10.3} ns/entity  ({:.0}x the interpreter)", r.batch_ns, r.interp_ns / r.batch_ns);
    println!("  jit batch, other form {:>5.3} ns/entity", r.other_form_batch_ns);
    println!("  jit per instance {:>10.3} ns/entity", r.each_ns);
    if scaling {
        let sizes = [1_000, 10_000, 100_000, 1_000_000, 10_000_000];
        println!("  {:>12}  {:>12}", "entities", "ns/entity");
        for (n, ns) in
            framescript_testkit::scaling(kb, frame, slot, &sizes, seed).map_err(|e| UsageError(e.to_string()))?
        {
            println!("  {n:>12}  {ns:>12.3}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn emit_rust(path: &Path, output: Option<&Path>) -> Outcome {
    let (file, checked) = match load(path)? {
        Ok(ok) => ok,
        Err(code) => return Ok(code),
    };
    let code = match framescript::rust::emit(&checked.kb) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: `{}` has no Rust form yet: {e}", file.name);
            return Ok(ExitCode::from(1));
        }
    };
    let code = format!("// Generated by `fsc emit-rust {}`. Do not edit.\n\n{code}", file.name);
    match output {
        Some(out) => {
            std::fs::write(out, code).map_err(|e| UsageError(format!("cannot write `{}`: {e}", out.display())))?
        }
        None => print!("{code}"),
    }
    Ok(ExitCode::SUCCESS)
}

const DEMO: &[(&str, &str)] = &[
    ("rescue_goals.fs", include_str!("../../tests/golden/rescue_goals.fs")),
    ("buildings.fs", include_str!("../../tests/golden/buildings.fs")),
    ("roads.fs", include_str!("../../tests/golden/roads.fs")),
    ("goal_order.fs", include_str!("../../tests/golden/goal_order.fs")),
    ("cylinder.fs", include_str!("../../tests/golden/cylinder.fs")),
];

fn demo() -> Outcome {
    let mut failed = false;
    for (name, text) in DEMO {
        let file = SourceFile::new(*name, *text);
        let (_, checked) = check_source(text);
        println!("== {name}: {} diagnostics", checked.diagnostics.len());
        if checked.has_errors() {
            print_human(&file, &checked.diagnostics);
            failed = true;
            continue;
        }
        let kb = &checked.kb;
        let interpreter = interp::Interpreter::new(kb);
        for instance in kb.instances.iter() {
            for &f in &instance.frames {
                for (_, slot) in kb.visible_slots(f) {
                    if slot.rule.is_none() {
                        continue;
                    }
                    if !slot.params.is_empty() {
                        // The goal order: every pair of goal instances.
                        for a in kb.instances.iter() {
                            for b in kb.instances.iter() {
                                let (Some(pa), Some(pb)) = (slot.params.first(), slot.params.get(1)) else {
                                    continue;
                                };
                                if a.name == b.name || !kb.instance_is_a(a, pa.1) || !kb.instance_is_a(b, pb.1) {
                                    continue;
                                }
                                let args = [Value::Ref(a.name.clone()), Value::Ref(b.name.clone())];
                                if let Ok(v) = interpreter.query_value(instance, &slot.name, &args) {
                                    println!(
                                        "{}({}, {}) = {}",
                                        slot.name,
                                        a.name,
                                        b.name,
                                        v.map_or("-".into(), |v| v.to_string())
                                    );
                                }
                            }
                        }
                        continue;
                    }
                    if let Ok(d) = interpreter.query(instance, &slot.name, &[]) {
                        let why = d
                            .trace
                            .as_ref()
                            .and_then(|t| t.cornerstone.clone())
                            .map(|c| format!("  (because {c})"))
                            .unwrap_or_default();
                        println!(
                            "{}.{} = {}{why}",
                            instance.name,
                            slot.name,
                            d.value.map_or("-".into(), |v| v.to_string())
                        );
                    }
                }
            }
        }
    }
    Ok(ExitCode::from(u8::from(failed)))
}
