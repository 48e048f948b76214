//! Worst-case timing of `Osc::update` over ≥ 10 000 consecutive closed-loop cycles on the exact
//! plant (criterion gives typical times only; this gives mean / p50 / p99 / max), with the
//! split of the cycles over the QP's solution paths (equality-free fast path, warm active-set
//! step, clarabel) and the timing per path.
//!
//! `cargo run --release --example 06_osc_timing [-- cycles [clarabel]]` (`clarabel`: every
//! cycle through clarabel, the previous behaviour, for a side-by-side run)

use std::time::Instant;

use anyhow::Context;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use otg_servo::limits::collision::{Obstacle, SelfCollision};
use otg_servo::model::{Data, Model, forward_kinematics, frame_placement};
use otg_servo::osc::{Osc, OscConfig, QpMethod, QpPath, Workspace};
use otg_servo::otg::CartesianReference;
use otg_servo::plant::ExactPlant;

const LWR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/kuka_lwr4/kuka_lwr4.urdf"
);
const Q0: [f64; 7] = [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0];

fn main() -> anyhow::Result<()> {
    let cycles: usize = match std::env::args().nth(1) {
        Some(s) => s.parse().context("cycles must be a number")?,
        None => 10_000,
    };
    let clarabel_only = std::env::args().nth(2).as_deref() == Some("clarabel");
    let model = Model::from_urdf(LWR)?;
    let mut d = Data::new(&model);
    forward_kinematics(&model, &mut d, &Q0)?;
    let x0 = frame_placement(&model, &d, model.frame_id("lwr_flange")?);
    let centre = Isometry3::from_parts(
        Translation3::from(x0.translation),
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(
            x0.rotation,
        )),
    );
    println!(
        "{:<34} {:>9} {:>9} {:>9} {:>9} {:>7} {:>6} {:>9} {:>7} {:>7} {:>7}",
        "scenario",
        "mean µs",
        "p50 µs",
        "p99 µs",
        "max µs",
        ">500µs",
        "iters",
        "fallbacks",
        "fast %",
        "aset %",
        "clar %"
    );
    let mut per_path = Vec::new();
    for scenario in [
        "free (torque + joint rows)",
        "constrained (+ws, +collision)",
    ] {
        let mut config = OscConfig::new("lwr_flange");
        config.posture.posture = Q0.to_vec();
        config.collision.excluded_link_pairs = vec![("lwr_link_5".into(), "lwr_link_7".into())];
        if scenario.starts_with("free") {
            config.collision.self_collision = SelfCollision::Off;
        } else {
            // A face of the workspace box 2 cm beyond the circle, an obstacle 10 cm from it.
            let c = centre.translation.vector;
            config.workspace = Some(Workspace::cuboid(
                c - Vector3::new(0.3, 0.3, 0.12),
                c + Vector3::new(0.3, 0.07, 0.3),
            ));
            config.collision.obstacles = vec![Obstacle::ball(
                "ball",
                c + Vector3::new(0.0, -0.15, -0.05),
                0.05,
            )];
        }
        if clarabel_only {
            config.solver.method = QpMethod::Clarabel;
        }
        let mut osc = Osc::new(&model, config)?;
        let mut plant = ExactPlant::new(&model, &Q0, &[0.0; 7])?;
        let mut tau = [0.0; 7];
        let mut times = Vec::with_capacity(cycles);
        // Times per path: fast, active set, clarabel.
        let mut by_path: [Vec<f64>; 3] = Default::default();
        let (mut iters, mut fallbacks) = (0u64, 0usize);
        for k in 0..cycles {
            let t = k as f64 * 1e-3;
            let r = circle(&centre, t);
            let start = Instant::now();
            let status = osc.update(&r, plant.state(), &mut tau);
            let us = start.elapsed().as_secs_f64() * 1e6;
            times.push(us);
            match osc.report().path {
                QpPath::Unconstrained => by_path[0].push(us),
                QpPath::ActiveSet => by_path[1].push(us),
                QpPath::Clarabel => by_path[2].push(us),
                QpPath::NotSolved => {}
            }
            iters += u64::from(osc.report().iterations);
            fallbacks += usize::from(!status.is_solved());
            plant.step(&tau, 1e-3)?;
        }
        let mean = times.iter().sum::<f64>() / cycles as f64;
        times.sort_by(f64::total_cmp);
        let pct = |p: f64| times[((cycles as f64 - 1.0) * p).round() as usize];
        let share = |v: &Vec<f64>| 100.0 * v.len() as f64 / cycles as f64;
        println!(
            "{:<34} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>7} {:>6.2} {:>9} {:>7.2} {:>7.2} {:>7.2}",
            scenario,
            mean,
            pct(0.5),
            pct(0.99),
            times[cycles - 1],
            times.iter().filter(|&&t| t > 500.0).count(),
            iters as f64 / cycles as f64,
            fallbacks,
            share(&by_path[0]),
            share(&by_path[1]),
            share(&by_path[2]),
        );
        per_path.push((scenario, by_path));
    }
    println!();
    println!(
        "{:<34} {:<12} {:>7} {:>9} {:>9} {:>9} {:>9}",
        "per path", "path", "cycles", "mean µs", "p50 µs", "p99 µs", "max µs"
    );
    for (scenario, by_path) in &mut per_path {
        for (name, v) in ["fast", "active set", "clarabel"]
            .iter()
            .zip(by_path.iter_mut())
        {
            if v.is_empty() {
                continue;
            }
            v.sort_by(f64::total_cmp);
            let n = v.len();
            let pct = |p: f64| v[((n as f64 - 1.0) * p).round() as usize];
            println!(
                "{:<34} {:<12} {:>7} {:>9.1} {:>9.1} {:>9.1} {:>9.1}",
                scenario,
                name,
                n,
                v.iter().sum::<f64>() / n as f64,
                pct(0.5),
                pct(0.99),
                v[n - 1]
            );
        }
    }
    Ok(())
}

/// A 5 cm circle in the y-z plane at 0.5 Hz, entered with a smooth rate ramp over 1 s.
fn circle(centre: &Isometry3<f64>, t: f64) -> CartesianReference {
    let (radius, omega, ramp) = (0.05, std::f64::consts::PI, 1.0);
    let (s, s_dot, integral) = if t >= ramp {
        (1.0, 0.0, ramp / 2.0 + (t - ramp))
    } else {
        let u = t / ramp;
        (
            u * u * u * (10.0 - 15.0 * u + 6.0 * u * u),
            30.0 * u * u * (1.0 - u) * (1.0 - u) / ramp,
            ramp * u.powi(4) * (2.5 - 3.0 * u + u * u),
        )
    };
    let (phi, phi_dot, phi_ddot) = (omega * integral, omega * s, omega * s_dot);
    let (sn, cs) = phi.sin_cos();
    let tangent = Vector3::new(0.0, cs, -sn);
    let inward = Vector3::new(0.0, sn, cs);
    let p = centre.translation.vector + radius * Vector3::new(0.0, sn, cs - 1.0);
    CartesianReference {
        time: t,
        pose: Isometry3::from_parts(Translation3::from(p), centre.rotation),
        linear_velocity: radius * phi_dot * tangent,
        angular_velocity: Vector3::zeros(),
        linear_acceleration: radius * (phi_ddot * tangent - phi_dot * phi_dot * inward),
        angular_acceleration: Vector3::zeros(),
    }
}
