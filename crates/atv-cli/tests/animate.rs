//! `atv plan --animate FILE`: the file, its failures, and the page in a real browser.
//!
//! The browser is Debian's Chromium, headless: `ATV_CHROMIUM` names it, else
//! `/usr/bin/chromium` or `chromium` on the PATH. `.ci/run` installs it when missing and
//! sets `ATV_REQUIRE_BROWSER=1`, under which a missing browser fails the test; elsewhere the
//! browser tests print why they are skipped and pass.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{assert_bad_input, atv, stderr, stdout};

/// A fresh folder for one test.
fn folder(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("atv-animate-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    dir
}

const PLAN: [&str; 5] = ["plan", "--wall-height-mm", "400", "--sample-s", "0.05"];

/// Plans with `--animate` into `dir`, checks the run, returns the page's path and text.
fn animate(dir: &Path) -> (PathBuf, String) {
    let path = dir.join("crossing.html");
    let mut args: Vec<&str> = PLAN.to_vec();
    let path_text = path.to_str().expect("a UTF-8 temporary path");
    args.extend(["--animate", path_text]);
    let output = atv(&args);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    // The plan still goes to stdout, the same as without --animate.
    assert_eq!(stdout(&output), stdout(&atv(&PLAN)));
    // Nothing but the page: no temporary left behind.
    let entries: Vec<_> = std::fs::read_dir(dir).expect("the folder").collect();
    assert_eq!(entries.len(), 1, "{entries:?}");
    let html = std::fs::read_to_string(&path).expect("the page was written");
    (path, html)
}

#[test]
fn a_plan_animated_is_one_self_contained_page_with_a_frame_per_sample() {
    let dir = folder("page");
    let (_, html) = animate(&dir);
    let json = stdout(&atv(&[PLAN.as_slice(), &["--format", "json"]].concat()));
    let plan: serde_json::Value = serde_json::from_str(&json).unwrap();
    let trajectory = plan["trajectory"].as_array().unwrap();
    assert_eq!(html.matches("<svg class=\"frame").count(), trajectory.len());
    // Every frame at its sample's time, the first one shown.
    for (index, sample) in trajectory.iter().enumerate().step_by(20) {
        let time = sample["t_s"].as_f64().unwrap();
        let class = if index == 0 { "frame current" } else { "frame" };
        assert!(
            html.contains(&format!(
                "<svg class=\"{class}\" id=\"frame-{index}\" data-time-s=\"{time:.6}\""
            )),
            "frame {index} at {time} s"
        );
    }
    // Histories beside it: both unit pitches (degrees, as the plan prints them), both
    // stroke changes, the clearance; the values are the plan's.
    for name in [
        "unit 1 pitch η1, deg",
        "unit 2 pitch η2, deg",
        "joint 1 front cylinder stroke change, mm",
        "joint 1 rear cylinder stroke change, mm",
        "governing point above the wall top, mm",
    ] {
        assert!(html.contains(name), "{name}");
    }
    let pitches = html
        .split("data-name=\"unit 1 pitch η1\" data-unit=\"deg\" data-values=\"")
        .nth(1)
        .unwrap();
    let pitches: Vec<f64> = pitches[..pitches.find('"').unwrap()]
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(pitches.len(), trajectory.len());
    for (shown, sample) in pitches.iter().zip(trajectory) {
        let eta1 = sample["eta1_deg"].as_f64().unwrap();
        assert!((shown - eta1).abs() <= 5e-4, "{shown} vs {eta1}");
    }
    // Nothing is loaded from anywhere.
    for needle in ["src=", "href=", "url(", "@import", "https:"] {
        assert!(!html.contains(needle), "{needle}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_animation_path_that_cannot_be_written_is_bad_input() {
    let dir = folder("bad-path");
    let missing = dir.join("no-such-folder").join("crossing.html");
    let missing = missing.to_str().unwrap();
    let args: Vec<&str> = [PLAN.as_slice(), &["--animate", missing]].concat();
    assert_bad_input(&args, &["--animate", "cannot write", "no-such-folder"]);
    // A folder is not a file either, and it is left as it was.
    let args: Vec<&str> = [PLAN.as_slice(), &["--animate", dir.to_str().unwrap()]].concat();
    assert_bad_input(&args, &["--animate", "cannot write"]);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The headless browser, or why there is none.
fn browser() -> Result<PathBuf, String> {
    if let Some(path) = std::env::var_os("ATV_CHROMIUM") {
        return Ok(PathBuf::from(path));
    }
    let default = PathBuf::from("/usr/bin/chromium");
    if default.is_file() {
        return Ok(default);
    }
    let on_path = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|dir| dir.join("chromium"))
            .find(|candidate| candidate.is_file())
    });
    on_path.ok_or_else(|| {
        "no Chromium (/usr/bin/chromium, `chromium` on the PATH or ATV_CHROMIUM); \
         `apt-get install -y chromium` installs it (.ci/run does)"
            .to_string()
    })
}

/// The browser to use, or `None` after printing why the test is skipped (a failure
/// instead under `ATV_REQUIRE_BROWSER`).
fn browser_or_skip(test: &str) -> Option<PathBuf> {
    match browser() {
        Ok(path) => Some(path),
        Err(why) if std::env::var_os("ATV_REQUIRE_BROWSER").is_some() => {
            panic!("{test}: ATV_REQUIRE_BROWSER is set, but {why}")
        }
        Err(why) => {
            println!("skipped {test}: {why}");
            eprintln!("skipped {test}: {why}");
            None
        }
    }
}

/// What the browser made of a page: the DOM after its script ran, and the console lines
/// it logged.
struct Opened {
    dom: String,
    console: Vec<String>,
}

/// Opens `page` (with `fragment`) in headless Chromium, lets its timers run for a few
/// seconds of virtual time, and returns the DOM it dumps and its console lines.
fn open(browser: &Path, page: &Path, fragment: &str, profile: &Path) -> Opened {
    let url = format!("file://{}{fragment}", page.display());
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(["--dump-dom", &url])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", browser.display()));
    // Read both pipes on threads so a chatty browser cannot block; give up after 3 min.
    let mut out = child.stdout.take().expect("stdout piped");
    let mut err = child.stderr.take().expect("stderr piped");
    let reader = |pipe: &mut dyn std::io::Read| {
        let mut text = String::new();
        let _ = pipe.read_to_string(&mut text);
        text
    };
    let (dom, log) = std::thread::scope(|scope| {
        let dom = scope.spawn(|| reader(&mut out));
        let log = scope.spawn(|| reader(&mut err));
        let started = Instant::now();
        loop {
            if child.try_wait().expect("the browser's status").is_some() {
                break;
            }
            if started.elapsed() > Duration::from_secs(180) {
                let _ = child.kill();
                let _ = child.wait();
                panic!(
                    "{} did not finish with {url} in 3 minutes",
                    browser.display()
                );
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        (
            dom.join().expect("stdout read"),
            log.join().expect("stderr read"),
        )
    });
    let status = child.wait().expect("the browser's status");
    assert!(status.success(), "{}: {status}\n{log}", browser.display());
    Opened {
        dom,
        console: log
            .lines()
            .filter(|line| line.contains("CONSOLE"))
            .map(str::to_string)
            .collect(),
    }
}

/// The value of attribute `name` on the dumped `<html>` element.
fn root_attribute(dom: &str, name: &str) -> Option<String> {
    let root = &dom[dom.find("<html")?..];
    let root = &root[..root.find('>')?];
    let start = root.find(&format!(" {name}=\""))? + name.len() + 3;
    let end = root[start..].find('"')? + start;
    Some(root[start..end].to_string())
}

#[test]
fn the_animation_opens_and_plays_in_a_headless_browser_without_errors() {
    let Some(browser) = browser_or_skip("the_animation_opens_and_plays_in_a_headless_browser")
    else {
        return;
    };
    let dir = folder("browser");
    let (page, html) = animate(&dir);
    let frames = html.matches("<svg class=\"frame").count();
    let profile = dir.join("profile");
    std::fs::create_dir_all(&profile).unwrap();
    let opened = open(&browser, &page, "#selftest", &profile);
    // The script ran to its end without throwing ...
    assert_eq!(
        root_attribute(&opened.dom, "data-ready").as_deref(),
        Some("true"),
        "the page's script did not finish: {}",
        &opened.dom[..opened.dom.len().min(600)]
    );
    assert_eq!(root_attribute(&opened.dom, "data-error"), None);
    assert_eq!(
        root_attribute(&opened.dom, "data-frames"),
        Some(frames.to_string())
    );
    // ... showed every frame, played for a second of (virtual) time and paused ...
    assert_eq!(
        root_attribute(&opened.dom, "data-selftest").as_deref(),
        Some("passed"),
        "played {:?} s",
        root_attribute(&opened.dom, "data-played-s")
    );
    let played: f64 = root_attribute(&opened.dom, "data-played-s")
        .unwrap()
        .parse()
        .unwrap();
    assert!((0.5..1.5).contains(&played), "{played}");
    // ... and logged nothing to the console.
    assert!(opened.console.is_empty(), "{:#?}", opened.console);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_browser_check_sees_a_script_that_throws() {
    // The check above is not vacuous: a page whose script throws is caught by it.
    let Some(browser) = browser_or_skip("the_browser_check_sees_a_script_that_throws") else {
        return;
    };
    let dir = folder("throws");
    let page = dir.join("throws.html");
    std::fs::write(
        &page,
        "<!DOCTYPE html><html><body><script>\
         window.addEventListener('error', function (e) { document.documentElement.setAttribute('data-error', String(e.message)); });\
         </script><script>null.x = 1; document.documentElement.setAttribute('data-ready', 'true');</script></body></html>",
    )
    .unwrap();
    let profile = dir.join("profile");
    std::fs::create_dir_all(&profile).unwrap();
    let opened = open(&browser, &page, "", &profile);
    assert_eq!(root_attribute(&opened.dom, "data-ready"), None);
    assert!(root_attribute(&opened.dom, "data-error").is_some());
    assert!(
        opened.console.iter().any(|line| line.contains("Uncaught")),
        "{:#?}",
        opened.console
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_crossing_animated_opens_and_plays_in_a_headless_browser() {
    // `atv cross --animate`: the stairs up to where the model's equilibrium ends, one frame
    // per sample on the terrain.
    let dir = folder("cross");
    let page = dir.join("cross.html");
    let stairs = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/terrain/stairs.json"
    );
    let page_text = page.to_str().expect("a UTF-8 temporary path");
    let args = ["cross", "--terrain", stairs, "--animate", page_text];
    let output = atv(&args);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert_eq!(
        stdout(&output),
        stdout(&atv(&["cross", "--terrain", stairs]))
    );
    let html = std::fs::read_to_string(&page).expect("the page was written");
    let samples = stdout(&atv(&["cross", "--terrain", stairs, "--format", "csv"]))
        .lines()
        .count()
        - 1;
    assert_eq!(html.matches("<svg class=\"frame").count(), samples);
    let Some(browser) =
        browser_or_skip("a_crossing_animated_opens_and_plays_in_a_headless_browser")
    else {
        return;
    };
    let profile = dir.join("profile");
    std::fs::create_dir_all(&profile).unwrap();
    let opened = open(&browser, &page, "#selftest", &profile);
    assert_eq!(
        root_attribute(&opened.dom, "data-ready").as_deref(),
        Some("true")
    );
    assert_eq!(root_attribute(&opened.dom, "data-error"), None);
    assert_eq!(
        root_attribute(&opened.dom, "data-frames"),
        Some(samples.to_string())
    );
    assert!(opened.console.is_empty(), "{:#?}", opened.console);
    std::fs::remove_dir_all(&dir).unwrap();
}
