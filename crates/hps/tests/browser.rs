//! The committed report (`reports/saglam2016`, which `tests/report.rs` keeps
//! equal to what the code generates) opened in a real browser: headless
//! Chromium loads `index.html` from the file system, with no server, inside
//! a checking page that reports every figure's natural size and the order
//! of the sections; the report itself must log nothing to the console.
//! A screenshot is kept under the target folder as a test artifact.
//!
//! Chromium is Debian's `chromium` (`.ci/test` installs it when missing);
//! `HPS_CHROMIUM` names another binary. Without one the test fails;
//! `HPS_SKIP_BROWSER=1` skips it (and says so) on a machine that cannot run it.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn chromium() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("HPS_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.is_file())
}

/// The flags this machine's closed network needs (no background
/// connections), for a headless run as root.
fn browser(user_data: &Path) -> Option<Command> {
    if std::env::var("HPS_SKIP_BROWSER").as_deref() == Ok("1") {
        return None;
    }
    let bin = match chromium() {
        Some(b) => b,
        None => panic!(
            "no Chromium found (install Debian's `chromium`, set HPS_CHROMIUM, or set HPS_SKIP_BROWSER=1)"
        ),
    };
    let mut c = Command::new(bin);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
    ])
    .arg(format!("--user-data-dir={}", user_data.display()));
    Some(c)
}

/// The checking page: loads the report in an iframe (same folder, file
/// access allowed) and, once every image has loaded or failed, writes what
/// it found as JSON between markers.
const CHECK_PAGE: &str = r#"<!doctype html><html><body>
<iframe id="r" src="index.html" style="width:1280px;height:900px"></iframe>
<pre id="result">pending</pre>
<script>
const f = document.getElementById('r');
f.addEventListener('load', () => {
  const d = f.contentDocument;
  const imgs = Array.from(d.images);
  const settle = i => i.complete ? Promise.resolve()
    : new Promise(r => { i.addEventListener('load', r); i.addEventListener('error', r); });
  Promise.all(imgs.map(settle)).then(() => {
    const out = {
      images: imgs.map(i => ({ src: i.getAttribute('src'), width: i.naturalWidth, height: i.naturalHeight })),
      headings: Array.from(d.querySelectorAll('h1, h2')).map(h => (h.closest('section') && h.closest('section').id) || h.id || h.textContent),
    };
    document.getElementById('result').textContent = '@@RESULT' + JSON.stringify(out) + 'RESULT@@';
  });
});
</script></body></html>"#;

#[derive(Debug)]
struct Seen {
    /// `(src, natural width, natural height)` of every `<img>`.
    images: Vec<(String, u64, u64)>,
    /// The ids (or texts) of the page's h1/h2 headings, in order.
    headings: Vec<String>,
    /// Console messages the report logged (it has no script: none expected).
    console: Vec<String>,
}

