//! Trial logs: the real PAM walker files, a catalogue of bad logs, exact round trips, atomic writes and
//! appends, and preparation (grasp points, forces, unwrapped headings, zero-phase low-pass vs scipy).

use std::collections::BTreeSet;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use pamkit::data::{
    clean_trial, filter, prepare, prepare_trial, LogError, LogRow, PrepareOptions, Trial, TrialLog, COLUMNS,
};
use pamkit::describe::RobotDesc;
use proptest::prelude::*;

fn project(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn train() -> TrialLog {
    TrialLog::read(project("data/walker_train.csv")).expect("the training file reads")
}

fn test_file() -> TrialLog {
    TrialLog::read(project("data/walker_test.csv")).expect("the test file reads")
}

// ---------------------------------------------------------------------------------------------------
// The real files.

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
    let tr = train();
    // Line 2 of walker_train.csv, field by field.
    let r = tr.trials[0].rows[0];
    assert_eq!(r.time, 1553026301.85202);
    assert_eq!(
        r.robot,
        [
            3.96293163299561,
            0.934510469436646,
            2.61541546960666,
            2.55174791841729e-09,
            6.0173512085586e-10,
            1.68407673874513e-09
        ]
    );
    assert_eq!(r.object[2], -1.68204058409558);
    assert_eq!(r.object[5], -1.08307282503252e-09);
    assert_eq!(r.force, -9.87);
    // Last line of the file (CRLF line ends).
    let last = tr.trials.last().unwrap().rows.last().unwrap();
    assert_eq!(last.force, 10.77);
    // Time steps as SOURCE.md says: 0.097 to 0.8 s.
    let dts: Vec<f64> = tr.trials.iter().flat_map(Trial::dts).collect();
    let (lo, hi) = dts.iter().fold((f64::MAX, 0.0f64), |(l, h), d| (l.min(*d), h.max(*d)));
    assert!((0.097..0.098).contains(&lo) && (0.80..0.81).contains(&hi), "{lo} {hi}");
}

#[test]
fn accessors_select_and_split_trials() {
    let tr = train();
    assert_eq!(tr.trial(5).unwrap().index, 5);
    assert!(tr.trial(99).is_none());
    let sel = tr.select(&[3, 1, 99]);
    assert_eq!(sel.indices(), vec![1, 3]);
    let (kept, held) = tr.split(&[0, 32]);
    assert_eq!(held.indices(), vec![0, 32]);
    assert_eq!(kept.trials.len(), 31);
    assert_eq!(kept.rows() + held.rows(), tr.rows());
    let t0 = &tr.trials[0];
    assert!((t0.duration() - (t0.rows.last().unwrap().time - t0.rows[0].time)).abs() == 0.0);
    assert_eq!(t0.dts().len(), t0.len() - 1);
}

#[test]
fn a_quirky_but_valid_log_reads() {
    // BOM, CRLF, blank lines, spaces around fields, reversed column order, an extra text column, no
    // final newline.
    let log = TrialLog::read(project("tests/data/good_logs/quirky.csv")).unwrap();
    assert_eq!(log.indices(), vec![0, 1]);
    assert_eq!(log.rows(), 5);
    let r = log.trials[0].rows[1];
    assert_eq!((r.time, r.force, r.robot[0], r.object[2]), (10.1, -8.5, 3.96, -1.68));
    assert_eq!(log.trials[1].rows[1].force, 2.5);
}

// ---------------------------------------------------------------------------------------------------
// Bad logs: each names the file, the line and the column.

