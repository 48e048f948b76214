//! The plant's hot calls other than the simulation step itself do not touch the heap:
//! `measurement`, `command`, `set_ball_pose`, `set_occluder_pose`, `line_of_sight`.
//! (`RapierPlant::step` runs rapier, which allocates; the figure is printed here and by the
//! `08_plant_step_timing` example. A hardware interface has no such step.)
//!
//! A counting global allocator counts heap operations made on the current thread while a
//! thread-local flag is set (tests run on several threads).

mod alloc_support;
use alloc_support::heap_operations;

use nalgebra::{Isometry3, Point3, SVector, Translation3, UnitQuaternion};
use otg_servo::model::Model;
use otg_servo::plant::{Plant, RapierConfig, RapierPlant};
use rapier3d_f64::prelude::SharedShape;

type V7 = SVector<f64, 7>;

fn at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::identity())
}

#[test]
fn hot_calls_do_not_allocate() {
    let model = match Model::from_urdf(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/kuka_lwr4/kuka_lwr4.urdf"
    )) {
        Ok(m) => m,
        Err(e) => panic!("model: {e}"),
    };
    let q0 = V7::from_column_slice(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]);
    let mut p = match RapierPlant::<7>::new(&model, RapierConfig::default(), &q0, &V7::zeros()) {
        Ok(p) => p,
        Err(e) => panic!("plant: {e}"),
    };
    if let Err(e) = p.set_ball(0.04, &at(0.5, 0.0, 0.8)) {
        panic!("ball: {e}");
    }
    let id = match p.add_occluder(SharedShape::cuboid(0.05, 0.08, 0.08), &at(1.4, 0.0, 1.0)) {
        Ok(id) => id,
        Err(e) => panic!("occluder: {e}"),
    };
    if let Err(e) = p.add_obstacle(SharedShape::ball(0.1), &at(0.8, 0.5, 0.3)) {
        panic!("obstacle: {e}");
    }
    // Warm up (the first steps size rapier's buffers).
    for _ in 0..5 {
        p.step();
    }
    let camera = Point3::new(1.5, 0.0, 1.0);
    let ball = Point3::new(0.5, 0.0, 0.8);
    let mut sink = 0.0;
    let n = heap_operations(|| {
        for k in 0..100 {
            let m = p.measurement();
            sink += m.q[0];
            let tau = V7::repeat(0.01 * k as f64);
            let _ = p.command(&tau);
            let _ = p.set_ball_pose(&at(0.5, 0.001 * k as f64, 0.8));
            let _ = p.set_occluder_pose(id, &at(1.4, 0.002 * k as f64, 1.0));
            let _ = p.line_of_sight(&camera, &ball);
        }
    });
    assert_eq!(n, 0, "{n} heap operations in the hot calls");
    let per_step = heap_operations(|| {
        for _ in 0..10 {
            p.step();
        }
    }) as f64
        / 10.0;
    println!("RapierPlant::step: {per_step:.0} heap operations per step (rapier internals)");
    assert!(sink.is_finite());
}
