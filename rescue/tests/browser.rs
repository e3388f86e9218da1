//! The trainer's interface in a real browser (headless Chromium through chromedriver): run a
//! few steps, pause, select a buried human on the map, correct its goal to `unbury` with the
//! buriedness difference, and see the rule in the rules panel, in the saved rules, and in the
//! human's goal at the next step. A screenshot of each stage goes to `target/screenshots/`.
//!
//! Needs `chromedriver` and `chromium` on the path (`.ci/run` installs Debian's); without them
//! the test says so and passes, unless `CI` is set.

use fantoccini::{Client, ClientBuilder, Locator};
use std::io::BufRead;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The rules without the human rule of LANGUAGE.md 9.2: a buried human's goal is `none`.
fn untrained_humans() -> String {
    rescue::command::paper::UNTRAINED
        .replace(
            "                except\n                if this buriedness == buried then unbury because case_brigade_1\n",
            "",
        )
        .replace("case(case_brigade_1, [human], [buriedness: buried, health: injured, type: agent]);\n", "")
}

struct Killed(Child);
impl Drop for Killed {
    fn drop(&mut self) {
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

async fn screenshot(client: &Client, name: &str) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/screenshots");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(format!("{name}.png")), client.screenshot().await.unwrap()).unwrap();
}

#[tokio::test]
async fn a_trainer_corrects_a_buried_human_in_the_browser() {
    let found = |exe: &str| Command::new(exe).arg("--version").output().is_ok_and(|o| o.status.success());
    if !found("chromedriver") || !(found("chromium") || found("chromium-browser")) {
        assert!(std::env::var_os("CI").is_none(), "CI must have chromium and chromedriver");
        eprintln!("skipped: chromium and chromedriver are not installed (apt-get install chromium chromium-driver)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let rules = dir.path().join("rules.fs");
    std::fs::write(&rules, untrained_humans()).unwrap();
    let mut server = Command::new(env!("CARGO_BIN_EXE_rescue"))
        .args(["train", "--preset", "kobe", "--kb", rules.to_str().unwrap(), "--port", "0"])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufReader::new(server.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let _server = Killed(server);
    let url = line.trim().strip_prefix("serving the trainer's interface on ").expect("the address").to_string();
    let port = free_port();
    let driver = Command::new("chromedriver").arg(format!("--port={port}")).stdout(Stdio::null()).spawn().unwrap();
    let _driver = Killed(driver);
    let caps = serde_json::json!({ "goog:chromeOptions": { "args": [
        "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1400,900"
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
    client.goto(&url).await.unwrap();
    wait_for(&client, "return typeof map !== 'undefined' && map !== null && map.areas.length > 0", "the map").await;

    // A few steps, then pause.
    for step in 1..=3 {
        client.find(Locator::Id("step")).await.unwrap().click().await.unwrap();
        let script = format!("return document.getElementById('time').textContent === 'step {step}'");
        wait_for(&client, &script, "the step").await;
    }
    client.find(Locator::Id("pause")).await.unwrap().click().await.unwrap();
    screenshot(&client, "1-map-and-goals").await;

    // A buried human the centre knows of, clicked on the map.
    let at = wait_for(
        &client,
        "const h = known.humans.find(h => h.buriedness > 0 && h.hp > 0); if (!h) return null;\n\
         const r = canvas.getBoundingClientRect(); return [h.id, r.left + sx(h.at[0]), r.top + sy(h.at[1])];",
        "a buried human",
    )
    .await;
    let id = at[0].as_u64().unwrap();
    let click = format!(
        "for (const t of ['mousedown', 'mouseup']) canvas.dispatchEvent(new MouseEvent(t, {{ clientX: {}, clientY: {}, bubbles: true }}));",
        at[1], at[2]
    );
    client.execute(&click, vec![]).await.unwrap();
    let shown = format!("const b = document.querySelector('#selected b'); return b && b.textContent === 'human_{id}'");
    wait_for(&client, &shown, "the selected human").await;
    let goal = client.find(Locator::Id("goal-value")).await.unwrap().text().await.unwrap();
    assert_eq!(goal, "none");
    screenshot(&client, "2-selected-human").await;

    // The correction: unbury, with the buriedness difference.
    client.find(Locator::Id("new-goal")).await.unwrap().select_by_value("unbury").await.unwrap();
    client.find(Locator::Id("propose")).await.unwrap().click().await.unwrap();
    wait_for(&client, "return document.querySelectorAll('.pick').length > 0", "the differences").await;
    let mut picked = false;
    for label in client.find_all(Locator::Css("#correction label")).await.unwrap() {
        if label.text().await.unwrap().trim() == "this buriedness == buried" {
            label.find(Locator::Css("input")).await.unwrap().click().await.unwrap();
            picked = true;
        }
    }
    assert!(picked, "the buriedness difference is offered");
    screenshot(&client, "3-differences").await;
    client.find(Locator::Id("add-rule")).await.unwrap().click().await.unwrap();
    wait_for(&client, "return document.getElementById('new-rule') !== null", "the new rule").await;
    let rule = client.find(Locator::Id("new-rule")).await.unwrap().text().await.unwrap();
    assert!(rule.starts_with("if this buriedness == buried then unbury because "), "{rule}");
    let panel = wait_for(
        &client,
        &format!("const t = document.getElementById('rules').textContent; return t.includes({rule:?}) ? t : null"),
        "the rule in the rules panel",
    )
    .await;
    assert!(panel.as_str().unwrap().contains(&rule));
    let saved = client.execute("return await (await fetch('/rules.fs')).text()", vec![]).await.unwrap();
    assert!(saved.as_str().unwrap().contains(&rule), "the saved rules hold it");
    screenshot(&client, "4-rules").await;

    // The next step: the human's goal is unbury, and a rescue goal is formulated for it.
    client.find(Locator::Id("step")).await.unwrap().click().await.unwrap();
    wait_for(&client, "return document.getElementById('time').textContent === 'step 4'", "step 4").await;
    wait_for(
        &client,
        "const g = document.getElementById('goal-value'); return g && g.textContent === 'unbury'",
        "unbury",
    )
    .await;
    let rescue = format!("return known.goals.some(g => g.kind === 'rescue' && g.target === 'human_{id}')");
    wait_for(&client, &rescue, "the rescue goal").await;
    screenshot(&client, "5-next-step").await;
    client.close().await.unwrap();
}
