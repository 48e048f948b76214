//! The controller's 1 kHz cycle and the exact plant's step do not touch the heap.
//!
//! A counting global allocator counts allocations made on the current thread while a
//! thread-local flag is set (tests run on several threads).

mod alloc_support;
use alloc_support::{count, heap_operations};

mod osc_support;

use nalgebra::Vector3;
use osc_support::{Q0, config, lwr, tool_pose};
use otg_servo::limits::collision::Obstacle;
use otg_servo::osc::{JointState, Osc, Workspace};
use otg_servo::otg::CartesianReference;
use otg_servo::plant::ExactPlant;

#[test]
fn the_counter_sees_an_allocation() {
    let n = heap_operations(|| {
        let v: Vec<u8> = Vec::with_capacity(std::hint::black_box(16));
        std::hint::black_box(v);
    });
    assert!(n >= 1);
}

fn constrained_setup() -> (Osc, ExactPlant, CartesianReference) {
    let model = lwr();
    let pose = tool_pose(&model, &Q0);
    let c = pose.translation.vector;
    let mut cfg = config();
    cfg.workspace = Some(Workspace::cuboid(
        c - Vector3::new(0.2, 0.2, 0.2),
        c + Vector3::new(0.01, 0.2, 0.2),
    ));
    cfg.collision.obstacles = vec![Obstacle::ball(
        "ball",
        c + Vector3::new(0.0, 0.12, 0.0),
        0.03,
    )];
    let osc = Osc::new(&model, cfg).unwrap();
    let plant = ExactPlant::new(&model, &Q0, &[0.0; 7]).unwrap();
    let mut goal = pose;
    goal.translation.vector += Vector3::new(0.1, 0.1, 0.0);
    (osc, plant, CartesianReference::at_rest(0.0, goal))
}

/// Everything of the cycle except clarabel's `solve()` — input checks, model update, collision
/// queries, QP assembly and `update_*`, the fallback path for NaN inputs, the plant step —
/// allocates nothing, with every constraint kind active.
#[test]
fn the_cycle_outside_clarabel_solve_does_not_allocate() {
    let (mut osc, mut plant, reference) = constrained_setup();
    let mut tau = [0.0; 7];
    let mut nan_reference = reference;
    nan_reference.linear_velocity.x = f64::NAN;
    let bad_state = JointState::at_rest(&[f64::NAN; 7]);
    osc.update(&reference, plant.state(), &mut tau);
    let mut rows = 0;
    let mut outside = 0;
    let mut solves = 0;
    for _ in 0..200 {
        let state = plant.state().clone();
        outside += heap_operations(|| {
            osc.update_model(&reference, &state).unwrap();
            osc.assemble_qp(&reference, &state).unwrap();
        });
        rows = rows.max(osc.report().collision_rows);
        solves += heap_operations(|| {
            osc.solve_qp(&state, &mut tau);
        });
        outside += heap_operations(|| plant.step(&tau, 1e-3).unwrap());
    }
    outside += heap_operations(|| {
        osc.update(&nan_reference, plant.state(), &mut tau);
        osc.update(&reference, &bad_state, &mut tau);
    });
    assert!(
        rows > 0,
        "no collision row was active: the test would not cover them"
    );
    assert_eq!(
        outside, 0,
        "{outside} heap operations outside solve() in 200 cycles"
    );
    // The documented figure for clarabel 0.11.1: one allocation and one free per solve().
    assert!(
        solves <= 2 * 200,
        "clarabel's solve(): {solves} heap operations in 200 solves"
    );
}

/// What clarabel's `solve()` costs on the heap per call (reported, and bounded so that a
/// clarabel upgrade that allocates more is noticed).
#[test]
fn clarabel_solve_makes_at_most_one_allocation_per_call() {
    let (mut osc, plant, reference) = constrained_setup();
    let mut tau = [0.0; 7];
    let state = plant.state().clone();
    osc.update(&reference, &state, &mut tau);
    let (mut ops, mut bytes) = (0, 0);
    for _ in 0..100 {
        osc.update_model(&reference, &state).unwrap();
        osc.assemble_qp(&reference, &state).unwrap();
        let ((), c) = count(|| {
            osc.solve_qp(&state, &mut tau);
        });
        ops += c.heap_operations();
        bytes += c.bytes;
    }
    println!(
        "clarabel solve(): {:.2} heap operations, {:.0} bytes requested per call",
        ops as f64 / 100.0,
        bytes as f64 / 100.0
    );
    assert!(ops <= 200, "{ops} heap operations in 100 solves");
}
