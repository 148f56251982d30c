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
        "<!-- begin run folder: generated from probe::run::FILES, checked by tests/docs.rs -->\n";
    const END: &str = "<!-- end run folder -->\n";
    let i = page.find(BEGIN).expect("the begin marker") + BEGIN.len();
    let j = page[i..].find(END).expect("the end marker") + i;
    let replaced = format!("{}{new}{}", &page[..i], &page[j..]);
    (page[i..j].to_owned(), replaced)
}

/// The file lists of `README.md` and `docs/report.md` are generated from the
/// run folder's table; `NONCOAX_BLESS=1 cargo test --release --test docs`
/// rewrites them after a change of the table.
#[test]
fn the_run_folder_lists_are_the_table() {
    let pages = [
        (
            "README.md",
            format!("```text\n{}```\n", probe::run::listing()),
        ),
        ("docs/report.md", probe::run::markdown()),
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
            "{page}: the run folder's file list is out of date; regenerate it with `NONCOAX_BLESS=1 cargo test --release --test docs`"
        );
        // Every file of the table is named on the page.
        for f in probe::run::FILES {
            assert!(
                block.contains(&format!("RUN/{}", f.path)),
                "{page}: {}",
                f.path
            );
        }
    }
}
