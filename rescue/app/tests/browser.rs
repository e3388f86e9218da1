//! The trainer's interface in a real browser (headless Chromium through chromedriver), as a
//! trainer uses it: run a few steps, go on, rewind to a past step with the slider (the world as
//! the centre knew it then comes back), select a buried human on the map, correct its goal to
//! `unbury` with the buriedness difference, and see the rule in the RDR panel's tree, in the
//! knowledge base on disk (journaled at once, then saved) and in the human's goal at the next
//! step; then tick two goals and say which kind comes first. Each view is screenshotted to
//! `target/screenshots/`.
//!
//! Needs `chromedriver` and `chromium` on the path (`.ci/run` installs Debian's); without them
//! the test says so and passes, unless `CI` is set.

use fantoccini::{Client, ClientBuilder, Locator};
use std::io::BufRead;
use std::os::unix::process::CommandExt;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The built-in rules without the human rule of the rescue example (`docs/language.md`): a buried human's goal is `none`.
fn without_the_human_rule() -> String {
    let rule =
        "                except\n                if this buriedness == buried then unbury because case_brigade_1\n";
    let case = "case(case_brigade_1, [human], [buriedness: buried, health: injured, type: agent]);\n";
    let rules = rescue_centre::formulate::RULES;
    assert!(rules.contains(rule) && rules.contains(case), "the built-in rules hold the human rule");
    rules.replace(rule, "").replace(case, "")
}

