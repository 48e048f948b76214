//! `Otg::update` does not allocate, whether it recomputes (a new target every cycle, brake,
//! near-degenerate, phase, velocity interface), continues on its trajectory, or rejects an
//! invalid input. A counting global allocator counts the allocations made on this thread
//! while the flag is set (tests run on several threads).

mod alloc_support;
use alloc_support::allocations;

use otg_servo::otg::{ControlInterface, Otg, OtgInput, OtgOutput, OtgStatus, Synchronization};

fn inputs() -> Vec<OtgInput<7>> {
    let base = OtgInput::<7> {
        current_position: [0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7],
        current_velocity: [0.1, 0.0, -0.2, 0.0, 0.3, 0.0, 0.0],
        target_position: [1.0, 0.5, -0.5, 0.2, -1.0, 0.8, 0.0],
        ..OtgInput::default()
    };
    let mut brake = base;
    brake.current_velocity = [2.0, -1.5, 0.0, 0.0, 0.0, 0.0, 0.0];
    brake.current_acceleration = [0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0];
    let mut near = base;
    near.current_position = near.target_position;
    near.current_position[0] += 1e-13;
    near.current_velocity = [1e-15; 7];
    let mut phase = base;
    phase.synchronization = Synchronization::Phase;
    phase.current_velocity = [0.0; 7];
    let mut velocity = base;
    velocity.control_interface = ControlInterface::Velocity;
    velocity.target_velocity = [0.5, -0.5, 0.0, 0.2, 0.0, 0.0, 0.1];
    let mut target_va = base;
    target_va.target_velocity = [0.3, 0.0, -0.2, 0.0, 0.1, 0.0, 0.0];
    target_va.target_acceleration = [0.1, 0.0, 0.0, -0.1, 0.0, 0.0, 0.0];
    let mut invalid = base;
    invalid.max_jerk[3] = f64::NAN;
    vec![base, brake, near, phase, velocity, target_va, invalid]
}

#[test]
fn update_does_not_allocate() {
    let inputs = inputs();
    for (k, start) in inputs.iter().enumerate() {
        let mut otg = Otg::<7>::new(0.001);
        let mut out = OtgOutput::default();
        let mut input = *start;
        let mut statuses = [0usize; 4];
        let n = allocations(|| {
            for cycle in 0..500 {
                // Retarget every other cycle: recompute, then continue.
                if cycle % 2 == 0 {
                    input.target_position[0] += 1e-4;
                }
                let s = otg.update(&input, &mut out);
                statuses[match s {
                    OtgStatus::Working => 0,
                    OtgStatus::Finished => 1,
                    OtgStatus::Fallback(_) => 2,
                    OtgStatus::InvalidInput(_) => 3,
                }] += 1;
                if !matches!(s, OtgStatus::InvalidInput(_)) {
                    out.pass_to_input(&mut input);
                }
            }
        });
        assert_eq!(
            n, 0,
            "input {k}: {n} allocations in 500 cycles ({statuses:?})"
        );
        if k == inputs.len() - 1 {
            assert_eq!(statuses[3], 500, "the invalid input was not rejected");
        } else {
            assert_eq!(statuses[3], 0, "input {k} rejected");
        }
    }
}

#[test]
fn dyn_otg_update_does_not_allocate_once_its_output_is_sized() {
    use otg_servo::otg::{DynOtg, DynOtgInput, DynOtgOutput};
    let mut otg = DynOtg::new(7, 0.001).expect("7 DOFs");
    let mut input = DynOtgInput::new(7);
    input.target_position = vec![1.0, 0.5, -0.5, 0.2, -1.0, 0.8, 0.0];
    input.current_velocity = vec![0.1, 0.0, -0.2, 0.0, 0.3, 0.0, 0.0];
    let mut out = DynOtgOutput::default();
    // The first call sizes the output's vectors.
    assert_eq!(otg.update(&input, &mut out), OtgStatus::Working);
    out.pass_to_input(&mut input);
    let mut recomputed = 0;
    let n = allocations(|| {
        for cycle in 0..300 {
            if cycle % 2 == 0 {
                input.target_position[0] += 1e-4;
            }
            let s = otg.update(&input, &mut out);
            assert!(matches!(s, OtgStatus::Working | OtgStatus::Finished));
            recomputed += usize::from(out.new_calculation);
            out.pass_to_input(&mut input);
        }
    });
    assert_eq!(n, 0, "DynOtg::update allocated");
    assert_eq!(recomputed, 150);
}
