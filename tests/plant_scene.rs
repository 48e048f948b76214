//! The plant's scene: the kinematic ball, obstacles the robot collides with, occluders and the
//! line-of-sight query.

use nalgebra::{Isometry3, Point3, SVector, Translation3};
use otg_servo::model::{Data, Model, generalized_gravity};
use otg_servo::plant::{
    BallContact, JointStops, OccluderId, Plant, RapierConfig, RapierPlant, Sight, StepStatus,
};
use rapier3d_f64::prelude::SharedShape;

const LWR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/kuka_lwr4/kuka_lwr4.urdf"
);

type V7 = SVector<f64, 7>;

fn lwr() -> Model {
    match Model::from_urdf(LWR) {
        Ok(m) => m,
        Err(e) => panic!("cannot load {LWR}: {e}"),
    }
}

fn plant(model: &Model, config: RapierConfig<7>, q0: &V7) -> RapierPlant<7> {
    match RapierPlant::<7>::new(model, config, q0, &V7::zeros()) {
        Ok(p) => p,
        Err(e) => panic!("cannot build the plant: {e}"),
    }
}

fn at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        nalgebra::UnitQuaternion::identity(),
    )
}

#[test]
fn the_ball_follows_its_poses_and_a_sensor_ball_does_not_push_the_robot() {
    let model = lwr();
    let mut data = Data::new(&model);
    let q0 = V7::zeros();
    let mut p = plant(&model, RapierConfig::default(), &q0);
    // The ball starts inside the upright arm's forearm and moves along x.
    if let Err(e) = p.set_ball(0.04, &at(0.0, 0.0, 0.9)) {
        panic!("ball: {e}");
    }
    for k in 1..=200 {
        let target = at(0.001 * k as f64, 0.0, 0.9);
        assert!(p.set_ball_pose(&target));
        let g = match generalized_gravity(&model, &mut data, p.measurement().q.as_slice()) {
            Ok(g) => V7::from_column_slice(g.as_slice()),
            Err(e) => panic!("gravity: {e}"),
        };
        p.command(&g);
        assert_eq!(p.step(), StepStatus::Ok);
        let pose = p.ball_pose().map(|b| b.translation.vector);
        let err = pose.map(|b| (b - target.translation.vector).norm());
        assert!(err.is_some_and(|e| e < 1e-12), "step {k}: ball at {pose:?}");
    }
    let drift = (p.measurement().q - q0).amax();
    assert!(
        drift < 1e-6,
        "a sensor ball moved the robot by {drift:e} rad"
    );
    assert!(
        !p.set_ball_pose(&at(f64::NAN, 0.0, 0.0)),
        "NaN pose refused"
    );
}

#[test]
fn a_solid_ball_pushes_the_robot() {
    let model = lwr();
    let mut data = Data::new(&model);
    let q0 = V7::zeros();
    let config = RapierConfig::<7> {
        ball_contact: BallContact::Solid,
        ..RapierConfig::default()
    };
    let mut p = plant(&model, config, &q0);
    if let Err(e) = p.set_ball(0.05, &at(0.3, 0.0, 0.9)) {
        panic!("ball: {e}");
    }
    // Sweep the ball through the forearm along −x at 0.5 m/s.
    for k in 1..=600 {
        assert!(p.set_ball_pose(&at(0.3 - 0.0005 * k as f64, 0.0, 0.9)));
        let g = match generalized_gravity(&model, &mut data, p.measurement().q.as_slice()) {
            Ok(g) => V7::from_column_slice(g.as_slice()),
            Err(e) => panic!("gravity: {e}"),
        };
        p.command(&g);
        assert_eq!(p.step(), StepStatus::Ok);
    }
    let moved = (p.measurement().q - q0).amax();
    println!("solid ball sweep: robot moved by {moved:.3} rad");
    assert!(
        moved > 1e-2,
        "the solid ball did not push the arm ({moved:e} rad)"
    );
}