/// Opens `report/index.html` in Chromium through the checking page (written
/// into a copy of the folder) and returns what the browser saw; `None` if
/// the machine has no browser and says so.
fn open_in_browser(report: &Path, scratch: &Path) -> Option<Seen> {
    let copy = scratch.join("report");
    copy_dir(report, &copy);
    std::fs::write(copy.join(".hps-check.html"), CHECK_PAGE).unwrap();
    let mut c = browser(&scratch.join("profile"))?;
    let o = c
        .args([
            "--allow-file-access-from-files",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=20000",
            "--dump-dom",
        ])
        .arg(format!("file://{}", copy.join(".hps-check.html").display()))
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "chromium failed: {err}");
    let json = dom
        .split("@@RESULT")
        .nth(1)
        .and_then(|r| r.split("RESULT@@").next())
        .unwrap_or_else(|| panic!("the checking page did not finish: {dom}"));
    // The DOM dump escapes `&`, `<` and `>` inside the <pre>.
    let json = json
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let images = v["images"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| {
            (
                i["src"].as_str().unwrap_or("").to_string(),
                i["width"].as_u64().unwrap_or(0),
                i["height"].as_u64().unwrap_or(0),
            )
        })
        .collect();
    let headings = v["headings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| h.as_str().unwrap_or("").to_string())
        .collect();
    let console = err
        .lines()
        .filter(|l| l.contains(":CONSOLE") && l.contains("index.html"))
        .map(str::to_string)
        .collect();
    Some(Seen {
        images,
        headings,
        console,
    })
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hps-browser-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The figures (each once, sorted) that the browser could not load.
fn figures_that_did_not_load(seen: &Seen) -> Vec<String> {
    let mut v: Vec<String> = seen
        .images
        .iter()
        .filter(|(_, w, h)| *w == 0 || *h == 0)
        .map(|(s, _, _)| s.clone())
        .collect();
    v.sort();
    v.dedup();
    v
}

/// Opens the committed report `report` in the browser and checks what
/// every report must show there: each figure the HTML references (by
/// hps_report's own parser) is an image with a non-zero natural size,
/// the page logs nothing to the console, and the answer comes before the
/// detailed sections. `None` when the browser test is skipped.
fn check_committed_report(report: &Path, d: &Path) -> Option<Seen> {
    let Some(seen) = open_in_browser(report, d) else {
        eprintln!("HPS_SKIP_BROWSER=1: the browser test did not run");
        return None;
    };
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    let referenced: Vec<String> = hps_report::referenced_files(&html)
        .into_iter()
        .filter(|r| r.ends_with(".svg") || r.ends_with(".png"))
        .collect();
    assert!(!referenced.is_empty());
    let loaded: Vec<&String> = seen.images.iter().map(|(s, _, _)| s).collect();
    for r in &referenced {
        assert!(loaded.contains(&r), "{r} is referenced but not an <img>");
    }
    assert_eq!(figures_that_did_not_load(&seen), Vec::<String>::new());
    assert!(seen.console.is_empty(), "console: {:?}", seen.console);
    let pos = |id: &str| seen.headings.iter().position(|h| h == id);
    let summary = pos("summary").expect("a summary section");
    let first_detail = pos("model").expect("the model section");
    assert!(
        summary < first_detail,
        "summary at {summary}, model at {first_detail}: {:?}",
        seen.headings
    );
    Some(seen)
}

#[test]
fn the_committed_report_loads_in_a_real_browser() {
    let d = scratch("ok");
    let Some(seen) = check_committed_report(&root().join("reports/saglam2016"), &d) else {
        return;
    };
    assert!(seen.images.len() >= 10, "{:?}", seen.images);
    // A screenshot of the top of the page, kept as a test artifact.
    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-screenshot.png");
    std::fs::remove_file(&shot).ok();
    let st = browser(&d.join("profile-shot"))
        .unwrap()
        .arg(format!("--screenshot={}", shot.display()))
        .arg("--window-size=1280,2000")
        .arg(format!("file://{}", d.join("report/index.html").display()))
        .output()
        .unwrap();
    assert!(st.status.success());
    let png = std::fs::read(&shot).expect("a screenshot");
    assert_eq!(&png[1..4], b"PNG");
    assert!(png.len() > 20_000, "a blank page? {} bytes", png.len());
}

/// The committed full-vehicle report (`reports/saglam2016-full`) too: its
/// figure loads, nothing is logged to the console, the answer comes first.
#[test]
fn the_committed_full_vehicle_report_loads_in_a_real_browser() {
    check_committed_report(&root().join("reports/saglam2016-full"), &scratch("full"));
}

/// The check can fail: with one figure deleted and one renamed in a copy,
/// the browser reports exactly those two as not loaded.
#[test]
fn the_browser_check_finds_a_missing_and_a_renamed_figure() {
    let d = scratch("broken");
    let broken = d.join("src");
    copy_dir(&root().join("reports/saglam2016"), &broken);
    std::fs::remove_file(broken.join("frf/fig3.svg")).unwrap();
    std::fs::rename(
        broken.join("optimise/pareto.svg"),
        broken.join("optimise/pareto-old.svg"),
    )
    .unwrap();
    let Some(seen) = open_in_browser(&broken, &d) else {
        eprintln!("HPS_SKIP_BROWSER=1: the browser test did not run");
        return;
    };
    assert_eq!(
        figures_that_did_not_load(&seen),
        ["frf/fig3.svg", "optimise/pareto.svg"]
    );
}