/// (file, line, column, a piece of the message)
const BAD: &[(&str, usize, Option<&str>, &str)] = &[
    ("blank_lines_only.csv", 1, None, "the file is empty"),
    (
        "comma_decimal.csv",
        2,
        None,
        "16 fields but the header has 15 (field 16 has no column",
    ),
    ("crlf_nan.csv", 3, Some("object_ydot"), "not finite"),
    ("duplicate_column.csv", 1, Some("force"), "appears twice"),
    ("empty.csv", 1, None, "the file is empty"),
    ("empty_field.csv", 3, Some("robot_y"), "`` is not a number"),
    ("fractional_trial.csv", 5, Some("trial"), "not a non-negative integer"),
    ("header_only.csv", 1, None, "no data rows"),
    ("inf.csv", 2, Some("robot_phi"), "`inf` is not finite"),
    ("long_row.csv", 5, None, "16 fields but the header has 15"),
    ("missing_column.csv", 1, Some("force"), "missing column `force`"),
    (
        "missing_columns_several.csv",
        1,
        Some("robot_x"),
        "missing columns `robot_x`, `object_phi`",
    ),
    ("nan.csv", 4, Some("force"), "`NaN` is not finite"),
    ("negative_infinity.csv", 5, Some("time"), "`-infinity` is not finite"),
    (
        "negative_trial.csv",
        2,
        Some("trial"),
        "`-1` is not a non-negative integer",
    ),
    ("non_numeric.csv", 3, Some("object_x"), "`abc` is not a number"),
    ("not_utf8.csv", 3, None, "not valid UTF-8"),
    ("quoted_value.csv", 3, Some("force"), "is not a number"),
    (
        "reordered_extra_columns_bad_value.csv",
        4,
        Some("object_y"),
        "`1.3.0` is not a number",
    ),
    (
        "semicolon_separated.csv",
        1,
        Some("trial"),
        "separated by ';'; fields must be separated by commas",
    ),
    (
        "short_row.csv",
        3,
        Some("force"),
        "14 fields but the header has 15 (column `force` is missing",
    ),
    (
        "time_backwards.csv",
        4,
        Some("time"),
        "10.05 is not after the previous row's 10.1 in trial 0",
    ),
    (
        "time_backwards_after_blank_lines.csv",
        6,
        Some("time"),
        "9 is not after",
    ),
    (
        "time_repeated.csv",
        6,
        Some("time"),
        "20 is not after the previous row's 20 in trial 1",
    ),
    (
        "trial_reappears.csv",
        7,
        Some("trial"),
        "trial 0 reappears (its rows started at line 2",
    ),
];

#[test]
fn every_bad_log_is_rejected_naming_file_line_and_column() {
    let dir = project("tests/data/bad_logs");
    let on_disk: BTreeSet<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".csv"))
        .collect();
    let listed: BTreeSet<String> = BAD.iter().map(|b| b.0.to_string()).collect();
    assert_eq!(
        on_disk, listed,
        "every file of the catalogue has an expectation and vice versa"
    );
    for &(name, line, column, piece) in BAD {
        let path = dir.join(name);
        let err = TrialLog::read(&path).expect_err(name);
        let msg = err.to_string();
        println!("{msg}");
        assert_eq!(err.file(), Some(path.as_path()), "{name}: {msg}");
        assert_eq!(err.line(), Some(line), "{name}: {msg}");
        assert_eq!(err.column(), column, "{name}: {msg}");
        assert!(
            msg.starts_with(&format!("{}: line {line}", path.display())),
            "{name}: {msg}"
        );
        if let Some(c) = column {
            assert!(msg.contains(&format!("`{c}`")), "{name}: {msg}");
        }
        assert!(msg.contains(piece), "{name}: `{piece}` not in: {msg}");
        // The same text through from_reader names the given source.
        let bytes = std::fs::read(&path).unwrap();
        let err2 = TrialLog::from_reader(&bytes[..], "<stdin>").unwrap_err();
        assert_eq!(err2.file(), Some(Path::new("<stdin>")));
        assert_eq!(err2.line(), Some(line));
    }
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let path = project("tests/data/bad_logs/does_not_exist.csv");
    let err = TrialLog::read(&path).unwrap_err();
    assert!(matches!(err, LogError::Io { .. }));
    assert!(
        err.to_string().contains("does_not_exist.csv: cannot read the file"),
        "{err}"
    );
}

