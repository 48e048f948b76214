#![cfg(feature = "vision")]
//! `[vision] occlusion = "scene"`: the robot's own links hide the ball from the cameras (rays
//! through the rapier scene), rendered as partial occlusions that reach the tracker. With the
//! flange as the tracked point the wrist hides the ball whenever tracking is good, which is why
//! the shipped scenarios keep the default (`"occluders"`).

mod servo_support;

use otg_servo::servo::OcclusionModel;

#[test]
fn the_scene_model_lets_the_robot_hide_the_ball() {
    let mut sc = servo_support::scenario("smoke");
    sc.faults.clear();
    sc.duration = 1.5;
    let (_, plain) = servo_support::run(&sc);
    sc.vision.occlusion = OcclusionModel::Scene;
    let (reports, scene) = servo_support::run(&sc);
    println!(
        "vision valid / invalid over {} s: occluders only {} / {}, scene {} / {}",
        sc.duration,
        plain.vision_valid,
        plain.vision_invalid,
        scene.vision_valid,
        scene.vision_invalid
    );
    // Without faults nothing hides the ball in the default model.
    assert_eq!(plain.vision_invalid, 0);
    // In the scene model the wrist hides it once the tool is on the ball.
    assert!(
        scene.vision_invalid >= 10,
        "{} invalid measurements",
        scene.vision_invalid
    );
    // The loop still holds its limits.
    assert_eq!(scene.workspace_violations, 0);
    assert!(scene.max_jerk_ratio <= 1.0 + 1e-9);
    assert_eq!(reports.len(), sc.cycles());
}

#[test]
fn the_occlusion_model_is_read_from_the_scenario_file() {
    let path = format!(
        "{}/examples/scenarios/smoke.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).expect("smoke.toml");
    assert_eq!(
        servo_support::scenario("smoke").vision.occlusion,
        OcclusionModel::Occluders
    );
    let dir = std::env::temp_dir().join(format!("otg_servo_occlusion_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let robots = format!("{}/robots", env!("CARGO_MANIFEST_DIR"));
    let fixed = text.replace("../../robots", &robots);
    for (value, expected) in [
        ("\"scene\"", Some(OcclusionModel::Scene)),
        ("\"walls\"", None),
    ] {
        let edited = fixed.replace("[vision]\n", &format!("[vision]\nocclusion = {value}\n"));
        assert_ne!(edited, fixed, "no [vision] table in smoke.toml");
        let file = dir.join("smoke.toml");
        std::fs::write(&file, edited).expect("write");
        match (otg_servo::servo::Scenario::load(&file), expected) {
            (Ok(sc), Some(model)) => assert_eq!(sc.vision.occlusion, model),
            (Err(e), None) => assert!(e.to_string().contains("occlusion"), "{e}"),
            (r, _) => panic!("occlusion = {value}: {:?}", r.map(|s| s.vision.occlusion)),
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
