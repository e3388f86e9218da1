//! Update-to-live latency: a trainer's correction of a slot that has 50 rules, from the
//! picked differences to the first read that uses the new rule, and until its optimised code
//! serves. Medians of repeated runs.

use framescript::kb::Value;
use framescript_runtime::live::LiveKb;
use framescript_runtime::session::replay;
use framescript_runtime::Knowledge;
use std::time::{Duration, Instant};

const ZONES: usize = 60;

/// A building frame like the rescue domain's, whose goal has `rules` rules learnt from as many
/// corrections.
fn trained(rules: usize) -> Knowledge {
    let zones: Vec<String> = (0..ZONES).map(|i| format!("z{i}")).collect();
    let base = format!(
        "building ako object with
    zone:
        range [{}]
    fieryness:
        range [unburnt, heating, burning, inferno, extinguished, burnt_out]
    temperature:
        range number
    scouted:
        range [yes, no]
    goal:
        range [none, scout, douse]
        if_needed
            if true then none because building0
",
        zones.join(", ")
    );
    let mut session = String::new();
    for i in 1..rules {
        let goal = if i % 2 == 0 { "scout" } else { "douse" };
        session.push_str(&format!(
            "frame(b{i}, [building], [zone: z{i}, fieryness: burning, temperature: {}, scouted: no]);\ncorrect b{i} goal = {goal} pick zone == z{i}\n",
            20 + i
        ));
    }
    let k = Knowledge::parse("base", &base).unwrap();
    let (k, _) = replay(k, &session).finished().unwrap_or_else(|e| panic!("{}", e.render("s", &session)));
    Knowledge::parse("trained", &k.save_text()).unwrap()
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    let rules = 50;
    let knowledge = trained(rules - 1);
    let (mut ka, mut compile, mut first_read, mut total, mut optimised) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for run in 0..41 {
        let mut kb = LiveKb::new(knowledge.clone()).unwrap();
        kb.create(
            "x",
            &["building"],
            &[("zone", Value::Atom(format!("z{}", ZONES - 1))), ("scouted", Value::Atom("yes".into()))],
        )
        .unwrap();
        for i in 0..1000 {
            kb.create(&format!("w{i}"), &["building"], &[("zone", Value::Atom(format!("z{}", i % ZONES)))]).unwrap();
        }
        assert_eq!(kb.get("x", "goal").unwrap(), Some(Value::Atom("none".into())));
        // A trainer takes seconds between corrections: the first builds are done.
        kb.wait_for_optimised();
        let proposal = kb.correct("x", "goal", &[], Value::Atom("douse".into())).unwrap();
        let pick = proposal.find(&format!("zone == z{}", ZONES - 1)).unwrap();
        let t0 = Instant::now();
        let update = kb.apply(&proposal, &[pick], None).unwrap();
        let t1 = Instant::now();
        kb.commit(update).unwrap();
        let t2 = Instant::now();
        let v = kb.get("x", "goal").unwrap();
        let t3 = Instant::now();
        assert_eq!(v, Some(Value::Atom("douse".into())));
        kb.wait_for_optimised();
        let t4 = Instant::now();
        assert_eq!(kb.get("x", "goal").unwrap(), Some(Value::Atom("douse".into())));
        if run > 0 {
            optimised.push(t4 - t1);
            ka.push(t1 - t0);
            compile.push(t2 - t1);
            first_read.push(t3 - t2);
            total.push(t3 - t0);
        }
    }
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!("update-to-live, a slot with {rules} rules, 1001 instances (medians of 40):");
    println!("  new rule built and checked against the stored cases {:>8.3} ms", ms(median(ka)));
    println!("  committed: the slot's rules walked, its code queued {:>8.3} ms", ms(median(compile)));
    println!("  first read with the new rule (decides the instance)  {:>8.3} ms", ms(median(first_read)));
    println!("  total                                                {:>8.3} ms", ms(median(total)));
    println!("  (the optimised build, on another thread, serves after {:>6.3} ms)", ms(median(optimised)));
}