#[test]
fn the_robot_collides_with_an_obstacle() {
    // The arm falls (zero torque, no stops) towards −x onto a low table beside it: contacts
    // appear, the arm comes to rest on it, and no link sinks into it. Without the table the wrist
    // falls below the base (checked first).
    let model = lwr();
    let q0 = V7::from_column_slice(&[0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let config = RapierConfig::<7> {
        joint_stops: JointStops::None,
        ..RapierConfig::default()
    };
    let lowest_wrist = |p: &mut RapierPlant<7>| {
        let mut lowest = f64::INFINITY;
        for _ in 0..1500 {
            assert_eq!(p.step(), StepStatus::Ok);
            if let Some(pose) = p.body_pose(5) {
                lowest = lowest.min(pose.translation.vector.z);
            }
        }
        lowest
    };
    let mut free = plant(&model, config, &q0);
    let free_low = lowest_wrist(&mut free);
    let mut p = plant(&model, config, &q0);
    // Top face at z = 0.2 m, spanning x ∈ [−1.4, −0.2] m.
    let top = 0.2;
    let table = SharedShape::cuboid(0.6, 0.6, 0.1);
    if let Err(e) = p.add_obstacle(table, &at(-0.8, 0.0, top - 0.1)) {
        panic!("obstacle: {e}");
    }
    let low = lowest_wrist(&mut p);
    let contacts = p.obstacle_contacts();
    let speed = p.measurement().v.amax();
    println!(
        "obstacle: wrist (A5) lowest at {low:.3} m with the table (top {top} m), {free_low:.3} m without; {contacts} contact pairs at the end, max |q̇| {speed:.3} rad/s"
    );
    assert!(
        free_low < 0.0,
        "without the table the wrist falls low ({free_low})"
    );
    assert!(contacts > 0, "no contact with the table");
    // The wrist sphere (radius 0.07 m) rests on the top: allow 2 cm of contact softness.
    assert!(low > top + 0.07 - 0.02, "wrist went into the table: {low}");
    assert!(speed < 0.5, "the arm did not come to rest ({speed} rad/s)");
}

#[test]
fn occluders_block_the_line_of_sight() {
    let model = lwr();
    let mut p = plant(&model, RapierConfig::default(), &V7::zeros());
    let camera = Point3::new(1.5, 0.0, 1.0);
    let ball = Point3::new(0.6, 0.5, 0.6);
    assert_eq!(p.line_of_sight(&camera, &ball), Sight::Clear);
    // A hand-sized box 10 cm in front of the camera, then moved away.
    let hand = SharedShape::cuboid(0.05, 0.08, 0.08);
    let id = match p.add_occluder(hand, &at(1.4, 0.05, 0.98)) {
        Ok(id) => id,
        Err(e) => panic!("occluder: {e}"),
    };
    match p.line_of_sight(&camera, &ball) {
        Sight::Occluder { id: hit, distance } => {
            assert_eq!(hit, OccluderId(0));
            assert!(distance > 0.0 && distance < 0.2, "distance {distance}");
        }
        other => panic!("expected the occluder, got {other:?}"),
    }
    // A hand over the lens: the camera is inside the occluder.
    assert!(p.set_occluder_pose(id, &at(1.5, 0.0, 1.0)));
    match p.line_of_sight(&camera, &ball) {
        Sight::Occluder { distance, .. } => assert_eq!(distance, 0.0),
        other => panic!("expected the covering occluder, got {other:?}"),
    }
    assert!(p.set_occluder_pose(id, &at(1.4, 2.0, 0.98)));
    assert_eq!(p.line_of_sight(&camera, &ball), Sight::Clear);
    assert!(!p.set_occluder_pose(OccluderId(7), &at(0.0, 0.0, 0.0)));
    // The upright arm (a 0.07 m radius column on the z axis) hides a point behind it.
    let behind = Point3::new(-1.0, 0.0, 0.8);
    match p.line_of_sight(&camera, &behind) {
        Sight::Robot { distance } => assert!((distance - 1.5).abs() < 0.1, "distance {distance}"),
        other => panic!("expected the robot, got {other:?}"),
    }
    // An obstacle in between.
    if let Err(e) = p.add_obstacle(SharedShape::ball(0.1), &at(1.0, 0.25, 0.8)) {
        panic!("obstacle: {e}");
    }
    assert!(matches!(
        p.line_of_sight(&camera, &ball),
        Sight::Obstacle { .. }
    ));
}

#[test]
fn scene_errors_name_the_object() {
    let model = lwr();
    let mut p = plant(&model, RapierConfig::default(), &V7::zeros());
    assert!(p.set_ball(-1.0, &at(0.0, 0.0, 1.0)).is_err());
    assert!(
        p.add_obstacle(SharedShape::ball(0.1), &at(f64::NAN, 0.0, 0.0))
            .is_err()
    );
    assert!(!p.set_ball_pose(&at(0.0, 0.0, 1.0)), "no ball yet");
}
