//! The README's copy-paste lines stay true: every `cargo run --release -- <command> ...` line names a
//! subcommand the binary has, with flags its `--help` lists, and every `--example` line names a file in
//! `examples/`. Commands the README marks "(landing)" (written on other branches) are checked as soon
//! as the binary has them and reported as skipped until then.

use std::path::Path;
use std::process::Command;

/// Subcommands the README describes before they exist on this branch.
const LANDING: &[&str] = &["sim", "collect", "run", "miqp export"];

fn readme() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).expect("README.md")
}

/// The `--help` text of `pamkit <words>`, or `None` if the binary has no such subcommand.
fn help(words: &[&str]) -> Option<String> {
    let out = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .args(words)
        .arg("--help")
        .output()
        .expect("pamkit runs");
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).into_owned())
}

#[test]
fn every_cli_line_names_a_real_subcommand_and_real_flags() {
    let text = readme();
    let lines: Vec<&str> = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("cargo run --release -- "))
        .collect();
    assert!(
        lines.len() >= 12,
        "only {} command lines found in README.md",
        lines.len()
    );
    let mut checked = 0;
    for line in lines {
        let words: Vec<&str> = line.split_whitespace().take_while(|w| *w != "#").collect();
        // the subcommand: the leading words before the first flag or path (`miqp solve`, `emulate gripper`)
        let sub: Vec<&str> = words
            .iter()
            .take_while(|w| !w.starts_with('-') && !w.contains('/') && !w.contains('.') && !w.contains('*'))
            .copied()
            .collect();
        assert!(!sub.is_empty(), "README line without a subcommand: {line}");
        let name = sub.join(" ");
        let Some(h) = help(&sub) else {
            let landing = LANDING.iter().any(|l| name == *l || name.starts_with(&format!("{l} ")));
            assert!(landing, "README names `pamkit {name}`, which does not exist: {line}");
            println!("skipped (landing): pamkit {name}");
            continue;
        };
        for flag in words.iter().filter(|w| w.starts_with("--")) {
            let flag = flag.split('=').next().unwrap();
            assert!(
                h.contains(&format!("{flag} ")) || h.contains(&format!("{flag}\n")),
                "README gives `pamkit {name}` the flag {flag}, which its --help does not list: {line}"
            );
        }
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} README lines checked");
}

#[test]
fn every_example_line_names_an_example_file() {
    let text = readme();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut n = 0;
    for line in text.lines() {
        if let Some(rest) = line.trim().strip_prefix("cargo run --release --example ") {
            let name = rest.split_whitespace().next().unwrap();
            assert!(
                root.join("examples").join(format!("{name}.rs")).is_file(),
                "README runs the example `{name}`, which examples/ does not have"
            );
            n += 1;
        }
    }
    assert!(n >= 2, "only {n} example lines found in README.md");
}
