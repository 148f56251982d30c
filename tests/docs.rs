//! The documentation stands alone: it cites no document outside the
//! repository, every page it names exists, and the commands it shows are
//! commands of the binary with options it accepts.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every text file of the repository's own sources and docs.
fn files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("rs" | "md" | "toml")
            ) {
                out.push(p);
            }
        }
    }
    let mut out = vec![root().join("README.md")];
    for d in ["docs", "src", "crates", "data", "tests", "benches"] {
        walk(&root().join(d), &mut out);
    }
    out
}

#[test]
fn no_document_outside_the_repository_is_cited() {
    // Spelled in two parts so that this file does not match itself.
    // The name of the outside document, spelt so that this file does not
    // itself cite it.
    let name: String = ['S', 'P', 'E', 'C'].iter().collect();
    let citation = format!("{name} §");
    let file = format!("{name}.md");
    for f in files() {
        let text = std::fs::read_to_string(&f).unwrap();
        for (i, line) in text.lines().enumerate() {
            assert!(
                !line.contains(&citation) && !line.contains(&file),
                "{}:{}: {line}",
                f.display(),
                i + 1
            );
        }
    }
}

#[test]
fn every_page_named_exists() {
    let mut named = 0;
    for f in files() {
        let text = std::fs::read_to_string(&f).unwrap();
        for (i, _) in text.match_indices("docs/") {
            let rest = &text[i..];
            let end = rest
                .find(|c: char| !(c.is_ascii_alphanumeric() || "/._-".contains(c)))
                .unwrap_or(rest.len());
            let path = rest[..end].trim_end_matches('.');
            if path.ends_with(".md") {
                named += 1;
                assert!(root().join(path).exists(), "{} names {path}", f.display());
            }
        }
    }
    assert!(named > 20, "{named}");
}

/// The subcommands of the binary, from its help.
fn subcommands() -> Vec<String> {
    let out = Command::new(env!("CARGO_BIN_EXE_noncoax"))
        .arg("--help")
        .output()
        .unwrap();
    let help = String::from_utf8(out.stdout).unwrap();
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_owned))
        .collect()
}

#[test]
fn the_commands_shown_are_the_binarys() {
    let commands = subcommands();
    assert!(commands.contains(&"study".to_owned()), "{commands:?}");
    let mut checked = 0;
    for f in files()
        .into_iter()
        .filter(|f| f.extension().is_some_and(|e| e == "md"))
    {
        let text = std::fs::read_to_string(&f).unwrap();
        let mut block = false;
        for (i, line) in text.lines().enumerate() {
            if line.trim_start().starts_with("```") {
                block = !block;
            }
            for (at, _) in line.match_indices("noncoax ") {
                // A command line: `noncoax [--threads N] SUBCOMMAND …`
                let words: Vec<&str> = line[at + 8..]
                    .split(|c: char| c.is_whitespace() || c == '`')
                    .filter(|w| !w.is_empty())
                    .collect();
                let mut w = words.iter().copied();
                let mut first = w.next();
                if first == Some("--threads") {
                    w.next();
                    first = w.next();
                }
                let Some(cmd) = first else { continue };
                let after_tick = at > 0 && line[..at].ends_with('`');
                let in_block = block && line.trim_start().starts_with("noncoax ");
                if !(after_tick || in_block) || !cmd.chars().all(|c| c.is_ascii_lowercase()) {
                    continue;
                }
                assert!(
                    commands.iter().any(|c| c == cmd),
                    "{}:{}: `noncoax {cmd}` is not a command",
                    f.display(),
                    i + 1
                );
                checked += 1;
            }
            assert!(
                !line.contains("--engine-threads"),
                "{}:{}: the thread option is --threads",
                f.display(),
                i + 1
            );
        }
    }
    assert!(checked > 20, "{checked}");
}

/// The block of `page` between the run folder's markers, and the page with
/// `new` in its place.
fn run_folder_block(page: &str, new: &str) -> (String, String) {
    const BEGIN: &str =
        "<!-- begin run folder: generated from run_folder::FILES, checked by tests/docs.rs -->\n";
    const END: &str = "<!-- end run folder -->\n";
    let i = page.find(BEGIN).expect("the begin marker") + BEGIN.len();
    let j = page[i..].find(END).expect("the end marker") + i;
    let replaced = format!("{}{new}{}", &page[..i], &page[j..]);
    (page[i..j].to_owned(), replaced)
}

