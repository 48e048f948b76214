//! The vision stage in simulated time: the synthetic rig and the tracker behind a
//! [`DelayLine`], stepped by the control loop's clock. Deterministic: the same seed and the
//! same ball trajectory give bit-identical measurements at identical times.

use nalgebra::Point3;

use crate::Real;
use crate::vision::error::VisionError;
use crate::vision::handoff::DelayLine;
use crate::vision::measurement::TargetMeasurement;
use crate::vision::rig::SyntheticRig;
use crate::vision::source::{StereoFrame, StereoSource};
use crate::vision::tracker::BallTracker;

/// Simulated cameras + tracker, delivering each measurement at
/// `arrival time + processing latency` of its frame (arrival = capture + the rig's latency,
/// plus any injected latency fault).
#[derive(Debug)]
pub struct SimulatedVision {
    rig: SyntheticRig,
    tracker: BallTracker,
    line: DelayLine<TargetMeasurement>,
    frame: StereoFrame,
    processing_latency: Real,
}

impl SimulatedVision {
    /// Wraps `rig` and `tracker`; `processing_latency` [s] is the simulated tracker run time
    /// (e.g. 0.005).
    ///
    /// # Errors
    /// A negative or non-finite latency.
    pub fn new(
        rig: SyntheticRig,
        tracker: BallTracker,
        processing_latency: Real,
    ) -> Result<Self, VisionError> {
        if !(processing_latency.is_finite() && processing_latency >= 0.0) {
            return Err(VisionError::InvalidParameter {
                field: "processing_latency",
                value: processing_latency,
                reason: "must be finite and non-negative",
            });
        }
        Ok(Self {
            rig,
            tracker,
            line: DelayLine::new(64),
            frame: StereoFrame::default(),
            processing_latency,
        })
    }

    /// The rig, e.g. to [`inject`](SyntheticRig::inject) a fault into the next frame.
    pub fn rig_mut(&mut self) -> &mut SyntheticRig {
        &mut self.rig
    }

    /// The rig.
    pub fn rig(&self) -> &SyntheticRig {
        &self.rig
    }

    /// Advances to control time `now` [s] with the ball at `ball` [m, base frame]: renders
    /// and tracks every frame whose capture time is ≤ `now` (the ball where it is now; call
    /// every cycle so that frames see the ball at their capture time), then returns the newest
    /// measurement that became available by `now`, if a new one did.
    ///
    /// Rendering and tracking allocate; call it from the simulation, not from a real-time
    /// thread. Between frames it only polls the delay line.
    ///
    /// # Errors
    /// A rendering failure (tracking failures become invalid measurements).
    pub fn step(
        &mut self,
        now: Real,
        ball: Point3<Real>,
    ) -> Result<Option<TargetMeasurement>, VisionError> {
        while self.rig.next_capture_time() <= now {
            self.rig.set_ball_position(ball);
            self.rig.grab(&mut self.frame)?;
            let measurement = self.tracker.track_or_invalid(&self.frame).measurement;
            let available = self.frame.arrival_time + self.processing_latency;
            // The line holds 64 frames (≈ 1 s at 60 Hz); a full line means the caller stopped
            // polling, and the oldest news is the least useful: drop this one.
            let _ = self.line.push(available, measurement);
        }
        Ok(self.line.poll(now))
    }
}
