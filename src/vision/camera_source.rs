//! Real cameras over OpenCV `videoio` (feature `camera`): a [`StereoSource`] from two devices
//! or two video files.

use std::path::Path;
use std::time::Instant;

use opencv::core::Mat;
use opencv::prelude::*;
use opencv::videoio::{self, VideoCapture};

use crate::Real;
use crate::vision::error::VisionError;
use crate::vision::source::{Grab, StereoFrame, StereoSource};

/// Two OpenCV captures read as a stereo pair. Both are `grab`bed before either is decoded to
/// keep the pair close in time; timestamps are taken from a monotonic clock started at
/// construction (capture ≈ arrival: the driver's own latency is not known here).
pub struct VideoCaptureSource {
    left: VideoCapture,
    right: VideoCapture,
    clock: Instant,
    sequence: u64,
    from_files: bool,
}

impl VideoCaptureSource {
    /// Opens camera devices `left` and `right` at `width` × `height` [px].
    ///
    /// # Errors
    /// A device that does not open.
    pub fn open_devices(
        left: i32,
        right: i32,
        width: i32,
        height: i32,
    ) -> Result<Self, VisionError> {
        let open = |index: i32| -> Result<VideoCapture, VisionError> {
            let mut cap = VideoCapture::new(index, videoio::CAP_ANY)?;
            if !cap.is_opened()? {
                return Err(VisionError::InvalidParameter {
                    field: "camera index",
                    value: Real::from(index),
                    reason: "the device does not open",
                });
            }
            cap.set(videoio::CAP_PROP_FRAME_WIDTH, Real::from(width))?;
            cap.set(videoio::CAP_PROP_FRAME_HEIGHT, Real::from(height))?;
            Ok(cap)
        };
        Ok(Self {
            left: open(left)?,
            right: open(right)?,
            clock: Instant::now(),
            sequence: 0,
            from_files: false,
        })
    }

    /// Opens two recorded videos; the source ends when either does.
    ///
    /// # Errors
    /// A missing or unreadable file.
    pub fn open_files(left: &Path, right: &Path) -> Result<Self, VisionError> {
        let open = |path: &Path| -> Result<VideoCapture, VisionError> {
            if !path.is_file() {
                return Err(VisionError::MissingFile {
                    path: path.to_path_buf(),
                });
            }
            let cap = VideoCapture::from_file(path, videoio::CAP_ANY)?;
            if !cap.is_opened()? {
                return Err(VisionError::UnreadableFile {
                    path: path.to_path_buf(),
                    format: "a video OpenCV can decode",
                });
            }
            Ok(cap)
        };
        Ok(Self {
            left: open(left)?,
            right: open(right)?,
            clock: Instant::now(),
            sequence: 0,
            from_files: true,
        })
    }
}

impl StereoSource for VideoCaptureSource {
    /// Grabs both cameras, then decodes; a camera that fails to deliver leaves its image
    /// empty (a dropped frame, which the tracker rejects). Recorded files end the stream.
    fn grab(&mut self, frame: &mut StereoFrame) -> Result<Grab, VisionError> {
        let ok_left = self.left.grab()?;
        let ok_right = self.right.grab()?;
        let t = self.clock.elapsed().as_secs_f64();
        if self.from_files && !(ok_left && ok_right) {
            return Ok(Grab::EndOfStream);
        }
        for (ok, cap, image) in [
            (ok_left, &mut self.left, &mut frame.left),
            (ok_right, &mut self.right, &mut frame.right),
        ] {
            if !(ok && cap.retrieve_def(image)?) {
                *image = Mat::default();
            }
        }
        frame.sequence = self.sequence;
        frame.capture_time = t;
        frame.arrival_time = self.clock.elapsed().as_secs_f64();
        self.sequence += 1;
        Ok(Grab::Frame)
    }
}