fn valid_text() -> String {
    TrialLog::read(project("data/walker_train.csv"))
        .unwrap()
        .select(&[0, 1])
        .to_csv_string()
        .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let _ = TrialLog::from_reader(&bytes[..], "fuzz.csv");
    }

    #[test]
    fn random_lines_of_csv_tokens_never_panic_and_errors_point_inside_the_text(
        lines in proptest::collection::vec(
            proptest::collection::vec(
                prop_oneof![
                    Just("trial".to_string()), Just("time".to_string()), Just("force".to_string()),
                    Just(COLUMNS.join(",")), Just("0".to_string()), Just("1".to_string()),
                    Just("nan".to_string()), Just("-inf".to_string()), Just(String::new()),
                    Just("1e308".to_string()), Just("1e309".to_string()), Just(" ".to_string()),
                    Just("\r".to_string()), Just("\u{feff}".to_string()), Just("é".to_string()),
                    any::<f64>().prop_map(|x| format!("{x:?}")), "[ -~]{0,6}",
                ],
                0..20,
            ),
            0..12,
        ),
        header_first in any::<bool>(),
    ) {
        let mut text: Vec<String> = lines.iter().map(|l| l.join(",")).collect();
        if header_first {
            text.insert(0, COLUMNS.join(","));
        }
        let text = text.join("\n");
        match TrialLog::from_str(&text, "fuzz.csv") {
            Ok(log) => prop_assert!(log.trials.iter().all(|t| !t.rows.is_empty())),
            Err(e) => {
                let n = text.split('\n').count().max(1);
                prop_assert!(e.line().is_some_and(|l| (1..=n).contains(&l)), "{e}");
            }
        }
    }

    #[test]
    fn mutated_real_text_never_panics(pos in any::<prop::sample::Index>(), byte in any::<u8>(), op in 0u8..3) {
        let mut bytes = valid_text().into_bytes();
        let i = pos.index(bytes.len());
        match op {
            0 => bytes[i] = byte,
            1 => bytes.insert(i, byte),
            _ => { bytes.remove(i); }
        }
        if let Err(e) = TrialLog::from_reader(&bytes[..], "mutated.csv") {
            prop_assert!(e.line().is_some(), "{e}");
            prop_assert_eq!(e.file(), Some(Path::new("mutated.csv")));
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// Writing: exact round trips, atomic writes, appends.

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
        -1e3..1e3f64,
    ]
}

fn trial_strategy() -> impl Strategy<Value = Vec<LogRow>> {
    proptest::collection::vec(
        (
            finite(),
            proptest::array::uniform6(finite()),
            proptest::array::uniform6(finite()),
            finite(),
        ),
        1..8,
    )
    .prop_map(|rows| {
        let mut times: Vec<f64> = rows.iter().map(|r| r.0).collect();
        times.sort_by(f64::total_cmp);
        times.dedup_by(|a, b| a == b);
        rows.into_iter()
            .zip(times)
            .map(|((_, robot, object, force), time)| LogRow {
                time,
                robot,
                object,
                force,
            })
            .collect()
    })
}

fn log_strategy() -> impl Strategy<Value = TrialLog> {
    (
        proptest::collection::btree_set(0usize..10_000, 1..6),
        proptest::collection::vec(trial_strategy(), 6),
    )
        .prop_map(|(indices, trials)| TrialLog {
            trials: indices
                .into_iter()
                .zip(trials)
                .map(|(index, rows)| Trial { index, rows })
                .collect(),
        })
}

