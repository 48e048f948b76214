//! One OTG cycle loop: a 3-DOF move from rest to a target, with `update` + `pass_to_input`
//! every 1 ms, printing the state every 0.25 s and the final status.
//!
//! `cargo run --release --example 01_otg_trajectory`

use otg_servo::otg::{Otg, OtgInput, OtgOutput, OtgStatus};

fn main() {
    let mut otg = Otg::<3>::new(0.001);
    let mut input = OtgInput::<3> {
        current_position: [0.0, 0.2, -0.1],
        target_position: [0.4, -0.3, 0.25],
        target_velocity: [0.0, 0.0, 0.1],
        max_velocity: [0.5, 0.5, 0.5],
        max_acceleration: [2.0, 2.0, 2.0],
        max_jerk: [10.0, 10.0, 10.0],
        ..OtgInput::default()
    };
    let mut output = OtgOutput::default();
    println!("| t [s] | p [m] | v [m/s] | a [m/s²] |");
    println!("|---|---|---|---|");
    let mut cycle = 0u32;
    let status = loop {
        let status = otg.update(&input, &mut output);
        cycle += 1;
        if cycle.is_multiple_of(250) || status != OtgStatus::Working {
            println!(
                "| {:.3} | {:>7.4?} | {:>7.4?} | {:>7.4?} |",
                f64::from(cycle) * 0.001,
                output.new_position,
                output.new_velocity,
                output.new_acceleration
            );
        }
        if status != OtgStatus::Working {
            break status;
        }
        output.pass_to_input(&mut input);
    };
    println!(
        "status {status:?} after {cycle} cycles; duration {:.4} s (independent {:.4?} s)",
        output.duration(),
        output.independent_min_durations()
    );
}
