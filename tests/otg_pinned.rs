//! Known-duration cases derived by hand, and the input-validation contract.

mod common;

use common::CYCLE;
use otg_servo::otg::{
    ControlInterface, InputField, Otg, OtgInput, OtgOutput, OtgStatus, Trajectory,
};

fn duration<const N: usize>(input: &OtgInput<N>) -> f64 {
    let mut otg = Otg::<N>::new(CYCLE);
    let mut traj = Trajectory::default();
    let status = otg.calculate(input, &mut traj);
    assert_eq!(status, OtgStatus::Working, "input {input:?}");
    traj.duration()
}

fn one_dof(pf: f64, v: f64, a: f64, j: f64) -> OtgInput<1> {
    OtgInput {
        target_position: [pf],
        max_velocity: [v],
        max_acceleration: [a],
        max_jerk: [j],
        ..OtgInput::default()
    }
}

/// 0 → 1 with limits 1/1/1: no limit is reached; four jerk segments of length t,
/// d = 2 j t³ gives t = (1/2)^(1/3) and the duration 4 t = 3.1748021039 s
/// (peak a = t = 0.79 < 1, peak v = t² = 0.63 < 1).
#[test]
fn rest_to_rest_without_limits_reached() {
    let d = duration(&one_dof(1.0, 1.0, 1.0, 1.0));
    assert!((d - 4.0 * 0.5f64.cbrt()).abs() < 1e-10, "{d}");
    assert!((d - 3.174_802_103_9).abs() < 1e-9, "{d}");
}

/// 0 → 10 with 1/1/1: a reaches 1 after 1 s (v = 0.5) and comes back to 0 after 2 s exactly at
/// v = 1 (no constant-acceleration part); that covers 1/6 + 5/6 = 1, the same to brake;
/// cruise (10 − 2) / 1 = 8 s: 12 s.
#[test]
fn all_limits_touched() {
    let d = duration(&one_dof(10.0, 1.0, 1.0, 1.0));
    assert!((d - 12.0).abs() < 1e-9, "{d}");
}

/// 0 → 10 with v 2, a 1, j 1: 1 s ramp up (v 0.5), 1 s at a = 1 (v 1.5), 1 s ramp down (v 2):
/// 3 s and, by symmetry, 2 · 3 / 2 = 3 of distance, the same to brake; cruise 4 / 2 = 2 s:
/// 8 s.
#[test]
fn constant_acceleration_and_cruise() {
    let d = duration(&one_dof(10.0, 2.0, 1.0, 1.0));
    assert!((d - 8.0).abs() < 1e-9, "{d}");
    // Negative direction, same magnitude.
    let d = duration(&one_dof(-10.0, 2.0, 1.0, 1.0));
    assert!((d - 8.0).abs() < 1e-9, "{d}");
}

/// Velocity interface, 0 → 1 m/s with a 1, j 1: a ramps to 1 in 1 s (v 0.5) and back in 1 s:
/// 2 s. 0 → 0.25 m/s: a triangle of 0.5 s sides: 1 s.
#[test]
fn velocity_interface() {
    for (vf, expected) in [(1.0, 2.0), (0.25, 1.0), (-0.25, 1.0)] {
        let input = OtgInput {
            target_velocity: [vf],
            max_velocity: [2.0],
            control_interface: ControlInterface::Velocity,
            ..OtgInput::default()
        };
        let d = duration(&input);
        assert!((d - expected).abs() < 1e-9, "vf {vf}: {d}");
    }
}

/// Time synchronization: DOF 0 (0 → 1, 3.17 s alone) is stretched to DOF 1's 8 s.
#[test]
fn synchronized_to_the_slowest_dof() {
    let input = OtgInput::<2> {
        target_position: [1.0, 10.0],
        max_velocity: [1.0, 2.0],
        ..OtgInput::default()
    };
    let mut otg = Otg::<2>::new(CYCLE);
    let mut traj = Trajectory::default();
    assert_eq!(otg.calculate(&input, &mut traj), OtgStatus::Working);
    assert!((traj.duration() - 8.0).abs() < 1e-9);
    let t = traj.independent_min_durations();
    assert!(
        (t[0] - 3.174_802_103_9).abs() < 1e-9 && (t[1] - 8.0).abs() < 1e-9,
        "{t:?}"
    );
    let (p, v, a) = traj.at_time(8.0);
    for i in 0..2 {
        assert!((p[i] - input.target_position[i]).abs() < 1e-8, "{p:?}");
        assert!(v[i].abs() < 1e-8 && a[i].abs() < 1e-10, "{v:?} {a:?}");
    }
    // Halfway, DOF 0 is still moving (it was stretched, not finished early).
    let (_, v, _) = traj.at_time(4.0);
    assert!(v[0].abs() > 1e-3, "{v:?}");
}

#[test]
fn at_rest_at_the_target_takes_no_time() {
    let input = OtgInput::<3> {
        current_position: [0.5, -1.0, 2.0],
        target_position: [0.5, -1.0, 2.0],
        ..OtgInput::default()
    };
    assert_eq!(duration(&input), 0.0);
}

#[test]
fn minimum_duration_stretches_the_trajectory() {
    let mut input = one_dof(1.0, 1.0, 1.0, 1.0);
    input.minimum_duration = Some(5.0);
    let d = duration(&input);
    assert!((d - 5.0).abs() < 1e-9, "{d}");
}

