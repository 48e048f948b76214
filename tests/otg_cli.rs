//! `otg-servo otg` run as a process: the JSON-lines contract of issue #2.

mod cli_support;
mod common;

use common::checker::Generator;
use common::families::Family;
use common::ours::OurGenerator;
use common::{CYCLE, case_rng};
use serde_json::Value;

/// Runs the tool with `args` on `input`; returns its exit success and the output lines.
fn run(args: &[&str], input: &str) -> (bool, Vec<Value>) {
    let mut all = vec!["otg"];
    all.extend_from_slice(args);
    let out = cli_support::run_tool(&all, input);
    let lines = String::from_utf8(out.stdout)
        .expect("utf-8 output")
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{l:?} is not JSON: {e}")))
        .collect();
    (out.status.success(), lines)
}

const BASIC: &str = r#"{"id": 7, "current_position": [0], "target_position": [1], "max_velocity": [1], "max_acceleration": [1], "max_jerk": [1]}"#;

#[test]
fn one_line_one_reply_with_id_status_and_durations() {
    let (ok, out) = run(&[], &format!("{BASIC}\n"));
    assert!(ok);
    assert_eq!(out.len(), 1);
    let r = &out[0];
    assert_eq!(r["id"], 7);
    assert_eq!(r["status"], "working");
    let d = r["duration"].as_f64().expect("duration");
    assert!((d - 3.174_802_103_9).abs() < 1e-9, "{d}");
    let t = r["independent_min_durations"].as_array().expect("array");
    assert_eq!(t.len(), 1);
    assert!(r.get("samples").is_none());
}

#[test]
fn samples_every_dt_and_at_the_end() {
    let (ok, out) = run(&["--samples", "0.5"], &format!("{BASIC}\n"));
    assert!(ok);
    let s = out[0]["samples"].as_array().expect("samples");
    // t = 0, 0.5, …, 3.0 and the end 3.1748.
    assert_eq!(s.len(), 8);
    let t: Vec<f64> = s.iter().map(|x| x["t"].as_f64().expect("t")).collect();
    for (k, tk) in t.iter().take(7).enumerate() {
        assert!((tk - 0.5 * k as f64).abs() < 1e-12, "{t:?}");
    }
    assert!((t[7] - 3.174_802_103_9).abs() < 1e-9);
    let last = &s[7];
    assert!((last["p"][0].as_f64().expect("p") - 1.0).abs() < 1e-8);
    assert!(last["v"][0].as_f64().expect("v").abs() < 1e-8);
    assert!(last["a"][0].as_f64().expect("a").abs() < 1e-10);
    assert_eq!(s[0]["p"][0], 0.0);
}

fn line(n: usize, id: usize) -> String {
    let v = |x: f64| format!("[{}]", vec![x.to_string(); n].join(","));
    format!(
        r#"{{"id": {id}, "current_position": {}, "target_position": {}, "max_velocity": {}, "max_acceleration": {}, "max_jerk": {}}}"#,
        v(0.0),
        v(1.0),
        v(1.0),
        v(1.0),
        v(1.0)
    )
}

#[test]
fn every_dof_count_from_1_to_16() {
    let input: String = (1..=17).map(|n| line(n, n) + "\n").collect();
    let (ok, out) = run(&[], &input);
    assert!(ok);
    assert_eq!(out.len(), 17);
    for (k, r) in out.iter().enumerate().take(16) {
        assert_eq!(r["id"], k + 1);
        assert_eq!(r["status"], "working", "{r}");
        assert_eq!(
            r["independent_min_durations"].as_array().map(Vec::len),
            Some(k + 1)
        );
    }
    assert_eq!(out[16]["status"], "invalid_input");
    assert!(
        out[16]["error"]
            .as_str()
            .is_some_and(|e| e.contains("17 DOFs"))
    );
}

