//! Bad input never panics: random and damaged session lines get located errors, and damaged
//! journals load or give an error, never a crash and never a half-applied edit.

use framescript_runtime::session::replay;
use framescript_runtime::store::Store;
use framescript_runtime::Knowledge;
use proptest::prelude::*;

const BASE: &str = "\
building ako object with
    fieryness:
        range [unburnt, heating, burning]
    temperature:
        range number
    goal:
        range [none, douse]
        if_needed
            if true then none because building0
";

const GOOD: &str = "frame(b1, [building], [fieryness: burning, temperature: 30]);\ncorrect b1 goal = douse pick fieryness == burning because hot\n";

fn words() -> impl Strategy<Value = String> {
    let word = prop_oneof![
        Just("correct".to_string()),
        Just("pick".to_string()),
        Just("because".to_string()),
        Just("accept".to_string()),
        Just("and".to_string()),
        Just("=".to_string()),
        Just("==".to_string()),
        Just("b1".to_string()),
        Just("goal".to_string()),
        Just("douse".to_string()),
        Just("fieryness".to_string()),
        Just("burning".to_string()),
        Just("frame(".to_string()),
        Just("before(b1,".to_string()),
        Just(")".to_string()),
        "[a-z_(),\\[\\]:;=!<>. 0-9\"%\\\\]{0,12}",
    ];
    prop::collection::vec(word, 0..10).prop_map(|w| w.join(" "))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn any_session_line_replays_or_fails_with_a_located_error(line in words(), prefix in 0..GOOD.len()) {
        let k = Knowledge::parse("base", BASE).unwrap();
        // A good line, cut anywhere, then a random one.
        let cut = GOOD.char_indices().map(|(i, _)| i).take_while(|&i| i <= prefix).last().unwrap_or(0);
        let text = format!("{}\n{line}\n", &GOOD[..cut]);
        let r = replay(k, &text);
        if let Some(e) = r.error {
            let rendered = e.render("s.session", &text);
            prop_assert!(rendered.contains("s.session:"), "{rendered}");
        }
    }

    #[test]
    fn a_damaged_journal_loads_or_is_an_error(flips in prop::collection::vec((0usize..4000, any::<u8>()), 1..4), cut in 0usize..4000) {
        let dir = std::env::temp_dir().join(format!("framescript-damage-{}-{}", std::process::id(), cut));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("kb.fs");
        let k = Knowledge::parse("base", BASE).unwrap();
        let mut store = Store::create(&path, &k).unwrap();
        let (_, edits) = replay(k, GOOD).finished().unwrap();
        for e in &edits {
            store.record(e).unwrap();
        }
        let journal = Store::journal_path(&path);
        let mut bytes = std::fs::read(&journal).unwrap();
        for (at, b) in flips {
            if !bytes.is_empty() {
                let i = at % bytes.len();
                bytes[i] = b;
            }
        }
        bytes.truncate(cut.min(bytes.len()));
        std::fs::write(&journal, &bytes).unwrap();
        match Store::open(&path) {
            // Either the whole edit or none of it.
            Ok((_, loaded)) => {
                let rules = loaded.save_text().matches("then douse").count();
                prop_assert!(rules <= 1);
                prop_assert_eq!(rules == 1, loaded.kb().case("hot").is_some());
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
