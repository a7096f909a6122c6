//! Trial logs: the real PAM walker files, a catalogue of bad logs, exact round trips, atomic writes,
//! and preparation (grasp points, forces, unwrapped headings, zero-phase low-pass).

use std::path::{Path, PathBuf};

use pamkit::data::{LogError, LogRow, Trial, TrialLog, COLUMNS};

fn project(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn train() -> TrialLog {
    TrialLog::read(project("data/walker_train.csv")).expect("the training file reads")
}

fn test_file() -> TrialLog {
    TrialLog::read(project("data/walker_test.csv")).expect("the test file reads")
}

#[test]
fn real_files_read_with_their_trial_and_row_counts() {
    let tr = train();
    assert_eq!(tr.trials.len(), 33);
    assert_eq!(tr.rows(), 2783);
    let te = test_file();
    assert_eq!(te.trials.len(), 16);
    assert_eq!(te.rows(), 1520);
    for log in [&tr, &te] {
        assert_eq!(log.indices(), (0..log.trials.len()).collect::<Vec<_>>());
        for t in &log.trials {
            assert!((44..=140).contains(&t.len()), "trial {} has {} rows", t.index, t.len());
        }
    }
    let lens: Vec<usize> = tr.trials.iter().chain(&te.trials).map(Trial::len).collect();
    assert_eq!(lens.iter().min(), Some(&44));
    assert_eq!(lens.iter().max(), Some(&140));
}

#[test]
fn real_file_values_match_the_text() {
    // Line 2 of walker_train.csv, field by field.
    let tr = train();
    let r = tr.trials[0].rows[0];
    assert_eq!(r.time, 1553026301.85202);
    assert_eq!(r.robot[0], 3.96293163299561);
    assert_eq!(r.robot[2], 2.61541546960666);
    assert_eq!(r.object[2], -1.68204058409558);
    assert_eq!(r.object[5], -1.08307282503252e-09);
    assert_eq!(r.force, -9.87);
    // Last line of the file.
    let last = tr.trials.last().unwrap().rows.last().unwrap();
    assert_eq!(last.force, 10.77);
}