fn bits(log: &TrialLog) -> Vec<(usize, Vec<u64>)> {
    log.trials
        .iter()
        .map(|t| {
            let v = t
                .rows
                .iter()
                .flat_map(|r| std::iter::once(r.time).chain(r.robot).chain(r.object).chain([r.force]))
                .map(f64::to_bits)
                .collect();
            (t.index, v)
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn write_then_read_is_bit_exact(log in log_strategy()) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("log.csv");
        log.write(&path).unwrap();
        let back = TrialLog::read(&path).unwrap();
        prop_assert_eq!(bits(&back), bits(&log));
        let text = std::fs::read_to_string(&path).unwrap();
        prop_assert_eq!(text.lines().next().unwrap(), COLUMNS.join(","));
        prop_assert_eq!(TrialLog::from_str(&log.to_csv_string().unwrap(), "s").unwrap(), back);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn preparing_any_valid_log_never_panics(log in log_strategy(), lowpass in any::<bool>(), drop in any::<bool>()) {
        let opts = if lowpass { PrepareOptions::authors() } else { PrepareOptions::default() }.drop_rest_rows(drop);
        match prepare(&log, &opts) {
            Ok(p) => {
                prop_assert_eq!(p.len(), log.trials.len());
                for (p, t) in p.iter().zip(&log.trials) {
                    prop_assert!(p.len() <= t.len() && !p.is_empty());
                    prop_assert!(p.force.len() == p.len() && p.grasp.len() == p.len() && p.state.len() == p.len());
                }
            }
            Err(e) => prop_assert!(matches!(e, LogError::Prepare { .. }), "{}", e),
        }
    }
}

#[test]
fn the_real_files_survive_write_and_read_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    for log in [train(), test_file()] {
        let path = dir.path().join("copy.csv");
        log.write(&path).unwrap();
        assert_eq!(bits(&TrialLog::read(&path).unwrap()), bits(&log));
    }
}

fn dir_entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_write_failing_midway_leaves_the_old_file_intact_and_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    let good = train();
    good.write(&path).unwrap();
    let before = std::fs::read(&path).unwrap();

    // Trial 20 has a NaN in its 30th row: the writer has written ~2000 rows of the temporary file when it
    // finds it.
    let mut bad = train();
    bad.trials[20].rows[29].object[1] = f64::NAN;
    let err = bad.write(&path).unwrap_err();
    assert!(
        matches!(
            err,
            LogError::NonFiniteWrite {
                trial: 20,
                column: "object_y",
                ..
            }
        ),
        "{err}"
    );
    let line_of_row = 1 + bad.trials[..20].iter().map(Trial::len).sum::<usize>() + 30;
    assert_eq!(err.line(), Some(line_of_row));
    assert_eq!(std::fs::read(&path).unwrap(), before);
    assert_eq!(dir_entries(dir.path()), vec!["log.csv"]);

    // Time going backwards in the last trial; a repeated trial index; an empty trial.
    let mut bad = train();
    let last = bad.trials.last_mut().unwrap();
    let t = last.rows[3].time;
    last.rows[4].time = t;
    assert!(matches!(
        bad.write(&path).unwrap_err(),
        LogError::TimeNotIncreasing { trial: 32, .. }
    ));
    let mut bad = train();
    bad.trials[31].index = 2;
    let err = bad.write(&path).unwrap_err();
    assert!(matches!(err, LogError::TrialReappears { trial: 2, .. }), "{err}");
    let mut bad = train();
    bad.trials[10].rows.clear();
    assert!(matches!(
        bad.write(&path).unwrap_err(),
        LogError::EmptyTrial { trial: 10, .. }
    ));
    assert_eq!(std::fs::read(&path).unwrap(), before);
    assert_eq!(dir_entries(dir.path()), vec!["log.csv"]);

    // A directory that does not exist.
    let err = good.write(dir.path().join("no/such/dir/log.csv")).unwrap_err();
    assert!(
        matches!(err, LogError::Io { .. }) && err.to_string().contains("log.csv"),
        "{err}"
    );
}

