//! The vision thread: grab → track → publish, outside the 1 kHz loop.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;

use crate::vision::error::VisionError;
use crate::vision::handoff::MailboxWriter;
use crate::vision::measurement::TargetMeasurement;
use crate::vision::source::{Grab, StereoFrame, StereoSource};
use crate::vision::tracker::BallTracker;

/// Runs `tracker` on frames from `source` in a new thread, publishing every measurement
/// (valid or not) to `writer`, until `stop` is set or the source ends. Returns the number of
/// frames processed. The control loop reads the matching `MailboxReader` without blocking.
pub fn spawn_tracker<S>(
    mut source: S,
    mut tracker: BallTracker,
    mut writer: MailboxWriter<Option<TargetMeasurement>>,
    stop: Arc<AtomicBool>,
) -> JoinHandle<Result<u64, VisionError>>
where
    S: StereoSource + Send + 'static,
{
    std::thread::spawn(move || {
        let mut frame = StereoFrame::default();
        let mut count = 0;
        while !stop.load(Ordering::Relaxed) {
            if source.grab(&mut frame)? == Grab::EndOfStream {
                break;
            }
            writer.publish(Some(tracker.track_or_invalid(&frame).measurement));
            count += 1;
        }
        Ok(count)
    })
}