/// The file lists of `README.md` and `docs/report.md` are generated from the
/// run folder's table; `NONCOAX_BLESS=1 cargo test --release --test noncoax docs::`
/// rewrites them after a change of the table.
#[test]
fn the_run_folder_lists_are_the_table() {
    let pages = [
        (
            "README.md",
            format!("```text\n{}```\n", run_folder::listing()),
        ),
        ("docs/report.md", run_folder::markdown()),
    ];
    for (page, generated) in pages {
        let path = root().join(page);
        let text = std::fs::read_to_string(&path).unwrap();
        let (block, replaced) = run_folder_block(&text, &generated);
        if std::env::var_os("NONCOAX_BLESS").is_some() {
            std::fs::write(&path, replaced).unwrap();
            continue;
        }
        assert!(
            block == generated,
            "{page}: the run folder's file list is out of date; regenerate it with `NONCOAX_BLESS=1 cargo test --release --test noncoax docs::`"
        );
        // Every file of the table is named on the page.
        for f in run_folder::FILES {
            assert!(
                block.contains(&format!("RUN/{}", f.path)),
                "{page}: {}",
                f.path
            );
        }
    }
}

/// The committed files, relative to the root (`git ls-files`); outside a
/// git checkout, the text files of [`files`] and every `.md` beside them.
fn committed() -> Vec<String> {
    let out = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(root())
        .output();
    if let Ok(out) = out
        && out.status.success()
    {
        return String::from_utf8(out.stdout)
            .unwrap()
            .split('\0')
            .filter(|f| !f.is_empty())
            .map(str::to_owned)
            .collect();
    }
    files()
        .iter()
        .map(|f| {
            f.strip_prefix(root())
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .collect()
}

/// Links that the committed reports under `data/results/` make to files a
/// run folder has but the repository does not keep. Each entry is a
/// folder, the targets (relative to the report) accepted there although
/// they are not committed, and why; every entry must still be needed.
const NOT_COMMITTED: &[(&[&str], &[&str], &str)] = &[
    // Reports embed each figure as PNG; where only the SVG is committed
    // (the paper study, the default ensemble) the committed report embeds
    // the SVG instead. The paper study's VTK packings (tens of megabytes)
    // are named in words, not linked.
];

/// `name` matches `pattern`, where a `*` stands for one path component's
/// worth of characters (no `/`).
fn matches(pattern: &str, name: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == name,
        Some((head, tail)) => {
            name.len() >= head.len() + tail.len()
                && name.starts_with(head)
                && name.ends_with(tail)
                && !name[head.len()..name.len() - tail.len()].contains('/')
        }
    }
}

/// The relative link targets of a Markdown page, with their lines:
/// `[text](target)` and `![alt](target)` outside code blocks and code
/// spans; URLs and in-page anchors left out, a target's own anchor cut.
fn relative_links(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut block = false;
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            block = !block;
            continue;
        }
        if block {
            continue;
        }
        // Drop code spans: every other piece between backticks.
        let prose: String = line.split('`').step_by(2).collect::<Vec<_>>().join(" ");
        for (at, _) in prose.match_indices("](") {
            if !prose[..at].contains('[') {
                continue;
            }
            let rest = &prose[at + 2..];
            let end = rest
                .find(|c: char| c == ')' || c.is_whitespace())
                .unwrap_or(rest.len());
            let target = &rest[..end];
            if target.is_empty() || target.starts_with('#') || target.contains("://") {
                continue;
            }
            if target.starts_with("mailto:") {
                continue;
            }
            let target = target.split('#').next().unwrap();
            out.push((i + 1, target.to_owned()));
        }
    }
    out
}

/// `a/b/../c` → `a/c`; `./` dropped.
fn normalise(path: &str) -> String {
    let mut parts: Vec<&str> = Vec::new();
    for p in path.split('/') {
        match p {
            "" | "." => {}
            ".." => {
                parts.pop();
            }
            p => parts.push(p),
        }
    }
    parts.join("/")
}

#[test]
fn every_relative_link_of_a_committed_page_is_committed() {
    let committed = committed();
    let is_committed = |path: &str| {
        committed
            .iter()
            .any(|f| f == path || f.starts_with(&format!("{path}/")))
    };
    let mut used = vec![false; NOT_COMMITTED.len()];
    let mut checked = 0;
    let mut broken = Vec::new();
    for page in committed.iter().filter(|f| f.ends_with(".md")) {
        let Ok(text) = std::fs::read_to_string(root().join(page)) else {
            continue;
        };
        let dir = page.rsplit_once('/').map_or("", |(d, _)| d);
        for (line, target) in relative_links(&text) {
            checked += 1;
            let path = normalise(&format!("{dir}/{target}"));
            if is_committed(&path) {
                continue;
            }
            let excused = NOT_COMMITTED
                .iter()
                .enumerate()
                .find(|(_, (folders, patterns, _))| {
                    folders
                        .iter()
                        .any(|d| page.starts_with(d) && path.starts_with(d))
                        && patterns.iter().any(|p| matches(p, &target))
                });
            match excused {
                Some((k, _)) => used[k] = true,
                None => broken.push(format!("{page}:{line}: {target}")),
            }
        }
    }
    assert!(
        broken.is_empty(),
        "links to files not committed:\n{}",
        broken.join("\n")
    );
    for (k, (folders, patterns, why)) in NOT_COMMITTED.iter().enumerate() {
        assert!(
            used[k],
            "the exception for {folders:?} {patterns:?} ({why}) is no longer needed"
        );
    }
    assert!(checked > 80, "{checked}");
}

