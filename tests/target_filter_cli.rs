//! `otg-servo filter` end to end: a synthetic vision log with dropouts, an invalid stretch, NaN,
//! an outlier and a garbage line; the output has one line per 1 ms cycle from the first t to the
//! last t + 2 s, stays in the workspace, respects the limits and reports the verdicts.

mod cli_support;

use serde_json::Value;

#[test]
fn filter_replays_a_stream() {
    let mut input = String::new();
    for k in 0..120 {
        let t = k as f64 / 60.0;
        if (40..46).contains(&k) {
            continue; // dropout of 100 ms: the watchdog fires
        }
        let x = if k == 90 {
            "\"NaN\"".to_string()
        } else {
            format!("{}", -0.3 + 0.9 * t.sin())
        };
        let y = if k == 100 { 5.0 } else { 0.4 * (2.0 * t).cos() };
        let valid = !(70..75).contains(&k);
        input.push_str(&format!(
            "{{\"t\": {t}, \"position\": [{x}, {y}, 0.6], \"velocity\": [{}, {}, 0.0], \"valid\": {valid}}}\n",
            0.9 * t.cos(),
            -0.8 * (2.0 * t).sin()
        ));
    }
    input.push_str("not json\n");
    let out = cli_support::run_tool(
        &[
            "filter",
            "--config",
            concat!(env!("CARGO_MANIFEST_DIR"), "/examples/supervisor.toml"),
        ],
        &input,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("1 input line(s) skipped"), "{stderr}");
    let lines: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let last_t: f64 = 119.0 / 60.0;
    assert_eq!(lines.len(), ((last_t + 2.0) / 0.001).floor() as usize + 1);
    let mut verdicts = std::collections::BTreeSet::new();
    let mut reasons = std::collections::BTreeSet::new();
    let mut prev_a = [0.0f64; 3];
    for l in &lines {
        verdicts.insert(l["verdict"].as_str().unwrap().to_string());
        if let Some(r) = l["reason"].as_str() {
            reasons.insert(r.to_string());
        }
        let p: Vec<f64> = l["p"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let v: Vec<f64> = l["v"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let a: Vec<f64> = l["a"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let (lo, hi) = ([-0.8, -0.6, 0.25], [0.2, 0.6, 1.0]);
        for k in 0..3 {
            assert!(p[k] >= lo[k] - 1e-9 && p[k] <= hi[k] + 1e-9, "{l}");
            assert!(v[k].abs() <= 1.0 + 1e-9 && a[k].abs() <= 5.0 + 1e-9, "{l}");
            assert!((a[k] - prev_a[k]).abs() <= 50.0 * 0.001 + 1e-9, "{l}");
        }
        prev_a = [a[0], a[1], a[2]];
    }
    for v in ["tracking", "clamped", "safe"] {
        assert!(verdicts.contains(v), "{verdicts:?}");
    }
    for r in ["stale", "invalid", "non_finite", "outlier"] {
        assert!(reasons.contains(r), "{reasons:?}");
    }
    // Two seconds after the last frame the reference is at rest at the safe pose.
    let end = lines.last().unwrap();
    assert_eq!(end["verdict"], "safe");
    let p: Vec<f64> = end["p"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (p[0] + 0.449718).abs() < 1e-6 && p[1].abs() < 1e-6 && (p[2] - 0.531362).abs() < 1e-6,
        "{end}"
    );
}

#[test]
fn filter_reports_a_bad_config_with_the_field() {
    let dir = std::env::temp_dir().join(format!("otg-servo-filter-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("bad.toml");
    let text = include_str!("../examples/supervisor.toml")
        .replace("watchdog_timeout = 0.05", "watchdog_timeout = -2.0");
    std::fs::write(&cfg, text).unwrap();
    let cfg = cfg.to_str().expect("temporary paths are UTF-8");
    let out = cli_support::run_tool(&["filter", "--config", cfg], "");
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("watchdog_timeout") && stderr.contains("-2"),
        "{stderr}"
    );
}
