//! Properties of the small pure functions (proptest; cases from
//! `OTG_SERVO_VISION_PROPTEST_CASES`, default 256): undistortion inverts distortion over
//! realistic lenses, projection and DLT triangulation are inverse, the rigid fit is exact on
//! exact data, and the velocity filter is exact on uniform motion.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use otg_servo::vision::{LowPassVelocity, StereoRig, fit_rigid_transform};
use proptest::prelude::*;

fn config() -> ProptestConfig {
    let cases = std::env::var("OTG_SERVO_VISION_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256);
    ProptestConfig::with_cases(cases)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn undistort_inverts_distort(
        k1 in -0.3..0.3_f64, k2 in -0.1..0.1_f64, p1 in -0.002..0.002_f64, p2 in -0.002..0.002_f64,
        k3 in -0.02..0.02_f64, x in -0.4..0.4_f64, y in -0.3..0.3_f64, z in 1.0..2.0_f64,
    ) {
        let mut cam = StereoRig::example().left;
        cam.distortion = [k1, k2, p1, p2, k3];
        let p = cam.base_from_camera * Point3::new(x * z, y * z, z);
        let distorted = cam.project(&p).unwrap_or([f64::NAN; 2]);
        let ideal = cam.project_ideal(&p).unwrap_or([f64::NAN; 2]);
        let back = cam.undistort_pixel(distorted);
        prop_assert!((back[0] - ideal[0]).abs() < 1e-4 && (back[1] - ideal[1]).abs() < 1e-4,
            "{back:?} vs {ideal:?}");
    }

    #[test]
    fn triangulation_inverts_projection(x in -0.5..0.5_f64, y in -0.4..0.4_f64, z in 0.5..3.0_f64) {
        let rig = StereoRig::example();
        let p = rig.left.base_from_camera * Point3::new(x, y, z);
        let l = rig.left.project_ideal(&p).unwrap_or([f64::NAN; 2]);
        let r = rig.right.project_ideal(&p).unwrap_or([f64::NAN; 2]);
        let back = rig.triangulate_dlt(l, r).unwrap_or(Point3::origin());
        prop_assert!((back - p).norm() < 1e-8, "{back:?} vs {p:?}");
    }

    #[test]
    fn rigid_fit_is_exact_on_exact_data(
        ax in -1.0..1.0_f64, ay in -1.0..1.0_f64, az in -1.0..1.0_f64, angle in 0.0..3.1_f64,
        tx in -2.0..2.0_f64, ty in -2.0..2.0_f64, tz in -2.0..2.0_f64,
        pts in proptest::collection::vec((-1.0..1.0_f64, -1.0..1.0_f64, -1.0..1.0_f64), 4..12),
    ) {
        let axis = Vector3::new(ax, ay, az);
        prop_assume!(axis.norm() > 1e-3);
        let truth = Isometry3::from_parts(
            Translation3::new(tx, ty, tz),
            UnitQuaternion::from_scaled_axis(axis.normalize() * angle),
        );
        let robot: Vec<_> = pts.iter().map(|&(x, y, z)| Point3::new(x, y, z)).collect();
        let vision: Vec<_> = robot.iter().map(|r| truth.inverse_transform_point(r)).collect();
        match fit_rigid_transform(&vision, &robot) {
            Ok(fit) => {
                prop_assert!(fit.max_residual < 1e-8, "{fit:?}");
                prop_assert!(fit.transform.rotation.angle_to(&truth.rotation) < 1e-6);
            }
            // Random points can be (nearly) collinear only with vanishing probability; the
            // error must then name the cause.
            Err(e) => prop_assert!(e.to_string().contains("collinear"), "{e}"),
        }
    }

    #[test]
    fn low_pass_velocity_is_exact_on_uniform_motion(
        vx in -2.0..2.0_f64, vy in -2.0..2.0_f64, vz in -2.0..2.0_f64, alpha in 0.0..0.99_f64,
    ) {
        let v = Vector3::new(vx, vy, vz);
        let mut f = LowPassVelocity::new(alpha, 0.1);
        let mut est = Vector3::zeros();
        for k in 0..5 {
            let t = f64::from(k) / 60.0;
            est = f.update(t, Vector3::new(0.3, -0.2, 1.0) + v * t);
        }
        prop_assert!((est - v).norm() < 1e-9, "{est:?} vs {v:?}");
    }
}