#[test]
fn no_committed_file_holds_a_machine_path() {
    // Spelled in parts so that this file does not match itself.
    let paths: Vec<String> = ["work", "tmp", "home"]
        .iter()
        .map(|d| format!("/{d}/"))
        .collect();
    let mut found = Vec::new();
    for f in committed() {
        let Ok(text) = std::fs::read_to_string(root().join(&f)) else {
            continue;
        };
        for (i, line) in text.lines().enumerate() {
            if paths.iter().any(|p| line.contains(p.as_str())) {
                found.push(format!("{f}:{}: {line}", i + 1));
            }
        }
    }
    assert!(found.is_empty(), "machine paths:\n{}", found.join("\n"));
}

/// The messages `docs/troubleshooting.md` quotes are the program's own:
/// every literal stretch of each quoted message (the text between its
/// example values and quoted keys) is in the source of the workspace.
#[test]
fn the_troubleshooting_messages_are_the_programs() {
    let page = std::fs::read_to_string(root().join("docs/troubleshooting.md")).unwrap();
    let mut source = String::new();
    for f in files() {
        let rs = f.extension().is_some_and(|e| e == "rs");
        if rs && !f.starts_with(root().join("tests")) {
            source.push_str(&std::fs::read_to_string(&f).unwrap());
        }
    }
    let mut checked = 0;
    let mut block = false;
    for (i, line) in page.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            block = !block;
            continue;
        }
        if !block {
            continue;
        }
        // Split at example values: words with digits, paths, quoted keys.
        let mut piece = String::new();
        let mut pieces = Vec::new();
        for word in line.split(' ') {
            let example = word.chars().any(|c| c.is_ascii_digit())
                || word.contains('/')
                || word.contains('`')
                || word.contains('…');
            if example {
                pieces.push(std::mem::take(&mut piece));
            } else {
                piece.push_str(word);
                piece.push(' ');
            }
        }
        pieces.push(piece);
        // A stretch is the source's whole, or with one word (an example
        // value written out, as `velocity` for `{quantity}`) taken out.
        let found = |p: &str| {
            let words: Vec<&str> = p.split(' ').collect();
            let part = |w: &[&str]| {
                let t = w.join(" ");
                t.len() < 4 || source.contains(&t)
            };
            source.contains(p)
                || (0..words.len()).any(|k| part(&words[..k]) && part(&words[k + 1..]))
        };
        let stretches = pieces
            .iter()
            .flat_map(|p| p.split([',', ';', '(', ')']))
            .map(str::trim)
            .filter(|p| p.len() >= 12);
        for p in stretches {
            assert!(
                found(p),
                "docs/troubleshooting.md:{}: \"{p}\" is not in any message of the source",
                i + 1
            );
            checked += 1;
        }
    }
    assert!(checked >= 10, "{checked}");
}

/// `docs/testing.md` names every test file of the workspace in its table
/// of test files.
#[test]
fn the_testing_page_names_every_test_file() {
    let page = std::fs::read_to_string(root().join("docs/testing.md")).unwrap();
    let table = page
        .split("## Every test file")
        .nth(1)
        .expect("a section of test files")
        .split("\n## ")
        .next()
        .unwrap();
    let mut dirs = vec![root().join("tests")];
    for e in std::fs::read_dir(root().join("crates")).unwrap() {
        dirs.push(e.unwrap().path().join("tests"));
    }
    let mut named = 0;
    for dir in dirs.iter().filter(|d| d.is_dir()) {
        for e in std::fs::read_dir(dir).unwrap() {
            let path = e.unwrap().path();
            if path.extension().is_none_or(|x| x != "rs") || path.ends_with("main.rs") {
                continue;
            }
            let rel = path
                .strip_prefix(root())
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            assert!(
                table.contains(&format!("| `{rel}` |")),
                "docs/testing.md does not name {rel} in its table of test files"
            );
            named += 1;
        }
    }
    assert!(named > 40, "{named} test files");
}