#[test]
fn append_keeps_previous_trials_and_refuses_a_repeated_index() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.csv");
    let tr = train();
    TrialLog::append_trial(&path, &tr.trials[0]).unwrap();
    TrialLog::append_trial(&path, &tr.trials[1]).unwrap();
    TrialLog::append_trial(&path, &tr.trials[7]).unwrap();
    let log = TrialLog::read(&path).unwrap();
    assert_eq!(log.indices(), vec![0, 1, 7]);
    assert_eq!(log.trials[0], tr.trials[0]);
    assert_eq!(log.trials[1], tr.trials[1]);
    assert_eq!(log.trials[2], tr.trials[7]);
    let before = std::fs::read(&path).unwrap();

    let err = TrialLog::append_trial(&path, &tr.trials[1]).unwrap_err();
    assert!(matches!(err, LogError::TrialReappears { trial: 1, .. }), "{err}");
    let empty = Trial { index: 9, rows: vec![] };
    assert!(matches!(
        TrialLog::append_trial(&path, &empty).unwrap_err(),
        LogError::EmptyTrial { trial: 9, .. }
    ));
    assert_eq!(std::fs::read(&path).unwrap(), before);
    assert_eq!(dir_entries(dir.path()), vec!["session.csv"]);

    // A corrupted file is reported, not overwritten.
    std::fs::write(&path, b"trial,time\n0,1\n").unwrap();
    let err = TrialLog::append_trial(&path, &tr.trials[2]).unwrap_err();
    assert!(matches!(err, LogError::MissingColumns { .. }));
    assert_eq!(std::fs::read(&path).unwrap(), b"trial,time\n0,1\n");
}

// ---------------------------------------------------------------------------------------------------
// Preparation.