/// A process killed with its whole group when dropped: chromedriver's browsers go with it even
/// when the test fails midway.
struct Killed(Child);
impl Drop for Killed {
    fn drop(&mut self) {
        // The child leads its own group (`process_group(0)`); never signal group 0 or 1.
        let group = self.0.id() as libc::pid_t;
        if group > 1 {
            // SAFETY: kill(2) with a negative pid signals that process group and nothing else.
            unsafe { libc::kill(-group, libc::SIGKILL) };
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

async fn wait_for(client: &Client, script: &str, what: &str) -> serde_json::Value {
    let start = Instant::now();
    loop {
        let v = client.execute(script, vec![]).await.unwrap();
        if !v.is_null() && v != serde_json::Value::Bool(false) {
            return v;
        }
        assert!(start.elapsed() < Duration::from_secs(30), "waited 30 s for {what}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// Waits until the rule marked fired in the rule trees is `rule`.
async fn fired_rule(client: &Client, rule: &str) {
    let script = format!(
        "const f = document.querySelector('#trees .fired'); return f !== null && f.getAttribute('data-rule') === '{rule}'"
    );
    wait_for(client, &script, &format!("the fired rule {rule}")).await;
}

fn screenshots() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/screenshots")
}

/// The whole window.
async fn screenshot(client: &Client, name: &str) {
    std::fs::write(screenshots().join(format!("{name}.png")), client.screenshot().await.unwrap()).unwrap();
}

/// One view (an element of the page) on its own.
async fn screenshot_of(client: &Client, id: &str, name: &str) {
    client.execute(&format!("document.getElementById('{id}').scrollIntoView()"), vec![]).await.unwrap();
    let png = client.find(Locator::Id(id)).await.unwrap().screenshot().await.unwrap();
    assert!(png.starts_with(b"\x89PNG"), "{id} screenshotted");
    std::fs::write(screenshots().join(format!("{name}.png")), png).unwrap();
}

async fn click(client: &Client, id: &str) {
    client.find(Locator::Id(id)).await.unwrap().click().await.unwrap();
}

async fn step_to(client: &Client, step: u32) {
    click(client, "step").await;
    let script = format!("return document.getElementById('time').textContent === 'step {step}'");
    wait_for(client, &script, &format!("step {step}")).await;
}

/// Ticks the check box of the difference that reads `text`.
async fn pick(client: &Client, text: &str) {
    for label in client.find_all(Locator::Css("#correction label")).await.unwrap() {
        if label.text().await.unwrap().trim() == text {
            label.find(Locator::Css("input")).await.unwrap().click().await.unwrap();
            return;
        }
    }
    panic!("the difference `{text}` is not offered");
}

/// Adds the rule of the correction shown, and gives its text.
async fn add_rule(client: &Client) -> String {
    click(client, "add-rule").await;
    wait_for(client, "return document.getElementById('new-rule') !== null", "the new rule").await;
    client.find(Locator::Id("new-rule")).await.unwrap().text().await.unwrap()
}

/// Ticks, in the goals table, the first goal of the first of `kinds` the centre has a goal of;
/// gives the goal and its kind.
async fn tick_goal(client: &Client, kinds: &[&str]) -> (u64, String) {
    let find = format!(
        "const g = {kinds:?}.map(k => known.goals.find(g => g.kind === k)).find(g => g); return g ? g.kind : null"
    );
    let kind = wait_for(client, &find, &format!("a goal of one of {kinds:?}")).await.as_str().unwrap().to_string();
    client.find(Locator::Id("goal-kind")).await.unwrap().select_by_value(&kind).await.unwrap();
    let script = format!(
        "const b = document.querySelector('tr.goal .order-pick'); \
         if (!b || b.closest('tr').children[2].textContent !== '{kind}') return null; \
         b.click(); return Number(b.value)"
    );
    (wait_for(client, &script, &format!("a {kind} goal")).await.as_u64().unwrap(), kind)
}

#[tokio::test]
async fn a_trainer_rewinds_corrects_a_buried_human_and_orders_two_goals_in_the_browser() {
    let found = |exe: &str| Command::new(exe).arg("--version").output().is_ok_and(|o| o.status.success());
    if !found("chromedriver") || !(found("chromium") || found("chromium-browser")) {
        assert!(std::env::var_os("CI").is_none(), "CI must have chromium and chromedriver");
        eprintln!("skipped: chromium and chromedriver are not installed (apt-get install chromium chromium-driver)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let rules = dir.path().join("rules.fs");
    std::fs::write(&rules, without_the_human_rule()).unwrap();
    let mut server = Command::new(env!("CARGO_BIN_EXE_rescue"))
        .args(["train", "--preset", "kobe", "--kb", rules.to_str().unwrap(), "--port", "0"])
        .stdout(Stdio::piped())
        .process_group(0)
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufReader::new(server.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let _server = Killed(server);
    let url = line.trim().strip_prefix("serving the trainer's interface on ").expect("the address").to_string();
    let port = free_port();
    let driver = Command::new("chromedriver")
        .arg(format!("--port={port}"))
        .stdout(Stdio::null())
        .process_group(0)
        .spawn()
        .unwrap();
    let _driver = Killed(driver);
    let caps = serde_json::json!({ "goog:chromeOptions": { "args": [
        "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1400,1600"
    ] } });
    let mut builder = ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new());
    builder.capabilities(caps.as_object().unwrap().clone());
    let start = Instant::now();
    let client = loop {
        match builder.connect(&format!("http://127.0.0.1:{port}")).await {
            Ok(c) => break c,
            Err(e) if start.elapsed() < Duration::from_secs(20) => {
                let _ = e;
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
            Err(e) => panic!("chromedriver: {e}"),
        }
    };
    // This run's screenshots only.
    let _ = std::fs::remove_dir_all(screenshots());
    std::fs::create_dir_all(screenshots()).unwrap();
    // The address with this start's token: the page's first load keeps it as a cookie and
    // leads to `/`, and every request of the page carries it from then on.
    assert!(url.contains("/?token="), "{url}");
    client.goto(&url).await.unwrap();
    wait_for(&client, "return typeof map !== 'undefined' && map !== null && map.areas.length > 0", "the map").await;
    let address = client.current_url().await.unwrap();
    assert_eq!((address.path(), address.query()), ("/", None), "the token leaves the address bar");
    let kb = wait_for(&client, "return document.getElementById('kb').textContent || null", "the rules file").await;
    assert_eq!(kb, format!("rules in {} (0 corrections journaled since the last save)", rules.display()));

    // A few steps; what the centre knows at step 3 is kept to compare.
    for step in 1..=3 {
        step_to(&client, step).await;
    }
    let at_3 = client.execute("return JSON.stringify(known)", vec![]).await.unwrap();
    // Started and paused: it runs on by itself.
    click(&client, "start").await;
    wait_for(&client, "return status.time >= 6", "the run going on").await;
    click(&client, "pause").await;
    wait_for(&client, "return document.getElementById('running').textContent === ''", "the pause").await;
    let paused_at = client.execute("return status.time", vec![]).await.unwrap().as_u64().unwrap();
    assert!(paused_at >= 6);
    screenshot(&client, "1-window").await;
    screenshot_of(&client, "timeline", "2-timeline").await;

    // The slider back to step 3: the world as the centre knew it then.
    let slider = client.find(Locator::Id("slider")).await.unwrap();
    assert_eq!(slider.attr("max").await.unwrap(), Some(paused_at.to_string()));
    client
        .execute(
            "const s = document.getElementById('slider'); s.value = 3; s.dispatchEvent(new Event('change'));",
            vec![],
        )
        .await
        .unwrap();
    wait_for(&client, "return document.getElementById('time').textContent === 'step 3'", "the rewind").await;
    let message = client.find(Locator::Id("message")).await.unwrap().text().await.unwrap();
    assert_eq!(message, "rewound to step 3: the world and what the centre knew are as they were then");
    assert_eq!(client.execute("return JSON.stringify(known)", vec![]).await.unwrap(), at_3);

    // A buried human the centre knows of, clicked on the map.
    let at = wait_for(
        &client,
        "const h = known.humans.find(h => h.buriedness > 0 && h.hp > 0); if (!h) return null;\n\
         const r = canvas.getBoundingClientRect(); return [h.id, r.left + sx(h.at[0]), r.top + sy(h.at[1])];",
        "a buried human",
    )
    .await;
    let id = at[0].as_u64().unwrap();
    let press = format!(
        "for (const t of ['mousedown', 'mouseup']) canvas.dispatchEvent(new MouseEvent(t, {{ clientX: {}, clientY: {}, bubbles: true }}));",
        at[1], at[2]
    );
    client.execute(&press, vec![]).await.unwrap();
    let shown = format!("const b = document.querySelector('#selected b'); return b && b.textContent === 'human_{id}'");
    wait_for(&client, &shown, "the selected human").await;
    assert_eq!(client.find(Locator::Id("goal-value")).await.unwrap().text().await.unwrap(), "none");
    // In the human's rule tree, the default rule answered.
    fired_rule(&client, "human.goal.1").await;
    screenshot_of(&client, "map-view", "3-map").await;

    // The correction: unbury, with the buriedness difference.
    client.find(Locator::Id("new-goal")).await.unwrap().select_by_value("unbury").await.unwrap();
    click(&client, "propose").await;
    wait_for(&client, "return document.querySelectorAll('.pick').length > 0", "the differences").await;
    pick(&client, "this buriedness == buried").await;
    screenshot_of(&client, "rdr-view", "4-rdr-panel-correction").await;
    let rule = add_rule(&client).await;
    assert!(rule.starts_with("if this buriedness == buried then unbury because "), "{rule}");
    // In the RDR panel: an exception of the human's default rule.
    let tree = format!(
        "const t = document.querySelector('#trees [data-rule=\"human.goal.2\"]'); return t && t.textContent === '2. ' + {rule:?}"
    );
    wait_for(&client, &tree, "the rule in the human's rule tree").await;
    let text = format!("return document.getElementById('rules').textContent.includes({rule:?})");
    wait_for(&client, &text, "the rule in the rules text").await;
    // In the knowledge base on disk: journaled as it was accepted, in the file once saved.
    let kb = wait_for(
        &client,
        "const t = document.getElementById('kb').textContent; return t.includes('(1 correction') && t",
        "the journal",
    )
    .await;
    assert_eq!(kb, format!("rules in {} (1 correction journaled since the last save)", rules.display()));
    let (_, journaled) = framescript_runtime::store::Store::open(&rules).unwrap();
    assert!(journaled.save_text().contains(&rule), "the journal holds the rule");
    click(&client, "save").await;
    wait_for(&client, "return document.getElementById('kb').textContent.includes('(0 corrections')", "the save").await;
    let saved = std::fs::read_to_string(&rules).unwrap();
    assert!(saved.contains(&rule), "the saved knowledge base holds the rule: {saved}");

    // The next step: the human's goal is unbury, and a rescue goal is formulated for it.
    step_to(&client, 4).await;
    wait_for(
        &client,
        "const g = document.getElementById('goal-value'); return g && g.textContent === 'unbury'",
        "unbury",
    )
    .await;
    let rescue = format!("return known.goals.some(g => g.kind === 'rescue' && g.target === 'human_{id}')");
    wait_for(&client, &rescue, "the rescue goal").await;
    // Read in the page in one go: the trees are drawn again as the step's events arrive, so an
    // element found a moment before may be gone.
    fired_rule(&client, "human.goal.2").await;

    // A goal explained: its history, and the rule beside its cornerstone.
    let first_rescue = client
        .execute(&format!("return known.goals.find(g => g.kind === 'rescue' && g.target === 'human_{id}').id"), vec![])
        .await
        .unwrap();
    client.find(Locator::Id("goal-kind")).await.unwrap().select_by_value("rescue").await.unwrap();
    // Found and clicked in the page in one go, once the filtered table shows it: the table is
    // drawn again when the filter changes and when a step's events arrive.
    let click = format!(
        "const c = document.querySelector('tr.goal[data-id=\"{first_rescue}\"] td:nth-child(3)'); if (c === null) return false; c.click(); return true"
    );
    wait_for(&client, &click, "the rescue goal's row").await;
    let title =
        wait_for(&client, "const t = document.getElementById('goal-title'); return t && t.textContent", "the goal")
            .await;
    assert!(title.as_str().unwrap().starts_with(&format!("goal {first_rescue}: rescue human_{id}, ")), "{title}");
    let why = client.find(Locator::Id("goal-why")).await.unwrap().text().await.unwrap();
    let expected = format!("human_{id}'s goal is now unbury, from rule 2, {rule}, cornerstone ");
    assert!(why.starts_with(&expected), "{why}");
    // A goal with expansions kept to fall back on shows them, a row each.
    let kept = "const done = arguments[arguments.length - 1]; \
        (async () => { for (const g of known.goals) { \
          const { goal } = await api('GET', '/api/goal/' + g.id); \
          if (goal.alternatives.length) { await showGoal(goal.id); \
            const table = document.getElementById('goal-alternatives'); \
            return [goal.alternatives.length, table ? table.rows.length - 1 : 0, table ? table.rows[1].cells[0].textContent : '']; } } \
          return null; })().then(done)";
    let kept = client.execute_async(kept, vec![]).await.unwrap();
    let rows = kept[0].as_u64().unwrap_or_else(|| panic!("no goal has an expansion kept: {kept}"));
    assert!(rows > 0 && kept[1] == kept[0] && kept[2].as_str().unwrap().starts_with("another "), "{kept}");

    // Two goals, and which comes first: a douse (or clear) goal before a rescue goal, kinds the
    // published order leaves unordered.
    let (rescue_goal, _) = tick_goal(&client, &["rescue"]).await;
    let (other_goal, other) = tick_goal(&client, &["douse", "clear"]).await;
    wait_for(&client, "return !document.getElementById('order-box').hidden", "the order box").await;
    let other_first =
        client.find(Locator::Css(&format!("#order-box button[data-first=\"{other_goal}\"]"))).await.unwrap();
    assert_eq!(other_first.attr("data-then").await.unwrap(), Some(rescue_goal.to_string()));
    assert_eq!(other_first.text().await.unwrap(), format!("{other} first"));
    other_first.click().await.unwrap();
    wait_for(&client, "return document.querySelectorAll('.pick').length > 0", "the order's differences").await;
    pick(&client, &format!("GoalA == {other}Goal")).await;
    pick(&client, "GoalB == rescueGoal").await;
    screenshot_of(&client, "goals-view", "5-goals").await;
    let order = add_rule(&client).await;
    let expected = format!("if GoalA == {other}Goal and GoalB == rescueGoal then true because ");
    assert!(order.starts_with(&expected), "{order}");
    let ordered = format!("return rules.before.some(([a, b]) => a === '{other}' && b === 'rescue')");
    wait_for(&client, &ordered, "the new order").await;
    let in_tree = format!(
        "return [...document.querySelectorAll('#trees [data-slot=\"goal_order.before\"] .rule')].some(r => r.textContent.endsWith({order:?}))"
    );
    wait_for(&client, &in_tree, "the order rule in its tree").await;
    screenshot_of(&client, "rdr-view", "6-rdr-panel-trees").await;
    screenshot_of(&client, "rules-view", "7-rules-text").await;
    screenshot(&client, "8-window").await;
    client.close().await.unwrap();
}