/// `x` as the page writes it stands for `value`: they agree to the digits
/// the page shows.
fn shows(text: &str, value: f64) -> bool {
    let decimals = text.split('.').nth(1).map_or(0, str::len) as i32;
    let x: f64 = text.parse().unwrap();
    (x - value).abs() <= 0.5 * 10f64.powi(-decimals) * (1.0 + 1e-9)
}

/// The README's results table and its in-plane-ring ratios are the numbers
/// of the committed `data/results/paper/comparison.json`, to the digits
/// shown: a figure quoted on the front page cannot drift from its file.
#[test]
fn the_readme_s_results_are_the_committed_comparison() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let c: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("data/results/paper/comparison.json")).unwrap(),
    )
    .unwrap();
    let states = c["states"].as_array().unwrap();
    let row = |s: &serde_json::Value, name: &str| -> (f64, f64, f64) {
        let r = s["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["parameter"] == name)
            .unwrap_or_else(|| panic!("no {name}"));
        let v = |k: &str| r[k].as_f64().unwrap();
        (v("ours"), v("published"), v("ratio"))
    };
    let mut checked = 0;
    for (label, name) in [
        ("K1·k̄", "k1_kbar"),
        ("K2·k̄", "k2_kbar"),
        ("K2/K1", "k2_over_k1"),
    ] {
        let line = readme
            .lines()
            .find(|l| l.starts_with(&format!("| {label} |")))
            .unwrap_or_else(|| panic!("README has no row {label}"));
        let cells: Vec<&str> = line
            .split('|')
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .collect();
        assert_eq!(cells.len(), 1 + states.len(), "{line}");
        for (cell, s) in cells[1..].iter().zip(states) {
            // `ours / published (ratio)`, perhaps with ✓.
            let cell = cell.trim_end_matches('✓').trim();
            let (pair, ratio) = cell.split_once(" (").unwrap();
            let (ours, published) = pair.split_once(" / ").unwrap();
            let ratio = ratio.trim_end_matches(')');
            let (o, p, r) = row(s, name);
            assert!(
                shows(ours, o) && shows(published, p) && shows(ratio, r),
                "README {label} at {}: `{cell}` against {o}, {p}, {r}",
                s["state"]
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 3 * states.len());
    // The K1 of the in-plane ring alone, as a ratio to the published value.
    let key = "as the source's Fig. 6 reads it: ";
    let at = readme.find(key).expect("the ring ratios") + key.len();
    let quoted: Vec<&str> = readme[at..]
        .split_whitespace()
        .take(2 * states.len() - 1)
        .filter(|w| *w != "/")
        .collect();
    for (q, s) in quoted.iter().zip(states) {
        let ring = s["in_plane_ring"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["parameter"] == "k1_kbar")
            .unwrap();
        let r = ring["ratio"].as_f64().unwrap();
        assert!(
            shows(q, r),
            "README ring K1 ratio `{q}` against {r} at {}",
            s["state"]
        );
    }
}

/// The `paper` study's wall time, wherever a page quotes it as "about N
/// minutes" (or "min"), is the committed run's own: the sum of the stages
/// in `data/results/paper/timings.json`, in whole minutes.
#[test]
fn the_paper_study_s_wall_time_is_its_timings_on_every_page() {
    let t: serde_json::Map<String, serde_json::Value> = serde_json::from_str(
        &std::fs::read_to_string(root().join("data/results/paper/timings.json")).unwrap(),
    )
    .unwrap();
    for stage in ["prepare", "probe", "fit", "report"] {
        assert!(t.contains_key(stage), "timings.json has no {stage}");
    }
    let seconds: f64 = t.values().filter_map(serde_json::Value::as_f64).sum();
    let minutes = (seconds / 60.0).round() as u64;
    let mut quoted = 0;
    for page in [
        "README.md",
        "docs/paper-scale.md",
        "docs/performance.md",
        "docs/tutorial.md",
        "docs/tradeoff.md",
        "docs/cluster.md",
    ] {
        let text = std::fs::read_to_string(root().join(page)).unwrap();
        for (at, _) in text.match_indices("about ") {
            let rest = &text[at + "about ".len()..];
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            let after = rest[digits.len()..].trim_start_matches('*');
            if digits.is_empty() || !(after.starts_with(" min")) {
                continue;
            }
            let before = &text[at.saturating_sub(300)..at];
            if !before.contains("paper") {
                continue;
            }
            let line = text[..at].lines().count() + 1;
            assert_eq!(
                digits.parse::<u64>().unwrap(),
                minutes,
                "{page}:{line} quotes about {digits} minutes for the paper study; its timings.json sums to {seconds:.0} s"
            );
            quoted += 1;
        }
    }
    assert!(quoted >= 4, "{quoted} quotes found");
}
