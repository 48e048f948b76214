//! Timing and accuracy of the ball tracker on the synthetic rig: a ball on a Lissajous path
//! 1–2 m from the cameras for 10 s at 60 Hz (tracking: search window), and 120 cold frames
//! (whole-image search). Prints the tracker's own per-pair compute time (mean, median, p99,
//! worst: criterion reports typical times only), the CPU time the tracking thread actually
//! got per pair (Linux `/proc/thread-self/schedstat`; OpenCV is limited to this one thread
//! so that the figure is the whole cost, and it does not count time spent waiting for a
//! core on a loaded machine), and the position error.
//!
//! Run: `cargo run --release --example 07_vision_tracking`.

use nalgebra::{Point3, Vector3};
use otg_servo::vision::{
    BallTracker, Camera, ColorModel, ColorModelParams, SceneParams, StereoFrame, StereoRig,
    StereoSource, SyntheticRig, TrackerConfig, Verdict,
};

/// CPU time this thread has run so far [ns], if the kernel reports it.
fn thread_cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

fn main() -> anyhow::Result<()> {
    opencv::core::set_num_threads(1)?;
    let params = SceneParams {
        noise_std: 8.0,
        seed: 17,
        ..SceneParams::default()
    };
    let mut rig = SyntheticRig::new(StereoRig::example(), params)?;
    let mut frame = StereoFrame::default();
    let sample = rig.ground_truth().position;
    rig.grab(&mut frame)?;
    let mask = rig.ball_mask(Camera::Left, &sample)?;
    let model = ColorModel::learn(&frame.left, &mask, ColorModelParams::default())?;
    let mut tracker = BallTracker::new(*rig.rig(), model, TrackerConfig::default())?;
    let centre = rig.rig().left.base_from_camera * Point3::new(0.1, 0.0, 1.5);

    println!(
        "| mode | pairs | valid | RMS error [mm] | wall mean [µs] | median [µs] | p99 [µs] | worst [µs] | CPU mean [µs] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for cold in [false, true] {
        let n = if cold { 120 } else { 600 };
        let (mut times, mut sq, mut valid) = (Vec::with_capacity(n), 0.0, 0);
        let mut cpu_ns = 0_u64;
        tracker.reset();
        for k in 0..n {
            let t = rig.next_capture_time();
            let p = centre
                + Vector3::new(
                    0.45 * (1.3 * t).sin(),
                    0.3 * (0.9 * t).cos(),
                    0.25 * (2.1 * t).sin(),
                );
            rig.set_ball_position(p);
            rig.grab(&mut frame)?;
            if cold {
                tracker.reset();
            }
            let before = thread_cpu_ns();
            let out = tracker.track(&frame)?;
            if let (Some(a), Some(b)) = (before, thread_cpu_ns()) {
                cpu_ns += b.saturating_sub(a);
            }
            if k > 0 || cold {
                times.push(out.compute_time_us);
            }
            if out.verdict == Verdict::Valid {
                valid += 1;
                sq += (out.measurement.position - p.coords).norm_squared();
            }
        }
        times.sort_by(f64::total_cmp);
        let pct = |q: f64| times[((times.len() - 1) as f64 * q) as usize];
        println!(
            "| {} | {n} | {valid} | {:.1} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} |",
            if cold {
                "cold (whole image)"
            } else {
                "tracking (window)"
            },
            (sq / valid.max(1) as f64).sqrt() * 1e3,
            times.iter().sum::<f64>() / times.len() as f64,
            pct(0.5),
            pct(0.99),
            pct(1.0),
            cpu_ns as f64 / n as f64 / 1e3
        );
    }
    Ok(())
}
