//! `report.html` in a real browser: headless Chromium opens the page of the
//! tiny report offline, every figure decodes, and its screenshot is not a
//! blank page. Skipped with a message where Chromium is not installed,
//! except where `NONCOAX_REQUIRE_CHROMIUM` is set, as CI sets it: there a
//! missing browser fails the test.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::report::fixture;

/// Chromium's command: `$NONCOAX_CHROMIUM`, else `chromium` or
/// `chromium-browser` where one runs.
fn chromium() -> Option<PathBuf> {
    let candidates: Vec<PathBuf> = match std::env::var_os("NONCOAX_CHROMIUM") {
        Some(p) => vec![p.into()],
        None => vec!["chromium".into(), "chromium-browser".into()],
    };
    candidates.into_iter().find(|c| {
        Command::new(c)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

fn headless(browser: &Path, args: &[&str], page: &Path) -> std::process::Output {
    let profile = tempfile::tempdir().unwrap();
    Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--allow-file-access-from-files",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(args)
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("running chromium")
}

#[test]
fn the_html_report_opens_in_a_browser_with_every_figure() {
    let f = fixture();
    let page = f.run.report_html().canonicalize().unwrap();
    let html = std::fs::read_to_string(&page).unwrap();
    let md = std::fs::read_to_string(f.run.report_md()).unwrap();
    let figures = md.matches("![").count();
    assert!(figures > 5, "{figures} figures in report.md");
    assert_eq!(html.matches("<img src=\"data:image/").count(), figures);
    assert!(
        !html.contains("src=\"figures/"),
        "a figure left outside the page"
    );
    let Some(browser) = chromium() else {
        assert!(
            std::env::var_os("NONCOAX_REQUIRE_CHROMIUM").is_none(),
            "NONCOAX_REQUIRE_CHROMIUM is set and no chromium runs"
        );
        eprintln!("skipped: no chromium (install Debian's chromium, or set NONCOAX_CHROMIUM)");
        return;
    };
    // The page once loaded: its script has counted the figures that did
    // not decode.
    let dom = headless(&browser, &["--dump-dom"], &page);
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(
        dom.contains(&format!("data-images=\"{figures}\"")),
        "the page did not load its {figures} figures: {}",
        &dom[..dom.len().min(400)]
    );
    assert!(
        dom.contains("data-broken-images=\"0\""),
        "a figure did not decode"
    );
    // Its screenshot is a page, not a blank.
    let shot = tempfile::tempdir().unwrap();
    let png = shot.path().join("page.png");
    let out = headless(
        &browser,
        &[
            &format!("--screenshot={}", png.display()),
            "--window-size=1200,2400",
        ],
        &page,
    );
    assert!(
        png.exists(),
        "no screenshot: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let px = info.color_type.samples();
    let pixels = &buf[..info.buffer_size()];
    let dark = pixels
        .chunks(px)
        .filter(|p| p[..3].iter().map(|&c| c as u32).sum::<u32>() < 3 * 200)
        .count();
    let share = dark as f64 / (pixels.len() / px) as f64;
    assert!(
        share > 0.01,
        "the screenshot is blank: {:.4} of its pixels are dark",
        share
    );
}
