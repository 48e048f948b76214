//! Regression cases named after the bug they pinned, each run through the whole checker of
//! `tests/common/checker.rs` (status Working, eqn (4), final state) and compared with rsruckig
//! (our duration equal to its duration to 1e-9 relative, or shorter, where it succeeds).
//!
//! - `tests/fixtures/otg_paper_fallbacks.jsonl`: the 24 OTG inputs of the paper scenario
//!   (`examples/scenarios/paper.toml`, 25 000 cycles) that ended in `Fallback(Unsynchronized)`
//!   (captured by `tests/otg_paper_capture.rs`), and the 2 of a second capture after the first
//!   fix: step 1 missed a pair of roots of one DOF, so the synchronized duration fell inside
//!   that DOF's unknown blocked interval.
//! - `tests/fixtures/otg_long_run.jsonl`: cases of the 10 M-case families run (`id`: family and
//!   index, `was`: the failure) fixed since: step 2 rejected every head / tail profile of a
//!   DOF whose velocity was still outside its limits after the brake; a cruise inherited the
//!   acceleration residue of half 1 and drifted 1e-12 past the velocity limit after 100 s; an
//!   unsynchronized snapped DOF drifted out of the final tolerance before the others arrived;
//!   three high-limit cases where rsruckig's shorter profile exceeds the jerk limit (an
//!   invalid profile is no duration bound; the families now skip the comparison there); and
//!   three tail profiles turning next to the edge of the feasible turning accelerations; and a
//!   head profile whose two roots shared one cell of the turning-acceleration grid; and the
//!   freeze recomputation of tracking episode 2083, whose brake ended 1 ulp above `v_max`, so
//!   that the main profile after it (peaking 8 % above `v_max`) counted as brake and escaped
//!   the limit check (the checker now checks the limits from the first safe state on).
//! - brake case 15893 and high-limits case 19352 of the 400 000-case families run, and
//!   tracking_paper episode 393 of a 2 000 000-cycle run.

mod common;

use common::CYCLE;
use common::case::Case;
use common::checker::{Generator, Sampled, check_trajectory};
use common::ours::OurGenerator;
use common::ruckig::{RuckigGenerator, profile_defect};

/// Checks one case; `Err` with the reason.
fn check<const N: usize>(c: &Case<N>) -> Result<(), String> {
    let traj = OurGenerator::<N>::new(CYCLE).calculate(c)?;
    let stats = check_trajectory(c, &traj, CYCLE)?;
    if let Ok(rt) = RuckigGenerator::<N>::new(CYCLE).calculate(c)
        && profile_defect(c, &rt).is_none()
    {
        let theirs = rt.duration();
        if stats.duration > theirs * (1.0 + 1e-9) + 1e-15 {
            return Err(format!(
                "duration {} longer than rsruckig's {theirs}",
                stats.duration
            ));
        }
    }
    Ok(())
}

#[test]
fn paper_scenario_fallback_inputs() {
    let text = include_str!("fixtures/otg_paper_fallbacks.jsonl");
    let mut n = 0;
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).expect("fixture line");
        n += 1;
        if let Err(e) = check::<3>(&Case::from_json(&v)) {
            panic!("{}: {e}\n    input: {line}", v["id"]);
        }
    }
    assert_eq!(n, 26);
}

/// v above v_max with a rest velocity already below v_min: the mirrored brake (was 7 %
/// longer than rsruckig: 3.1465 s vs 2.9438 s).
#[test]
fn brake_15893_above_v_max_dipping_below_v_min() {
    let v = serde_json::json!({"current_acceleration":[1.825619203190033,-9.57444545107107,0.4671647551177574],"current_position":[-0.6022054976093858,1.466245504183835,1.794052373061842],"current_velocity":[-0.020357886927245123,4.043946258752432,7.331782070291457],"max_acceleration":[2.330069378112899,12.996534670867543,5.369866710057244],"max_jerk":[2.937045604796108,6.831339815311242,91.71525085650713],"max_velocity":[0.4209769949150247,2.181447238540587,3.769363361923884],"target_acceleration":[0.0,0.0,0.0],"target_position":[-0.7358685662153217,-1.2852964951420827,6.3807497043818255],"target_velocity":[-0.30610708347457827,0.0,0.0]});
    check::<3>(&Case::from_json(&v)).unwrap();
}

