//! Timestamped stereo image pairs and the sources that deliver them.

use opencv::core::Mat;

use crate::Real;
use crate::vision::error::VisionError;

/// One stereo image pair. Buffers are reused from frame to frame by [`StereoSource::grab`].
#[derive(Debug, Default)]
pub struct StereoFrame {
    /// Frame counter of the source.
    pub sequence: u64,
    /// Capture time of the pair, on the control clock [s].
    pub capture_time: Real,
    /// Time the pair reached the tracker, on the control clock [s]; the tracker rejects pairs
    /// older than its `max_age` at arrival.
    pub arrival_time: Real,
    /// Left image, 8-bit BGR (empty when the camera delivered nothing).
    pub left: Mat,
    /// Right image, 8-bit BGR (empty when the camera delivered nothing).
    pub right: Mat,
}

impl StereoFrame {
    /// A frame holding two BGR images captured and delivered at `time` [s].
    pub fn from_images(sequence: u64, time: Real, left: Mat, right: Mat) -> Self {
        Self {
            sequence,
            capture_time: time,
            arrival_time: time,
            left,
            right,
        }
    }
}

/// What [`StereoSource::grab`] produced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grab {
    /// `frame` holds a new pair (either image may still be empty: a dropped frame).
    Frame,
    /// The source has no more frames.
    EndOfStream,
}

/// Anything that delivers timestamped stereo pairs: the [`SyntheticRig`](crate::vision::SyntheticRig),
/// real cameras (`camera` feature), recorded files.
pub trait StereoSource {
    /// Fills `frame` with the next pair, reusing its buffers.
    ///
    /// # Errors
    /// The device or renderer failed (not: a bad image, which the tracker reports).
    fn grab(&mut self, frame: &mut StereoFrame) -> Result<Grab, VisionError>;
}
