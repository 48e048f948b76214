//! Closed loop on the exact plant against every limit kind: joint position limits, an obstacle,
//! the end-effector workspace.

mod osc_support;

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use osc_support::{DT, Q0, config, lwr, run, tool_pose, tool_position};
use otg_servo::limits::collision::{Obstacle, SelfCollision};
use otg_servo::osc::{Osc, QpPath, Workspace};
use otg_servo::otg::CartesianReference;

/// The start pose rotated about the base z axis by `angle` [rad] (moved at a constant rate).
fn swing(start: Isometry3<f64>, rate: f64, t: f64, max: f64) -> CartesianReference {
    let (angle, w) = if rate * t < max {
        (rate * t, rate)
    } else {
        (max, 0.0)
    };
    let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle);
    let pose = Isometry3::from_parts(
        (rot * start.translation.vector).into(),
        rot * start.rotation,
    );
    let omega = Vector3::new(0.0, 0.0, w);
    CartesianReference {
        time: t,
        pose,
        linear_velocity: omega.cross(&pose.translation.vector),
        angular_velocity: omega,
        linear_acceleration: omega.cross(&omega.cross(&pose.translation.vector)),
        angular_acceleration: Vector3::zeros(),
    }
}

#[test]
fn driving_a_joint_toward_its_limit_stops_it_inside() {
    let model = lwr();
    let mut cfg = config();
    cfg.collision.self_collision = SelfCollision::Off;
    let margin = cfg.joint_limits.position_margin;
    let mut osc = Osc::new(&model, cfg).unwrap();
    let start = tool_pose(&model, &Q0);
    // Swinging the tool 4 rad around the base drives A1 through its +170° limit.
    let r = run(&mut osc, &Q0, 6000, |t| swing(start, 1.0, t, 4.0));
    let upper = model.joint_limits()[0].upper;
    let q1_max = r.states.iter().map(|s| s.q[0]).fold(f64::MIN, f64::max);
    let v1_end = r.states.last().unwrap().v[0];
    println!(
        "A1: max {q1_max:.4} rad, limit {upper:.4}, limit − margin {:.4}, final v {v1_end:.2e}, fallbacks {}, paths % (fast, active set, clarabel) {:.1?}",
        upper - margin,
        r.fallbacks,
        r.path_shares()
    );
    assert!(q1_max < upper, "A1 passed its limit: {q1_max} ≥ {upper}");
    assert!(
        q1_max > upper - 3.0 * margin,
        "A1 never approached its limit: the test is vacuous"
    );
    assert!(
        v1_end.abs() < 5e-3,
        "A1 still moving at the end: {v1_end} rad/s"
    );
    assert!(r.max_torque_ratio <= 1.0 + 1e-9);
    assert_eq!(r.fallbacks, 0);
}

#[test]
fn driving_the_tool_into_an_obstacle_keeps_the_safety_distance() {
    let model = lwr();
    let start = tool_pose(&model, &Q0);
    let centre = start.translation.vector + Vector3::new(0.0, 0.25, 0.0);
    let mut cfg = config();
    cfg.collision.obstacles = vec![Obstacle::ball("ball", centre, 0.05)];
    let safety = cfg.collision.safety_distance;
    let mut osc = Osc::new(&model, cfg).unwrap();
    // The reference goes straight through the ball's centre.
    let mut goal = start;
    goal.translation.vector = centre + Vector3::new(0.0, 0.1, 0.0);
    let mut min_distance = f64::INFINITY;
    let model_c = model.clone();
    let mut plant = otg_servo::plant::ExactPlant::new(&model_c, &Q0, &[0.0; 7]).unwrap();
    let mut tau = [0.0; 7];
    let mut fallbacks = 0;
    let mut paths = [0usize; 3];
    for k in 0..4000 {
        let t = k as f64 * DT;
        // Approach at ≤ 0.2 m/s along a straight line.
        let s = (0.2 * t / 0.35).min(1.0);
        let mut p = start;
        p.translation.vector = start.translation.vector.lerp(&goal.translation.vector, s);
        let status = osc.update(&CartesianReference::at_rest(t, p), plant.state(), &mut tau);
        fallbacks += usize::from(!status.is_solved());
        match osc.report().path {
            QpPath::Unconstrained => paths[0] += 1,
            QpPath::ActiveSet => paths[1] += 1,
            QpPath::Clarabel => paths[2] += 1,
            QpPath::NotSolved => {}
        }
        min_distance = min_distance.min(osc.report().min_distance);
        plant.step(&tau, DT).unwrap();
    }
    // The distance from the tool to the ball, recomputed independently from the final state.
    let tool_to_centre = (tool_position(&model, plant.state().q.as_slice()) - centre).norm();
    println!(
        "obstacle: min pair distance {min_distance:.4} m (safety {safety}), final flange-centre {tool_to_centre:.4} m, fallbacks {fallbacks}, paths (fast, active set, clarabel) {paths:?} of 4000"
    );
    assert!(
        min_distance >= safety - 1e-3,
        "distance {min_distance} < safety {safety}"
    );
    assert!(
        min_distance < safety + 0.02,
        "the dampers never acted: the test is vacuous"
    );
    assert!(tool_to_centre > 0.05, "the flange is inside the ball");
    assert_eq!(fallbacks, 0);
}

