//! `pamkit check` on the shipped files and on the catalogue of malformed files in `tests/data/bad/`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn pamkit(args: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .arg("check")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run pamkit")
}

fn files_in(dir: &str, ext: &[&str]) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().and_then(|e| e.to_str()).is_some_and(|e| ext.contains(&e)))
        .collect();
    v.sort();
    v
}

#[test]
fn every_shipped_file_passes() {
    let mut files = files_in("objects", &["yaml"]);
    // truth files and `pamkit predict --params` maps live beside the objects but are not object files
    files.retain(|p| {
        let name = p.to_string_lossy();
        !name.ends_with(".truth.yaml") && !name.ends_with(".params.yaml")
    });
    files.extend(files_in("robots", &["yaml"]));
    files.extend(files_in("scenes", &["yaml"]));
    assert!(files.len() >= 9, "{files:?}");
    let refs: Vec<&Path> = files.iter().map(|p| p.as_path()).collect();
    let out = pamkit(&refs);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains(&format!("{} file(s) ok", files.len())), "{stdout}");
    // the walker's four legs are graspable by PAM's gripper (30-50 mm)
    assert!(stdout.contains("graspable legs: 4 of 4"), "{stdout}");
}

fn catalogue() -> Vec<(String, Vec<String>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad");
    std::fs::read_to_string(dir.join("EXPECT.tsv"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let mut parts = l.split('\t').map(str::to_string);
            let name = parts.next().unwrap();
            (name, parts.collect())
        })
        .collect()
}

#[test]
fn catalogue_covers_every_bad_file() {
    let cat = catalogue();
    assert!(cat.len() >= 30, "only {} malformed files", cat.len());
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad");
    for e in std::fs::read_dir(&dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().to_string();
        if name != "EXPECT.tsv" {
            assert!(cat.iter().any(|(n, _)| *n == name), "{name} has no line in EXPECT.tsv");
        }
    }
}

#[test]
fn each_bad_file_fails_with_a_message_naming_file_and_key() {
    for (name, expect) in catalogue() {
        let path = PathBuf::from("tests/data/bad").join(&name);
        let out = pamkit(&[&path]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{name}: exit {:?}\n{stderr}",
            out.status.code()
        );
        assert!(!stderr.contains("panicked"), "{name} panicked:\n{stderr}");
        assert!(
            stderr.contains(&path.display().to_string()),
            "{name}: file not named:\n{stderr}"
        );
        for e in &expect {
            assert!(stderr.contains(e.as_str()), "{name}: expected `{e}` in:\n{stderr}");
        }
    }
}

#[test]
fn all_bad_files_at_once_reports_every_one() {
    let cat = catalogue();
    let paths: Vec<PathBuf> = cat
        .iter()
        .map(|(n, _)| PathBuf::from("tests/data/bad").join(n))
        .collect();
    let mut args: Vec<&Path> = paths.iter().map(|p| p.as_path()).collect();
    let good = PathBuf::from("objects/walker.yaml");
    args.push(&good);
    let out = pamkit(&args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    for p in &paths {
        assert!(
            stderr.contains(&p.display().to_string()),
            "{} not reported",
            p.display()
        );
    }
    assert!(
        stderr.contains(&format!("{} of {} file(s) have errors", paths.len(), paths.len() + 1)),
        "{stderr}"
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("ok objects/walker.yaml"));
}

#[test]
fn missing_file_is_an_error_not_a_panic() {
    let out = pamkit(&[Path::new("objects/no_such_object.yaml")]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr.contains("no_such_object.yaml") && stderr.contains("cannot read"),
        "{stderr}"
    );
}

#[test]
fn a_closed_output_pipe_is_not_a_panic() {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .args([
            "check",
            "objects/walker.yaml",
            "objects/cart.yaml",
            "scenes/cluttered.yaml",
            "robots/pam.yaml",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before anything is read
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(0));
}