/// Step 1 missed DOF 0's roots at vp ≈ −140 and 1310 (T ≈ 3.65 and 2.47 s); the synchronized
/// duration 3.341 s (DOF 2's minimum) lay inside that blocked interval: was
/// `Fallback(Unsynchronized)` (rsruckig errs on this input).
#[test]
fn high_19352_missed_blocked_interval() {
    let v = serde_json::json!({"current_acceleration":[1448.133821118949,0.0,0.0,0.0],"current_position":[-14462.409299274535,-5359.559223061458,714108.981645169,-829.4010738533673],"current_velocity":[3288.5555828509723,-1275.4923642671997,-76655.31929357625,0.0],"max_acceleration":[10378.40368971067,49175.28986116351,910559.8825500305,673.6979233163055],"max_jerk":[5189.201844855335,205163.5819992708,708250.631020092,5856.417253912555],"max_velocity":[10378.40368971067,6335.48951369293,585329.0229444245,1347.395846632611],"target_acceleration":[-3134.7343083502747,0.0,0.0,0.0],"target_position":[-9341.363759183818,8172.643695172783,-238125.45478983788,-854.7816106929075],"target_velocity":[468.8016398206237,0.0,0.0,-756.8649080188766]});
    check::<4>(&Case::from_json(&v)).unwrap();
}

/// tracking_paper episode 393, cycle 670 (2 000 000-cycle run): rsruckig's synchronized
/// duration is only 0.26 ms above DOF 2's minimum, where only a narrow range of turning
/// accelerations is feasible for the tail family; step 2's uniform grid missed it and the
/// duration was 27 % longer (0.2340 s vs 0.1846 s).
#[test]
fn tracking_paper_393_narrow_turn_range() {
    let v: serde_json::Value = serde_json::from_str(r#"{"control_interface":"position","current_acceleration":[-5.0,-2.438515523123886,3.104683456485658],"current_position":[0.23756262214680873,0.4373828073344787,-0.29878163993766804],"current_velocity":[0.6728151626634853,0.6072031364436183,-0.5406460040035825],"max_acceleration":[5.0,5.0,5.0],"max_jerk":[50.0,50.0,50.0],"max_velocity":[1.0,1.0,1.0],"synchronization":"time","target_acceleration":[0.0,0.0,0.0],"target_position":[0.2849139791218507,0.48361373747669856,-0.3418469747768223],"target_velocity":[4.926112685119462e-9,4.781607344851635e-10,3.7517752373636046e-11]}"#).expect("input");
    check::<3>(&Case::from_json(&v)).unwrap();
}

/// Calls `check::<N>` for a runtime DOF count.
fn check_any(v: &serde_json::Value) -> Result<(), String> {
    match v["max_jerk"].as_array().map_or(0, Vec::len) {
        1 => check::<1>(&Case::from_json(v)),
        2 => check::<2>(&Case::from_json(v)),
        3 => check::<3>(&Case::from_json(v)),
        4 => check::<4>(&Case::from_json(v)),
        5 => check::<5>(&Case::from_json(v)),
        6 => check::<6>(&Case::from_json(v)),
        7 => check::<7>(&Case::from_json(v)),
        n => Err(format!("{n} DOFs")),
    }
}

#[test]
fn long_run_cases() {
    let text = include_str!("fixtures/otg_long_run.jsonl");
    let mut n = 0;
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).expect("fixture line");
        n += 1;
        if let Err(e) = check_any(&v) {
            panic!("{} (was: {}): {e}\n    input: {line}", v["id"], v["was"]);
        }
    }
    assert!(n >= 20, "{n}");
}