#[test]
fn bad_lines_get_invalid_input_and_the_tool_goes_on() {
    let bad = [
        "not json",
        r#"{"id": 1, "target_position": [1], "max_velocity": [1], "max_acceleration": [1], "max_jerk": [1]}"#,
        r#"{"id": 2, "current_position": [0, 0], "target_position": [1], "max_velocity": [1, 1], "max_acceleration": [1, 1], "max_jerk": [1, 1]}"#,
        r#"{"id": 3, "current_position": [0], "target_position": [1], "max_velocity": [1], "max_acceleration": [1], "max_jerk": [0]}"#,
        r#"{"id": 4, "current_position": [0], "target_position": [1], "max_velocity": [1], "max_acceleration": [1], "max_jerk": [1], "synchronization": "sometimes"}"#,
        r#"{"id": 5, "current_position": [null], "target_position": [1], "max_velocity": [1], "max_acceleration": [1], "max_jerk": [1]}"#,
        r#"{"id": 6, "current_position": [0], "target_position": [1], "target_velocity": [2], "max_velocity": [1], "max_acceleration": [1], "max_jerk": [1]}"#,
        r#"{"id": 8, "current_position": [0], "target_position": [1], "max_velocity": [1], "max_acceleration": [1], "max_jerk": [1], "unknown_key": 1}"#,
    ];
    let mut input = String::new();
    for b in bad {
        input.push_str(b);
        input.push('\n');
        input.push_str(BASIC);
        input.push('\n');
    }
    let (ok, out) = run(&[], &input);
    assert!(ok);
    assert_eq!(out.len(), 2 * bad.len());
    for (k, pair) in out.chunks(2).enumerate() {
        assert_eq!(pair[0]["status"], "invalid_input", "line {k}: {}", pair[0]);
        let e = pair[0]["error"].as_str().unwrap_or_default();
        assert!(!e.is_empty(), "line {k}: no error message");
        assert_eq!(pair[1]["status"], "working", "the line after {k}");
        assert_eq!(pair[1]["id"], 7);
    }
    // The messages name the problem.
    let err = |k: usize| out[2 * k]["error"].as_str().unwrap_or_default().to_string();
    assert!(err(1).contains("current_position"), "{}", err(1));
    assert!(err(2).contains("target_position"), "{}", err(2));
    assert!(
        err(3).contains("max_jerk[0]") && err(3).contains('0'),
        "{}",
        err(3)
    );
    assert!(err(4).contains("sometimes"), "{}", err(4));
    assert!(
        err(6).contains("target_velocity[0]") && err(6).contains('2'),
        "{}",
        err(6)
    );
    assert!(err(7).contains("unknown_key"), "{}", err(7));
    // Ids of rejected lines are echoed.
    assert_eq!(out[2]["id"], 1);
    assert_eq!(out[6]["id"], 3);
}

#[test]
fn a_non_positive_dt_is_refused() {
    let (ok, out) = run(&["--samples", "0"], &format!("{BASIC}\n"));
    assert!(!ok);
    assert!(out.is_empty());
}

/// The tool and the library agree on random cases of every family, written in the
/// reproducer format of the test reports (`Case::to_json`).
#[test]
fn the_tool_agrees_with_the_library() {
    fn expected<const N: usize>(
        family: Family,
        index: u64,
        lines: &mut String,
        want: &mut Vec<(f64, Vec<f64>)>,
    ) {
        let mut rng = case_rng(family.seed(), index);
        let _ = family.dofs(&mut rng);
        let case: common::case::Case<N> = family.draw(&mut rng);
        let mut g = OurGenerator::<N>::new(CYCLE);
        if let Ok(t) = g.calculate(&case) {
            lines.push_str(&case.json_line());
            lines.push('\n');
            want.push((t.duration(), t.independent_min_durations().to_vec()));
        }
    }
    let mut lines = String::new();
    let mut want = Vec::new();
    for family in Family::ALL {
        for index in 0..20 {
            let mut rng = case_rng(family.seed(), index);
            let dofs = family.dofs(&mut rng);
            with_dofs!(dofs, expected(family, index, &mut lines, &mut want));
        }
    }
    let (ok, out) = run(&[], &lines);
    assert!(ok);
    assert_eq!(out.len(), want.len());
    for (k, (r, (d, tmin))) in out.iter().zip(&want).enumerate() {
        assert_eq!(r["status"], "working", "line {k}: {r}");
        assert_eq!(r["duration"].as_f64(), Some(*d), "line {k}");
        let got: Vec<f64> = r["independent_min_durations"]
            .as_array()
            .map(|a| a.iter().filter_map(Value::as_f64).collect())
            .unwrap_or_default();
        assert_eq!(&got, tmin, "line {k}");
    }
}
