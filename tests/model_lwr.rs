//! The project's KUKA LWR IV URDF: numbers from FACTS.md §4, a published gravity check, limits,
//! frames, inertials and collision primitives as the other modules will read them.

mod model_support;

use model_support::LWR;
use otg_servo::model::{
    Data, Geometry, JointKind, Model, forward_kinematics, frame_placement, generalized_gravity,
};

#[test]
fn gravity_at_the_reference_pose_matches_the_published_values() {
    let model = Model::from_urdf(LWR).unwrap();
    let mut d = Data::new(&model);
    let q = [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0];
    let g = generalized_gravity(&model, &mut d, &q).unwrap();
    let expected = [0.0, -28.94, -0.27, 11.85, -0.25, -0.01, 0.0];
    for (i, (a, b)) in g.iter().zip(expected).enumerate() {
        // The published figures have two decimals.
        assert!((a - b).abs() <= 0.006, "g[{i}] = {a}, expected ≈ {b}");
    }
}

#[test]
fn kinematics_limits_and_names_are_the_lwr_ones() {
    let model = Model::from_urdf(LWR).unwrap();
    assert_eq!(model.nv(), 7);
    assert_eq!(
        model.joint_names(),
        [
            "lwr_a1", "lwr_a2", "lwr_e1", "lwr_a3", "lwr_a4", "lwr_a5", "lwr_a6"
        ]
    );
    let deg = std::f64::consts::PI / 180.0;
    let pos = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 170.0];
    let vel = [110.0, 110.0, 128.0, 128.0, 204.0, 184.0, 184.0];
    let eff = [176.0, 176.0, 100.0, 100.0, 100.0, 38.0, 38.0];
    for (i, l) in model.joint_limits().iter().enumerate() {
        assert!((l.upper - pos[i] * deg).abs() < 1e-9 && (l.lower + pos[i] * deg).abs() < 1e-9);
        assert!((l.velocity - vel[i] * deg).abs() < 1e-9);
        assert_eq!(l.effort, eff[i]);
        assert_eq!(model.bodies()[i].joint.kind, JointKind::Revolute);
    }
    let flange = model.frame_id("lwr_flange").unwrap();
    assert_eq!(flange, model.last_link_frame());
    let mut d = Data::new(&model);
    forward_kinematics(&model, &mut d, &[0.0; 7]).unwrap();
    let x = frame_placement(&model, &d, flange);
    assert!((x.translation - nalgebra::Vector3::new(0.0, 0.0, 1.1785)).norm() < 1e-12);
    // y-axis joints at z = 0.3105, 0.7105, 1.1005 m.
    for (name, z) in [("lwr_a2", 0.3105), ("lwr_a3", 0.7105), ("lwr_a5", 1.1005)] {
        let x = frame_placement(&model, &d, model.frame_id(name).unwrap());
        assert!(
            (x.translation.z - z).abs() < 1e-12,
            "{name} at {}",
            x.translation.z
        );
    }
}

#[test]
fn inertials_and_collision_primitives_are_exposed() {
    let model = Model::from_urdf(LWR).unwrap();
    let total: f64 = model
        .links()
        .iter()
        .filter_map(|l| l.inertial.map(|i| i.mass))
        .sum();
    assert!((total - 13.6).abs() < 0.05, "total mass {total}");
    assert!((model.moving_mass() - (total - 1.2103)).abs() < 1e-12);
    let l1 = &model.links()[1];
    let i1 = l1.inertial.unwrap();
    assert_eq!(i1.mass, 2.3034);
    assert_eq!(i1.inertia[(1, 2)], 0.00319);
    for l in model.links().iter().take(8) {
        assert!(
            !l.collisions.is_empty(),
            "{} has no collision shape",
            l.name
        );
        for c in &l.collisions {
            match c.geometry {
                Geometry::Cylinder { radius, .. } | Geometry::Sphere { radius } => {
                    assert!(radius > 0.04 && radius <= 0.07)
                }
                ref g => panic!("unexpected primitive {g:?}"),
            }
        }
    }
}

#[test]
fn gravity_is_configurable() {
    let mut model = Model::from_urdf(LWR).unwrap();
    let q = [0.3, 0.6, -0.2, -1.2, 0.4, 0.8, 0.1];
    let mut d = Data::new(&model);
    let g1 = generalized_gravity(&model, &mut d, &q).unwrap().clone();
    model.set_gravity(nalgebra::Vector3::new(0.0, 0.0, -2.0 * 9.81));
    let g2 = generalized_gravity(&model, &mut d, &q).unwrap().clone();
    assert!((g2 - &g1 * 2.0).amax() < 1e-12);
    model.set_gravity(nalgebra::Vector3::zeros());
    assert_eq!(generalized_gravity(&model, &mut d, &q).unwrap().amax(), 0.0);
    // Along base x: A1 (about z) now carries a load at this pose.
    model.set_gravity(nalgebra::Vector3::new(9.81, 0.0, 0.0));
    assert!(generalized_gravity(&model, &mut d, &q).unwrap()[0].abs() > 1.0);
}
