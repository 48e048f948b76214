//! `DynOtg` (DOF count chosen at run time) against `Otg<N>`: bit-identical outputs on seeded
//! random inputs with retargets, every DOF count from 1 to 16; wrong lengths rejected by name
//! before any computation, the output untouched; DOF counts 0 and 17 refused.

use otg_servo::otg::{
    ControlInterface, DofCountError, DynOtg, DynOtgInput, DynOtgOutput, InputErrorReason,
    InputField, MAX_DYN_DOFS, Otg, OtgInput, OtgOutput, OtgStatus, Synchronization,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random input of `n` DOFs: state and target in a few units, limits 0.5–5 / 1–20 / 5–100,
/// sometimes asymmetric limits, a disabled DOF, another synchronization or the velocity
/// interface.
fn draw(rng: &mut ChaCha8Rng, n: usize) -> DynOtgInput {
    let mut i = DynOtgInput::new(n);
    for k in 0..n {
        i.max_velocity[k] = rng.random_range(0.5..5.0);
        i.max_acceleration[k] = rng.random_range(1.0..20.0);
        i.max_jerk[k] = rng.random_range(5.0..100.0);
        i.current_position[k] = rng.random_range(-2.0..2.0);
        i.current_velocity[k] = rng.random_range(-0.5..0.5) * i.max_velocity[k];
        i.current_acceleration[k] = rng.random_range(-0.5..0.5) * i.max_acceleration[k];
        i.target_position[k] = rng.random_range(-2.0..2.0);
        i.target_velocity[k] = rng.random_range(-0.3..0.3) * i.max_velocity[k];
    }
    if rng.random_bool(0.2) {
        i.min_velocity = Some(i.max_velocity.iter().map(|v| -0.8 * v).collect());
        i.min_acceleration = Some(i.max_acceleration.iter().map(|a| -1.2 * a).collect());
    }
    if rng.random_bool(0.1) {
        i.enabled[rng.random_range(0..n)] = false;
    }
    i.synchronization = match rng.random_range(0..4) {
        0 => Synchronization::Phase,
        1 => Synchronization::TimeIfNecessary,
        2 => Synchronization::None,
        _ => Synchronization::Time,
    };
    if rng.random_bool(0.1) {
        i.control_interface = ControlInterface::Velocity;
    }
    i
}

fn fixed<const N: usize>(d: &DynOtgInput) -> OtgInput<N> {
    let a = |v: &Vec<f64>| -> [f64; N] { v.as_slice().try_into().expect("length N") };
    OtgInput {
        current_position: a(&d.current_position),
        current_velocity: a(&d.current_velocity),
        current_acceleration: a(&d.current_acceleration),
        target_position: a(&d.target_position),
        target_velocity: a(&d.target_velocity),
        target_acceleration: a(&d.target_acceleration),
        max_velocity: a(&d.max_velocity),
        max_acceleration: a(&d.max_acceleration),
        max_jerk: a(&d.max_jerk),
        min_velocity: d.min_velocity.as_ref().map(a),
        min_acceleration: d.min_acceleration.as_ref().map(a),
        enabled: d.enabled.as_slice().try_into().expect("length N"),
        synchronization: d.synchronization,
        control_interface: d.control_interface,
        minimum_duration: d.minimum_duration,
    }
}

/// 40 inputs of `N` DOFs, 30 cycles each with a retarget every 10th: same status, state,
/// duration and per-DOF durations, bit for bit.
fn same_as_fixed<const N: usize>() -> usize {
    let mut rng = ChaCha8Rng::seed_from_u64(0xD0F0 + N as u64);
    let mut cycles = 0;
    for _ in 0..40 {
        let mut d = draw(&mut rng, N);
        let mut f = fixed::<N>(&d);
        let mut dyn_otg = DynOtg::new(N, 0.001).expect("supported count");
        assert_eq!(dyn_otg.dofs(), N);
        let mut otg = Otg::<N>::new(0.001);
        let (mut dout, mut out) = (DynOtgOutput::default(), OtgOutput::<N>::default());
        for c in 0..30 {
            if c % 10 == 9 {
                let k = rng.random_range(0..N);
                d.target_position[k] += rng.random_range(-0.1..0.1);
                f.target_position[k] = d.target_position[k];
            }
            let s = otg.update(&f, &mut out);
            let ds = dyn_otg.update(&d, &mut dout);
            assert_eq!(s, ds, "{N} DOF, cycle {c}");
            assert_eq!(dout.new_position, out.new_position.to_vec());
            assert_eq!(dout.new_velocity, out.new_velocity.to_vec());
            assert_eq!(dout.new_acceleration, out.new_acceleration.to_vec());
            assert_eq!(dout.duration.to_bits(), out.duration().to_bits());
            assert_eq!(
                dout.independent_min_durations,
                out.independent_min_durations().to_vec()
            );
            assert_eq!(dout.time, out.time);
            assert_eq!(dout.new_calculation, out.new_calculation);
            // Sampling and extrema of the stored trajectory.
            let t = 0.5 * out.duration();
            let (p, v, a) = out.trajectory.at_time(t);
            let (mut dp, mut dv, mut da) = (vec![0.0; N], vec![0.0; N], vec![0.0; N]);
            assert_eq!(dyn_otg.at_time(t, &mut dp, &mut dv, &mut da), Some(()));
            assert_eq!((dp, dv, da), (p.to_vec(), v.to_vec(), a.to_vec()));
            assert_eq!(
                dyn_otg.position_extrema(),
                out.trajectory.position_extrema().to_vec()
            );
            out.pass_to_input(&mut f);
            dout.pass_to_input(&mut d);
            cycles += 1;
        }
    }
    cycles
}

#[test]
fn dyn_otg_equals_the_fixed_size_otg_for_every_dof_count() {
    let mut cycles = 0;
    cycles += same_as_fixed::<1>();
    cycles += same_as_fixed::<2>();
    cycles += same_as_fixed::<3>();
    cycles += same_as_fixed::<4>();
    cycles += same_as_fixed::<5>();
    cycles += same_as_fixed::<6>();
    cycles += same_as_fixed::<7>();
    cycles += same_as_fixed::<8>();
    cycles += same_as_fixed::<9>();
    cycles += same_as_fixed::<10>();
    cycles += same_as_fixed::<11>();
    cycles += same_as_fixed::<12>();
    cycles += same_as_fixed::<13>();
    cycles += same_as_fixed::<14>();
    cycles += same_as_fixed::<15>();
    cycles += same_as_fixed::<16>();
    assert_eq!(cycles, 16 * 40 * 30);
}

#[test]
fn unsupported_dof_counts_are_refused() {
    assert_eq!(DynOtg::new(0, 0.001).err(), Some(DofCountError(0)));
    assert_eq!(
        DynOtg::new(MAX_DYN_DOFS + 1, 0.001).err(),
        Some(DofCountError(MAX_DYN_DOFS + 1))
    );
    assert!(DynOtg::new(MAX_DYN_DOFS, 0.001).is_ok());
}

#[test]
fn a_wrong_length_is_rejected_by_name_and_the_output_is_untouched() {
    let mut otg = DynOtg::new(3, 0.001).expect("3 DOFs");
    let good = DynOtgInput::new(3);
    let mut out = DynOtgOutput::default();
    assert_eq!(otg.update(&good, &mut out), OtgStatus::Finished);
    let before = out.clone();
    type Edit = fn(&mut DynOtgInput);
    let cases: [(InputField, Edit); 12] = [
        (InputField::CurrentPosition, |i| {
            i.current_position.pop();
        }),
        (InputField::CurrentVelocity, |i| {
            i.current_velocity.push(0.0)
        }),
        (InputField::CurrentAcceleration, |i| {
            i.current_acceleration.clear()
        }),
        (InputField::TargetPosition, |i| i.target_position.push(1.0)),
        (InputField::TargetVelocity, |i| {
            i.target_velocity.truncate(1)
        }),
        (InputField::TargetAcceleration, |i| {
            i.target_acceleration.push(0.0)
        }),
        (InputField::MaxVelocity, |i| i.max_velocity.truncate(2)),
        (InputField::MaxAcceleration, |i| {
            i.max_acceleration.push(1.0)
        }),
        (InputField::MaxJerk, |i| i.max_jerk.truncate(0)),
        (InputField::MinVelocity, |i| {
            i.min_velocity = Some(vec![-1.0; 4])
        }),
        (InputField::MinAcceleration, |i| {
            i.min_acceleration = Some(vec![-1.0])
        }),
        (InputField::Enabled, |i| i.enabled.push(true)),
    ];
    for (field, edit) in cases {
        let mut bad = good.clone();
        bad.target_position = vec![0.5, 0.5, 0.5];
        edit(&mut bad);
        let OtgStatus::InvalidInput(e) = otg.update(&bad, &mut out) else {
            panic!("{} of the wrong length accepted", field.name());
        };
        assert_eq!(e.field, field);
        assert_eq!(e.reason, InputErrorReason::WrongLength);
        assert_eq!(e.value, 3.0);
        assert!(e.to_string().contains(field.name()), "{e}");
        assert_eq!(out, before, "{}: output changed", field.name());
    }
    // A valid input afterwards works as before.
    let mut moved = good.clone();
    moved.target_position = vec![0.5, -0.5, 0.25];
    assert_eq!(otg.update(&moved, &mut out), OtgStatus::Working);
    assert!(out.duration > 0.0);
}