/// The closed loop of the doc example: Finished at the first cycle at or past 3.1748 s.
#[test]
fn closed_loop_finishes_at_the_target() {
    let mut input = one_dof(1.0, 1.0, 1.0, 1.0);
    let mut otg = Otg::<1>::new(CYCLE);
    let mut out = OtgOutput::default();
    let mut cycles = 0;
    loop {
        cycles += 1;
        let s = otg.update(&input, &mut out);
        assert_eq!(out.new_calculation, cycles == 1, "cycle {cycles}");
        if s == OtgStatus::Finished {
            break;
        }
        assert_eq!(s, OtgStatus::Working, "cycle {cycles}");
        assert!(cycles < 4000);
        out.pass_to_input(&mut input);
    }
    assert_eq!(cycles, 3175);
    assert!((out.new_position[0] - 1.0).abs() < 1e-8);
}

/// Every kind of bad value, in every field that can hold it: `update` and `calculate` return
/// InvalidInput naming the field, DOF and value; the caller's output is untouched, and the
/// OTG behaves afterwards as if the bad call had not happened.
#[test]
fn invalid_input_is_rejected_with_field_dof_and_value() {
    type Edit = fn(&mut OtgInput<3>);
    let cases: [(Edit, InputField, f64); 16] = [
        (
            |i| i.current_position[1] = f64::NAN,
            InputField::CurrentPosition,
            f64::NAN,
        ),
        (
            |i| i.current_velocity[2] = f64::INFINITY,
            InputField::CurrentVelocity,
            f64::INFINITY,
        ),
        (
            |i| i.current_acceleration[0] = f64::NEG_INFINITY,
            InputField::CurrentAcceleration,
            f64::NEG_INFINITY,
        ),
        (
            |i| i.target_position[2] = f64::NAN,
            InputField::TargetPosition,
            f64::NAN,
        ),
        (
            |i| i.target_velocity[1] = 1.5,
            InputField::TargetVelocity,
            1.5,
        ),
        (
            |i| i.target_acceleration[1] = -2.0,
            InputField::TargetAcceleration,
            -2.0,
        ),
        (|i| i.max_velocity[0] = 0.0, InputField::MaxVelocity, 0.0),
        (
            |i| i.max_velocity[2] = f64::NAN,
            InputField::MaxVelocity,
            f64::NAN,
        ),
        (
            |i| i.max_acceleration[1] = -1.0,
            InputField::MaxAcceleration,
            -1.0,
        ),
        (|i| i.max_jerk[2] = 0.0, InputField::MaxJerk, 0.0),
        (
            |i| i.max_jerk[0] = f64::INFINITY,
            InputField::MaxJerk,
            f64::INFINITY,
        ),
        (
            |i| i.min_velocity = Some([-1.0, 0.5, -1.0]),
            InputField::MinVelocity,
            0.5,
        ),
        (
            |i| i.min_velocity = Some([-1.0, -1.0, f64::NAN]),
            InputField::MinVelocity,
            f64::NAN,
        ),
        (
            |i| i.min_acceleration = Some([0.0, -1.0, -1.0]),
            InputField::MinAcceleration,
            0.0,
        ),
        (
            |i| i.minimum_duration = Some(-1.0),
            InputField::MinimumDuration,
            -1.0,
        ),
        (
            |i| i.minimum_duration = Some(f64::NAN),
            InputField::MinimumDuration,
            f64::NAN,
        ),
    ];
    let good = OtgInput::<3> {
        target_position: [1.0, -1.0, 0.5],
        ..OtgInput::default()
    };
    for (k, (edit, field, value)) in cases.iter().enumerate() {
        let mut bad = good;
        edit(&mut bad);
        let mut otg = Otg::<3>::new(CYCLE);
        let mut reference = Otg::<3>::new(CYCLE);
        // A warm OTG: one good cycle first.
        let mut out = OtgOutput::default();
        let mut ref_out = OtgOutput::default();
        assert_eq!(otg.update(&good, &mut out), OtgStatus::Working);
        assert_eq!(reference.update(&good, &mut ref_out), OtgStatus::Working);
        let before = out;
        let status = otg.update(&bad, &mut out);
        let OtgStatus::InvalidInput(e) = status else {
            panic!("case {k}: {bad:?} gave {status:?}");
        };
        assert_eq!(e.field, *field, "case {k}");
        let dof = expected_dof(k);
        assert_eq!(e.dof, dof, "case {k}: {e}");
        assert!(
            (e.value.is_nan() && value.is_nan()) || e.value == *value,
            "case {k}: value {} instead of {value}",
            e.value
        );
        let text = e.to_string();
        assert!(text.contains(field.name()), "case {k}: {text}");
        assert!(text.contains(&format!("[{dof}]")), "case {k}: {text}");
        assert!(text.contains(&format!("{value}")), "case {k}: {text}");
        assert_eq!(out, before, "case {k}: the output changed on invalid input");
        let mut traj = Trajectory::default();
        let untouched = traj;
        assert!(matches!(
            otg.calculate(&bad, &mut traj),
            OtgStatus::InvalidInput(_)
        ));
        assert_eq!(
            traj, untouched,
            "case {k}: calculate wrote into the trajectory"
        );
        // Afterwards: the same as an OTG that never saw the bad input.
        let mut next = good;
        out.pass_to_input(&mut next);
        let s1 = otg.update(&next, &mut out);
        let s2 = reference.update(&next, &mut ref_out);
        assert_eq!(s1, s2, "case {k}");
        assert_eq!(out.new_position, ref_out.new_position, "case {k}");
        assert_eq!(out.new_calculation, ref_out.new_calculation, "case {k}");
    }
}

/// The DOF each case of `invalid_input_is_rejected_with_field_dof_and_value` breaks.
fn expected_dof(case: usize) -> usize {
    [1, 2, 0, 2, 1, 1, 0, 2, 1, 2, 0, 1, 2, 0, 0, 0][case]
}
