#![cfg(feature = "vision")]
//! Every injected fault is flagged invalid; clean frames are valid.
//!
//! Each case: a random ball position at 1–2 m, a clean pair from a cold tracker (must be
//! valid), then a pair with one fault of a kind drawn in turn, with the ball moved by up to
//! 1 cm (must be invalid: `Err` for a dropped image, else `valid == false`). Noise alternates
//! between 4 and 12 grey levels. Cases: `OTG_SERVO_VISION_FAULT_CASES` (default 1020, i.e.
//! 170 per fault kind).

mod vision_common;

use std::collections::BTreeMap;

use nalgebra::Vector3;
use otg_servo::vision::{Fault, FaultKind, StereoFrame, StereoSource, Verdict};
use vision_common::{cases, setup, uniform};

#[test]
fn every_fault_is_flagged_and_clean_frames_are_valid() {
    let n = cases("OTG_SERVO_VISION_FAULT_CASES", 1020);
    let mut draw = uniform(0xFA17);
    let (mut quiet, mut quiet_tracker) = setup(4.0, 11);
    let (mut noisy, mut noisy_tracker) = setup(12.0, 12);
    let mut frame = StereoFrame::default();
    let mut clean_valid = 0;
    let mut clean_total = 0;
    let mut false_valid = Vec::new();
    let mut by_kind: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    let mut reasons: BTreeMap<String, usize> = BTreeMap::new();
    for case in 0..n {
        let (rig, tracker) = if case % 2 == 0 {
            (&mut quiet, &mut quiet_tracker)
        } else {
            (&mut noisy, &mut noisy_tracker)
        };
        let depth = 1.0 + draw();
        // Keep the ball and any distractor or occluder inside both images.
        let Some(p) = rig.random_visible_position(depth, 60.0, &mut draw) else {
            panic!("no visible position at depth {depth}");
        };
        tracker.reset();
        rig.set_ball_position(p);
        rig.grab(&mut frame).expect("render clean");
        let clean = tracker.track(&frame).expect("clean frame is well formed");
        clean_total += 1;
        if clean.verdict == Verdict::Valid {
            clean_valid += 1;
        }
        let kind = FaultKind::ALL[case % FaultKind::ALL.len()];
        let fault = Fault::draw(kind, &mut draw);
        let step = Vector3::new(draw() - 0.5, draw() - 0.5, draw() - 0.5) * 0.02;
        rig.set_ball_position(p + step);
        rig.inject(fault);
        rig.grab(&mut frame).expect("render faulty");
        let entry = by_kind.entry(format!("{kind:?}")).or_default();
        entry.0 += 1;
        match tracker.track(&frame) {
            Err(e) => {
                entry.1 += 1;
                *reasons
                    .entry(
                        format!("error: {e}")
                            .split(" image")
                            .next()
                            .unwrap_or("")
                            .to_string(),
                    )
                    .or_default() += 1;
            }
            Ok(t) => match t.verdict {
                Verdict::Valid => {
                    false_valid.push((case, fault, t.measurement.position - (p + step).coords))
                }
                Verdict::Rejected(r) => {
                    assert!(!t.measurement.valid);
                    entry.1 += 1;
                    let name = format!("{r:?}");
                    *reasons
                        .entry(name.split([' ', '{']).next().unwrap_or("").to_string())
                        .or_default() += 1;
                }
            },
        }
    }
    println!("fault kind: (faulty frames, flagged invalid)");
    for (k, v) in &by_kind {
        println!("  {k:<18} {v:?}");
    }
    println!("first gate that caught them: {reasons:?}");
    println!("clean frames valid: {clean_valid} / {clean_total}");
    assert!(
        false_valid.is_empty(),
        "{} faulty frames flagged valid, e.g. {:?}",
        false_valid.len(),
        &false_valid[..false_valid.len().min(5)]
    );
    assert!(
        clean_valid as f64 >= 0.99 * clean_total as f64,
        "only {clean_valid} of {clean_total} clean frames valid"
    );
}
