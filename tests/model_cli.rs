//! `otg-servo dynamics`: set-up errors end the tool with a message naming the problem; request
//! errors are answered per line (the Pinocchio comparison through the CLI is in model_pinocchio.rs).

mod cli_support;
mod model_support;

/// Runs the tool; returns its exit success, stdout and stderr.
fn run(args: &[&str], input: &str) -> (bool, String, String) {
    let out = cli_support::run_tool(args, input);
    (
        out.status.success(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn unknown_frame_and_missing_urdf_are_reported() {
    let (ok, _, err) = run(
        &["dynamics", "--urdf", model_support::LWR, "--frame", "nope"],
        "",
    );
    assert!(!ok && err.contains("frame `nope` does not exist"), "{err}");
    let (ok, _, err) = run(&["dynamics", "--urdf", "/nonexistent.urdf"], "");
    assert!(!ok && err.contains("/nonexistent.urdf"), "{err}");
}

#[test]
fn every_request_line_gets_one_answer() {
    let input = "{\"q\":[0,0,0,0,0,0,0]}\n\n{\"q\":[0,0,0,0,0,0,0],\"v\":[1]}\n{\"q\":[0,0,0,0,0,0,0],\"w\":1}\n[1,2]\n{\"q\":[0,0.6,0,-1.2,0,0.8,0],\"a\":[1,0,0,0,0,0,0]}\n";
    let (ok, out, _) = run(
        &[
            "dynamics",
            "--urdf",
            model_support::LWR,
            "--frame",
            "lwr_link_4",
        ],
        input,
    );
    assert!(ok);
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(
        lines.len(),
        5,
        "blank lines are skipped, every other line answered"
    );
    assert_eq!(lines[0]["M"].as_array().unwrap().len(), 7);
    assert_eq!(lines[0]["jacobian"].as_array().unwrap().len(), 6);
    assert!(
        lines[1]["error"].as_str().unwrap().contains("`v`"),
        "{}",
        lines[1]
    );
    assert!(
        lines[2]["error"]
            .as_str()
            .unwrap()
            .contains("unknown field"),
        "{}",
        lines[2]
    );
    assert!(lines[3]["error"].is_string());
    // tau = M a + h with a = e_1: tau − gravity is column 0 of M (v = 0).
    let last = &lines[4];
    let tau: Vec<f64> = serde_json::from_value(last["tau"].clone()).unwrap();
    let g: Vec<f64> = serde_json::from_value(last["gravity"].clone()).unwrap();
    let m: Vec<Vec<f64>> = serde_json::from_value(last["M"].clone()).unwrap();
    for i in 0..7 {
        assert!((tau[i] - g[i] - m[i][0]).abs() < 1e-12);
    }
    // The frame asked for: lwr_link_4 sits on the A3 axis, 0.7105 m up at q = 0.
    let z = lines[0]["frame"]["translation"][2].as_f64().unwrap();
    assert!((z - 0.7105).abs() < 1e-12);
}