fn max_heading_jump(p: &pamkit::data::PreparedTrial) -> f64 {
    p.state
        .windows(2)
        .map(|w| (w[1][2] - w[0][2]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn prepared_training_file_has_no_heading_jumps_or_bogus_rates() {
    let tr = train();
    // Before: 4 jumps and rates up to 61 rad/s.
    let jumps = |log: &TrialLog| {
        log.trials
            .iter()
            .map(|t| {
                t.rows
                    .windows(2)
                    .filter(|w| (w[1].object[2] - w[0].object[2]).abs() > PI)
                    .count()
            })
            .sum::<usize>()
    };
    assert_eq!(jumps(&tr), 4);
    assert!(tr.trials.iter().flat_map(|t| &t.rows).any(|r| r.object[5].abs() > 60.0));
    for opts in [PrepareOptions::default(), PrepareOptions::authors()] {
        let prepared = prepare(&tr, &opts).unwrap();
        assert_eq!(prepared.len(), 33);
        let mut changed = 0;
        for (p, t) in prepared.iter().zip(&tr.trials) {
            assert_eq!(p.len(), t.len());
            assert_eq!(p.trial, t.index);
            assert!(max_heading_jump(p) <= PI, "trial {}", p.trial);
            assert!(p.state.iter().all(|s| s[5].abs() <= 10.0), "trial {}", p.trial);
            changed += p.state.iter().zip(&t.rows).filter(|(s, r)| s[5] != r.object[5]).count();
            assert!(p.force.len() == p.len() && p.grasp.len() == p.len() && p.time.len() == p.len());
        }
        assert_eq!(changed, 4, "exactly the four rows after a wrap get a new rate");
    }
    // Without unwrapping the jumps stay; without the repair the bogus rates stay.
    let raw = prepare(
        &tr,
        &PrepareOptions::default()
            .unwrap_heading(false)
            .recompute_phidot_at_wraps(false),
    )
    .unwrap();
    assert!(raw.iter().any(|p| max_heading_jump(p) > PI));
    assert!(raw.iter().any(|p| p.state.iter().any(|s| s[5].abs() > 10.0)));
}

#[test]
fn clean_trial_repairs_the_robot_heading_of_the_test_file_too() {
    let te = test_file();
    // Test trial 1 has a robot heading wrap with a 61 rad/s robot_phidot next to it.
    let t = te.trial(1).unwrap();
    assert!(t.rows.iter().any(|r| r.robot[5].abs() > 60.0));
    let c = clean_trial(t, &PrepareOptions::default());
    assert!(c
        .rows
        .iter()
        .all(|r| r.robot[5].abs() < 10.0 && r.object[5].abs() < 10.0));
    assert!(c.rows.windows(2).all(|w| (w[1].robot[2] - w[0].robot[2]).abs() <= PI));
    for log in [te.clone(), train()] {
        for p in prepare(&log, &PrepareOptions::default()).unwrap() {
            assert!(max_heading_jump(&p) <= PI && p.state.iter().all(|s| s[5].abs() <= 10.0));
        }
    }
}

#[test]
fn prepared_rows_match_hand_computed_grasp_points_and_forces() {
    let tr = train();
    let p = prepare(&tr, &PrepareOptions::default()).unwrap();
    // Line 2: robot (3.96293163299561, 0.934510469436646), phi 2.61541546960666, force -9.87.
    // g = p + 0.26 (cos phi, sin phi), u = 9.87 (cos phi, sin phi) (computed with Python's math module).
    let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12;
    assert!(
        close(p[0].grasp[0], [3.7381009692050284, 1.0650906081235325]),
        "{:?}",
        p[0].grasp[0]
    );
    assert!(
        close(p[0].force[0], [-8.534917890819381, 4.957022957075267]),
        "{:?}",
        p[0].force[0]
    );
    assert_eq!(p[0].state[0], tr.trials[0].rows[0].object);
    assert_eq!(p[0].time[0], 1553026301.85202);
    // Line 2026 (trial 22, the first row after a heading wrap): robot (1.65735232830048, 0.352916240692139),
    // phi 1.7894499505047, force -4.06; logged object_phidot -50.278 becomes
    // (-3.11150975949134 + 2 pi - 3.13584663177483) / (1553028291.57345 - 1553028291.44915).
    let t22 = tr.trials.iter().position(|t| t.index == 22).unwrap();
    let row = tr.trials[..t22].iter().map(Trial::len).sum::<usize>();
    let k = 2026 - 2 - row;
    assert_eq!(tr.trials[t22].rows[k].object[5], -50.2780521853093);
    let q = &p[t22];
    assert!(
        close(q.grasp[k], [1.6009542981718252, 0.6067257405096347]),
        "{:?}",
        q.grasp[k]
    );
    assert!(
        close(q.force[k], [-0.8806769320089948, 3.963332958688586]),
        "{:?}",
        q.force[k]
    );
    assert!((q.state[k][5] - 0.288245495042323).abs() < 1e-9, "{}", q.state[k][5]);
    assert!((q.state[k][2] - (-3.11150975949134 + 2.0 * PI)).abs() < 1e-12);
}

#[test]
fn options_come_from_the_robot_file() {
    let yaml = r#"
name: PAM
base: {driver: sim, wheel_base: 0.235, wheel_diameter: 0.072, counts_per_rev: 508.8, max_wheel_speed: 0.5, radius: 0.17}
gripper: {offset: 0.31, leg_diameter: [0.030, 0.050], fingers: 3}
force_sensor: {axis: heading, capacity: 220.0, scale: 2.5}
limits: {max_force: 60.0, max_speed: 0.3}
planning: {regrasp_cost: 10.0, travel_weight: 10.0}
safety: {feed_timeout_ms: 200, command_timeout_ms: 300}
"#;
    let robot = RobotDesc::from_yaml_str(yaml, "pam.yaml").unwrap();
    let opts = PrepareOptions::from_robot(&robot);
    assert_eq!(
        (opts.grasp_offset, opts.force_scale, opts.force_sign),
        (0.31, 2.5, -1.0)
    );
    assert_eq!(opts.lowpass, None);
    let t = &train().trials[0];
    let a = prepare_trial(t, &opts).unwrap();
    let b = prepare_trial(t, &PrepareOptions::default()).unwrap();
    let phi = t.rows[0].robot[2];
    assert!((a.force[0][0] - 2.5 * b.force[0][0]).abs() < 1e-12);
    assert!((a.grasp[0][0] - b.grasp[0][0] - 0.05 * phi.cos()).abs() < 1e-12);
    let d = PrepareOptions::default();
    assert_eq!(
        (
            d.grasp_offset,
            d.force_scale,
            d.unwrap_heading,
            d.recompute_phidot_at_wraps,
            d.drop_rest_rows
        ),
        (0.26, 1.0, true, true, false)
    );
    assert_eq!(
        PrepareOptions::authors().lowpass.map(|l| (l.order, l.cutoff_hz)),
        Some((6, 1.0))
    );
}

#[test]
fn dropping_rest_rows_trims_the_start_of_real_trials() {
    let tr = train();
    let full = prepare(&tr, &PrepareOptions::default()).unwrap();
    // With the default thresholds (1 mm/s, 1 mrad/s) only the first row of a real trial is at rest (its
    // velocities are finite differences with no predecessor), and it is kept as the initial state.
    let same = prepare(&tr, &PrepareOptions::default().drop_rest_rows(true)).unwrap();
    assert_eq!(same, full);
    // With looser thresholds the slow start of some trials is dropped.
    let (speed, rate) = (0.02, 0.05);
    let at_rest = |o: [f64; 6]| o[3].hypot(o[4]) <= speed && o[5].abs() <= rate;
    let trimmed = prepare(
        &tr,
        &PrepareOptions::default()
            .drop_rest_rows(true)
            .rest_thresholds(speed, rate),
    )
    .unwrap();
    let mut dropped = 0;
    for ((f, t), raw) in full.iter().zip(&trimmed).zip(&tr.trials) {
        let cut = f.len() - t.len();
        dropped += cut;
        assert_eq!(&f.time[cut..], &t.time[..]);
        assert_eq!(&f.state[cut..], &t.state[..]);
        let first_moving = raw.rows.iter().position(|r| !at_rest(r.object));
        match first_moving {
            // Every dropped row and the first kept one are at rest; the next one moves.
            Some(k) if k > 0 => {
                assert_eq!(cut, k - 1, "trial {}", raw.index);
                assert!(
                    raw.rows[..=cut].iter().all(|r| at_rest(r.object)),
                    "trial {}",
                    raw.index
                );
            }
            // Moving from the first row, or never: nothing to drop.
            _ => assert_eq!(cut, 0, "trial {}", raw.index),
        }
    }
    assert!(dropped > 0, "some real trials start slowly");
}

// ---------------------------------------------------------------------------------------------------
// Zero-phase Butterworth against scipy (numbers from tests/data/filter/make_reference.py).

struct Case {
    name: String,
    order: usize,
    cutoff: f64,
    fs: f64,
    padlen: i64,
}

fn read_csv(rel: &str) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(project(rel)).unwrap();
    text.lines()
        .skip(1)
        .filter(|l| !l.is_empty())
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn cases() -> Vec<Case> {
    read_csv("tests/data/filter/cases.csv")
        .into_iter()
        .map(|r| Case {
            name: r[0].clone(),
            order: r[1].parse().unwrap(),
            cutoff: r[2].parse().unwrap(),
            fs: r[3].parse().unwrap(),
            padlen: r[4].parse().unwrap(),
        })
        .collect()
}

fn column(rows: &[Vec<String>], case: &str, kind: Option<&str>, col: usize) -> Vec<f64> {
    rows.iter()
        .filter(|r| r[0] == case && kind.is_none_or(|k| r[1] == k))
        .map(|r| r[col].parse().unwrap())
        .collect()
}

#[test]
fn butterworth_design_and_filtfilt_match_scipy() {
    let coeffs = read_csv("tests/data/filter/coefficients.csv");
    let signals = read_csv("tests/data/filter/signals.csv");
    let cases = cases();
    assert_eq!(cases.len(), 5);
    for c in &cases {
        let (b, a) = filter::butter_lowpass(c.order, c.cutoff, c.fs).unwrap();
        let (rb, ra) = (
            column(&coeffs, &c.name, Some("b"), 3),
            column(&coeffs, &c.name, Some("a"), 3),
        );
        assert_eq!((b.len(), a.len()), (rb.len(), ra.len()), "{}", c.name);
        for (x, y) in b.iter().zip(&rb).chain(a.iter().zip(&ra)) {
            assert!(
                (x - y).abs() <= 1e-12 * y.abs().max(1e-3),
                "{}: {x} vs scipy {y}",
                c.name
            );
        }
        let x = column(&signals, &c.name, None, 2);
        let want = column(&signals, &c.name, None, 3);
        assert!(x.len() >= 12);
        let got = if c.padlen < 0 {
            filter::filtfilt(&b, &a, &x)
        } else {
            assert!(
                (c.padlen as usize) < 3 * (c.order + 1),
                "the explicit-padlen case is a short signal"
            );
            // Ours shortens scipy's default padding to len - 1 for a short signal, as scipy with padlen = len - 1.
            assert_eq!(
                filter::filtfilt(&b, &a, &x),
                filter::filtfilt_padded(&b, &a, &x, c.padlen as usize)
            );
            filter::filtfilt_padded(&b, &a, &x, c.padlen as usize)
        };
        let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!((g - w).abs() <= 1e-10 * scale, "{} [{i}]: {g} vs scipy {w}", c.name);
        }
    }
}

#[test]
fn authors_preparation_filters_the_force_like_scipy() {
    // Case walker_train_trial0: scipy filtfilt of trial 0's force at the trial's median sampling rate.
    let signals = read_csv("tests/data/filter/signals.csv");
    let case = cases().into_iter().find(|c| c.name == "walker_train_trial0").unwrap();
    let tr = train();
    let t = &tr.trials[0];
    assert!((1.0 / t.median_dt().unwrap() - case.fs).abs() < 1e-9 * case.fs);
    let x = column(&signals, &case.name, None, 2);
    assert_eq!(x, t.rows.iter().map(|r| r.force).collect::<Vec<_>>());
    let want = column(&signals, &case.name, None, 3);
    let p = prepare_trial(t, &PrepareOptions::authors()).unwrap();
    for (i, (u, r)) in p.force.iter().zip(&t.rows).enumerate() {
        let (s, c) = r.robot[2].sin_cos();
        // u = -f (cos, sin)  =>  f = -(u . (cos, sin))
        let f = -(u[0] * c + u[1] * s);
        assert!((f - want[i]).abs() < 1e-9, "row {i}: {f} vs scipy {}", want[i]);
    }
    // The filter really changes the force (it is not the identity).
    let worst = want.iter().zip(&x).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst > 0.5, "{worst}");
}

#[test]
fn heading_unwrapping_matches_numpy_on_the_wrapping_training_trials() {
    let rows = read_csv("tests/data/filter/unwrap.csv");
    let tr = train();
    let prepared = prepare(&tr, &PrepareOptions::default()).unwrap();
    let trials: BTreeSet<usize> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(trials, BTreeSet::from([22, 26, 27, 28]));
    for trial in trials {
        let mine: Vec<&Vec<String>> = rows.iter().filter(|r| r[0] == trial.to_string()).collect();
        let phi: Vec<f64> = mine.iter().map(|r| r[2].parse().unwrap()).collect();
        let want: Vec<f64> = mine.iter().map(|r| r[3].parse().unwrap()).collect();
        let t = tr.trial(trial).unwrap();
        assert_eq!(phi, t.rows.iter().map(|r| r.object[2]).collect::<Vec<_>>());
        let got = pamkit::data::unwrap(&phi);
        let p = prepared.iter().find(|p| p.trial == trial).unwrap();
        for i in 0..want.len() {
            assert!(
                (got[i] - want[i]).abs() < 1e-12,
                "trial {trial} [{i}]: {} vs numpy {}",
                got[i],
                want[i]
            );
            assert_eq!(p.state[i][2], got[i]);
        }
        assert!(
            got.iter().zip(&phi).any(|(u, p)| (u - p).abs() > 6.0),
            "trial {trial} really unwraps"
        );
    }
}