#[test]
fn a_target_outside_the_workspace_keeps_the_tool_inside() {
    let model = lwr();
    let start = tool_pose(&model, &Q0);
    let c = start.translation.vector;
    let ws = Workspace::cuboid(
        c - Vector3::new(0.3, 0.3, 0.3),
        c + Vector3::new(0.08, 0.3, 0.3),
    );
    let mut cfg = config();
    cfg.workspace = Some(ws.clone());
    let mut osc = Osc::new(&model, cfg).unwrap();
    let mut goal = start;
    goal.translation.vector += Vector3::new(0.25, 0.0, 0.0);
    let r = run(&mut osc, &Q0, 3000, |t| {
        CartesianReference::at_rest(t, goal)
    });
    let worst = r
        .positions
        .iter()
        .map(|p| ws.depth(p))
        .fold(f64::INFINITY, f64::min);
    let last = r.positions.last().unwrap();
    println!(
        "workspace: deepest excursion {:.2e} m outside, final x − face {:.2e} m, fallbacks {}, paths % (fast, active set, clarabel) {:.1?}",
        -worst,
        last.x - (c.x + 0.08),
        r.fallbacks,
        r.path_shares()
    );
    assert!(worst > -1e-4, "the tool left the workspace by {} m", -worst);
    assert!(
        last.x > c.x + 0.07,
        "the tool never reached the face: the test is vacuous"
    );
    assert_eq!(r.fallbacks, 0);
}

/// The supervisor's workspace (parry box or polytope, `limits::workspace`) gives the
/// controller the same half-spaces as `Workspace::cuboid`: equal depth at points inside and
/// outside, for the box and for the cube given as a polytope of its 8 corners.
#[test]
fn the_supervisors_workspace_gives_the_same_constraint() {
    use otg_servo::limits::workspace::Workspace as Geometry;
    let (lo, hi) = ([-0.4, -0.3, 0.1], [0.5, 0.35, 0.9]);
    let reference = Workspace::cuboid(Vector3::from(lo), Vector3::from(hi));
    let cube = Geometry::new_box(lo, hi).unwrap();
    let mut corners = Vec::new();
    for k in 0..8 {
        let pick = |axis: usize| {
            if k >> axis & 1 == 1 {
                hi[axis]
            } else {
                lo[axis]
            }
        };
        corners.push([pick(0), pick(1), pick(2)]);
    }
    let hull = Geometry::new_polytope(&corners).unwrap();
    for geometry in [cube, hull] {
        let ws = Workspace::from_limits(&geometry);
        assert_eq!(ws.half_spaces.len(), 6);
        for i in 0..125 {
            let u = |d: usize| (i / 5usize.pow(d as u32) % 5) as f64 / 4.0;
            let p = Vector3::new(-0.6 + 1.3 * u(0), -0.5 + 1.0 * u(1), -0.1 + 1.2 * u(2));
            let (a, b) = (ws.depth(&p), reference.depth(&p));
            assert!((a - b).abs() < 1e-9, "at {p:?}: depth {a} vs cuboid {b}");
        }
    }
}
