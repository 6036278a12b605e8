//! `mrimp run --report` and `mrimp report` checked in a real browser: headless Chromium loads the
//! page and every figure must decode (the page's inline script counts them into attributes of
//! `<body>`, which `--dump-dom` prints).
//!
//! Chromium: `/usr/bin/chromium` (Debian package `chromium`, installed by `.ci/run` when missing)
//! or `$MRIMP_CHROMIUM`. Without it the test says so and passes, unless `MRIMP_REQUIRE_BROWSER`
//! is set, in which case it fails with that message.

use std::path::PathBuf;
use std::process::Command;

#[path = "support/cli.rs"]
mod cli;
use cli::{mrimp, root};

fn temp_dir(tag: &str) -> PathBuf {
    cli::empty_dir("report", tag)
}

fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("MRIMP_CHROMIUM")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/bin/chromium"));
    if path.is_file() {
        return Some(path);
    }
    let message = format!(
        "headless Chromium not found at {} (install the Debian package `chromium`, or set \
         MRIMP_CHROMIUM)",
        path.display()
    );
    if std::env::var_os("MRIMP_REQUIRE_BROWSER").is_some() {
        panic!("{message}; MRIMP_REQUIRE_BROWSER is set");
    }
    eprintln!("skipped: {message}");
    None
}

/// The value of `name="…"` on the first element that has it.
fn attribute(dom: &str, name: &str) -> Option<usize> {
    let key = format!("{name}=\"");
    let start = dom.find(&key)? + key.len();
    dom[start..].split('"').next()?.parse().ok()
}

#[test]
fn the_report_renders_in_chromium_with_every_figure() {
    let dir = temp_dir("run");
    let mut text = std::fs::read_to_string(root().join("scenarios/wall.yaml")).unwrap_or_default();
    text = text.replace("duration: 10.0", "duration: 1.2");
    let scenario = dir.join("scenario.yaml");
    let _ = std::fs::write(&scenario, text);
    let out = dir.join("out");
    let o = mrimp(&[
        "run",
        "robots/two_link.urdf",
        &scenario.to_string_lossy(),
        "--out",
        &out.to_string_lossy(),
        "--quiet",
        "--report",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = out.join("report.html");
    let html = std::fs::read_to_string(&page).unwrap_or_default();
    let pngs = std::fs::read_dir(out.join("figures"))
        .map(|rd| {
            rd.filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "png"))
            })
            .count()
        })
        .unwrap_or(0);
    assert!(pngs >= 5, "only {pngs} figures written");
    assert_eq!(html.matches("<img ").count(), pngs);
    assert!(
        html.contains("peak_contact_force_n"),
        "summary table missing"
    );
    assert!(html.contains("cosine_blend"), "scenario text missing");
    // `mrimp report` on the same directory writes the same page
    let o = mrimp(&["report", &out.to_string_lossy()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&page).unwrap_or_default(), html);
    // not an output directory: a clear error
    let o = mrimp(&["report", &dir.join("nothing").to_string_lossy()]);
    assert_eq!(o.status.code(), Some(2));

    let Some(browser) = chromium() else { return };
    let profile = dir.join("chromium-profile");
    let o = Command::new(&browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(format!("file://{}", page.display()))
        .output();
    let o = match o {
        Ok(o) => o,
        Err(e) => panic!("cannot start {}: {e}", browser.display()),
    };
    let dom = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        attribute(&dom, "data-figures"),
        Some(pngs),
        "figures in the DOM"
    );
    assert_eq!(
        attribute(&dom, "data-figures-ok"),
        Some(pngs),
        "figures that decoded in Chromium"
    );
}
