//! `pamkit collect --emulate`: the paper's data collection on the emulators (the walker moved by its
//! true model). Interrupted with Ctrl-C (SIGINT) mid-session, it keeps every finished trial, and the
//! log is readable by `pamkit learn`'s reader and preparation. Bad options and a log that is not a
//! trial log are refused before any device starts, and nothing is written.

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use pamkit::data::{PrepareOptions, TrialLog};
use pamkit::describe::RobotDesc;

mod common;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn trials_in(path: &std::path::Path) -> usize {
    // the log is replaced atomically: any read sees a whole file or none
    TrialLog::read(path).map(|l| l.trials.len()).unwrap_or(0)
}

#[test]
fn an_interrupted_collection_keeps_every_finished_trial() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("walker_log.csv");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .current_dir(root())
        .args([
            "collect",
            "--robot",
            "robots/pam.yaml",
            "--object",
            "objects/walker.yaml",
            "--out",
        ])
        .arg(&out)
        .args([
            "--emulate",
            "--truth",
            "objects/walker.truth.yaml",
            "--duration",
            "1,1.2",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let end = Instant::now() + Duration::from_secs(240);
    while trials_in(&out) < 2 {
        if let Some(status) = child.try_wait().unwrap() {
            let o = child.wait_with_output().unwrap();
            panic!(
                "collect ended early ({status}): {}{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            );
        }
        assert!(Instant::now() < end, "no two trials within 240 s");
        std::thread::sleep(Duration::from_millis(100));
    }
    // Ctrl-C mid-session (the plan has legs x 8 trials)
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let o = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "an interrupted session is not a success: {stdout}");
    assert!(stderr.contains("stop requested"), "{stderr}");
    let log = TrialLog::read(&out).unwrap();
    let n = log.trials.len();
    assert!((2..8).contains(&n), "{n} trials: {stdout}");
    for (i, t) in log.trials.iter().enumerate() {
        assert_eq!(t.index, i);
        let d = t.rows.last().unwrap().time - t.rows[0].time;
        assert!(
            (0.9..1.3).contains(&d),
            "trial {i} lasts {d} s: a finished trial, not a cut one"
        );
        // the robot pushed or pulled: the load cell saw a force
        let peak = t.rows.iter().map(|r| r.force.abs()).fold(0.0, f64::max);
        assert!(peak > 3.0, "trial {i}: peak load {peak}");
    }
    // learn's reader and preparation accept it
    let robot = RobotDesc::from_path(root().join("robots/pam.yaml")).unwrap();
    let prepared = log.prepare(&PrepareOptions::from_robot(&robot)).unwrap();
    assert_eq!(prepared.len(), n);
    // the session resumes where it stopped: one more trial appends index n
    let o = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .current_dir(root())
        .args(["collect", "--object", "objects/walker.yaml", "--out"])
        .arg(&out)
        .args([
            "--emulate",
            "--truth",
            "objects/walker.truth.yaml",
            "--duration",
            "1,1.2",
        ])
        .arg("--trials")
        .arg((n + 1).to_string())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let log = TrialLog::read(&out).unwrap();
    assert_eq!(log.trials.len(), n + 1);
    assert_eq!(log.trials[n].index, n);
}

#[test]
fn bad_options_and_a_foreign_log_are_refused_before_a_device_starts() {
    let dir = tempfile::tempdir().unwrap();
    let foreign = dir.path().join("notes.csv");
    std::fs::write(&foreign, "a,b\n1,2\n").unwrap();
    let fresh = dir.path().join("new.csv");
    let cases: [(&std::path::Path, &[&str], &str); 3] = [
        (&fresh, &["--duration", "7,5"], "the trial duration"),
        (&fresh, &["--duration", "0,0"], "longer than the rest"),
        (&foreign, &[], "the trial log to append to"),
    ];
    for (out, extra, want) in cases {
        let mut a = vec!["collect", "--object", "objects/walker.yaml", "--emulate", "--truth"];
        a.extend(["objects/walker.truth.yaml", "--out", out.to_str().unwrap()]);
        a.extend_from_slice(extra);
        let o = common::pamkit(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?}: {err}");
        assert!(
            err.contains(want) && !err.contains("robot file") && !err.contains("stopped"),
            "{err}"
        );
    }
    // nothing written: no new log, the foreign file as it was
    assert!(!fresh.exists());
    assert_eq!(std::fs::read_to_string(&foreign).unwrap(), "a,b\n1,2\n");
}
