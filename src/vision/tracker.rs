//! The ball tracker: colour segmentation per image, stereo triangulation into the robot base
//! frame, validity gates and the velocity estimate.
//!
//! Per image, inside a search window around the ball's predicted image position (the last
//! fix moved on with its velocity and projected; with no fix
//! younger than `max_gap`: around the largest candidate found on a 4× subsampled copy of the
//! whole image; the whole image when that finds nothing or the blob touches the window edge):
//! 3×3 Gaussian blur; BGR → HSV; saturation/value mask; hue-histogram backprojection; threshold; AND with the
//! mask; erosion; connected components; moments of the largest one → area, centroid, spread.
//! (The paper takes the mass centre of *all* remaining pixels; keeping the largest component
//! makes the centroid immune to stray noise pixels far from the ball.) Then the two centroids are undistorted and
//! triangulated with OpenCV `triangulatePoints` and `P_i = K_i [R_i | t_i]` (base → camera),
//! which gives the point in the base frame directly.
//!
//! Gates (any failure → `valid = false` with a [`Rejection`] naming it): frame age at arrival;
//! a blob in each image (area ≥ `min_area`) not touching the image border; no second blob of
//! comparable size (distractor); roundness (eigenvalue ratio of the blob's covariance: a
//! partly hidden disc is elongated); compactness (a
//! disc has `2π (μ20 + μ02) / m00² = 1`; two blobs or a ragged one score higher); the blob's
//! brightness against the colour model's (exposure changes); left/right area ratio;
//! reprojection (epipolar) error; apparent size against the size a ball of the known radius
//! would have at the triangulated depth; the workspace box; and the jump from the position
//! predicted by the last valid measurement.

use std::f64::consts::{PI, TAU};
use std::fmt;
use std::time::Instant;

use nalgebra::{Point3, Vector3};
use opencv::core::{self, Mat, Rect, Scalar, Vector};
use opencv::imgproc;
use opencv::prelude::*;

use crate::Real;
use crate::vision::camera::{PinholeCamera, StereoRig};
use crate::vision::error::{Camera, VisionError};
use crate::vision::measurement::{MeasurementQuality, TargetMeasurement};
use crate::vision::model::ColorModel;
use crate::vision::source::StereoFrame;
use crate::vision::velocity::{VelocityEstimator, VelocityFilter};

/// Tracker parameters. Defaults were tuned on the synthetic rig (`StereoRig::example`, noise
/// σ ≤ 12 grey levels) and are documented with the gate they drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerConfig {
    /// Ball radius [m]. Default 0.03.
    pub ball_radius: Real,
    /// Side of the Gaussian blur applied before segmentation [px], odd; 1 = none. Default 3
    /// (divides white pixel noise by ~2.7).
    pub blur_size: i32,
    /// Backprojection threshold [0–255]. Default 40.
    pub backprojection_threshold: Real,
    /// Side of the elliptic erosion kernel [px], odd. Default 3.
    pub erosion_size: i32,
    /// Minimum blob area after erosion [px²]. Default 30.
    pub min_area: Real,
    /// Minimum ratio smaller/larger of the two blob areas [-]. Default 0.65 (the anti-aliased
    /// rim against dark or light backgrounds alone moves it down to ~0.73 for small blobs).
    pub min_area_ratio: Real,
    /// Maximum compactness `2π (μ20 + μ02) / m00²` (1 for a disc) [-]. Default 1.25.
    pub max_compactness: Real,
    /// Minimum roundness: smaller / larger eigenvalue of the blob's pixel covariance (1 for a
    /// disc; a disc with 10 % hidden behind a straight edge scores 0.73, 30 % hidden 0.45)
    /// [-]. Default 0.7. Lower it for wide-angle lenses, where off-axis spheres project to
    /// ellipses (variance ratio ≈ cos² of the off-axis angle).
    pub min_roundness: Real,
    /// Maximum area of the second-largest blob relative to the largest [-]. Default 0.15.
    pub max_second_blob: Real,
    /// Accepted range of blob area / area expected at the triangulated depth [-]. Default
    /// 0.6–1.8 (rim pixels blended with dark backgrounds keep the ball's hue and count).
    pub size_ratio: (Real, Real),
    /// Accepted range of blob brightness / the model's brightness [-]. Default 0.75–1.2.
    pub brightness_ratio: (Real, Real),
    /// Maximum reprojection error in either image [px]. Default 2.
    pub max_reprojection_error: Real,
    /// Workspace box, base frame, lower corner [m]. Default (−1.5, −1.5, −0.5).
    pub workspace_min: Vector3<Real>,
    /// Workspace box, base frame, upper corner [m]. Default (1.8, 1.5, 2.0).
    pub workspace_max: Vector3<Real>,
    /// Fastest plausible ball speed [m/s]; with `jump_margin` it bounds the jump gate. Default 3.
    pub max_speed: Real,
    /// Allowance on top of `max_speed · Δt` for the jump gate [m]. Default 0.05.
    pub jump_margin: Real,
    /// Oldest acceptable frame at arrival (arrival − capture) [s]. Default 0.05.
    pub max_age: Real,
    /// Search-window half size in apparent ball radii, plus `window_margin` [-]. Default 5.
    pub window_radii: Real,
    /// Extra search-window half size [px]. Default 24.
    pub window_margin: Real,
    /// Longest gap after which the last fix is forgotten (full-image search, velocity filter
    /// restart, no jump gate) [s]. Default 0.1.
    pub max_gap: Real,
    /// Velocity estimator. Default: the paper's low-pass filtered difference, α = 0.85 (see
    /// [`LowPassVelocity`](crate::vision::LowPassVelocity)).
    pub velocity: VelocityEstimator,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            ball_radius: 0.03,
            blur_size: 3,
            backprojection_threshold: 40.0,
            erosion_size: 3,
            min_area: 30.0,
            min_area_ratio: 0.65,
            max_compactness: 1.25,
            max_second_blob: 0.15,
            min_roundness: 0.7,
            size_ratio: (0.6, 1.8),
            brightness_ratio: (0.75, 1.2),
            max_reprojection_error: 2.0,
            workspace_min: Vector3::new(-1.5, -1.5, -0.5),
            workspace_max: Vector3::new(1.8, 1.5, 2.0),
            max_speed: 3.0,
            jump_margin: 0.05,
            max_age: 0.05,
            window_radii: 5.0,
            window_margin: 24.0,
            max_gap: 0.1,
            velocity: VelocityEstimator::default(),
        }
    }
}

/// Why a measurement was flagged invalid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rejection {
    /// The input was unusable (see the [`VisionError`] returned by [`BallTracker::track`]).
    BadImage,
    /// The pair arrived too late.
    Stale {
        /// arrival − capture [s]
        age: Real,
    },
    /// No blob large enough in one image.
    NoBlob {
        /// which image
        camera: Camera,
        /// area found [px²]
        area: Real,
    },
    /// The blob touches the image border (ball partly out of view).
    AtImageBorder {
        /// which image
        camera: Camera,
    },
    /// A second blob of comparable size (a same-colour distractor).
    SecondBlob {
        /// which image
        camera: Camera,
        /// second-largest / largest blob area [-]
        ratio: Real,
    },
    /// The blob is not disc-like (two touching blobs, a ragged segmentation, an occlusion).
    NotCompact {
        /// which image
        camera: Camera,
        /// `2π (μ20 + μ02) / m00²` [-]
        compactness: Real,
    },
    /// The blob is elongated (part of the ball hidden behind an edge, or two balls merged).
    NotRound {
        /// which image
        camera: Camera,
        /// smaller / larger covariance eigenvalue [-]
        roundness: Real,
    },
    /// The blob's brightness disagrees with the colour model (exposure change).
    Brightness {
        /// which image
        camera: Camera,
        /// blob brightness / model brightness [-]
        ratio: Real,
    },
    /// The two blobs differ too much in area (occlusion in one view).
    AreaMismatch {
        /// smaller / larger area [-]
        ratio: Real,
    },
    /// Triangulation gave no finite point in front of both cameras.
    Triangulation,
    /// The rays do not meet: reprojection (epipolar) error too large.
    Reprojection {
        /// largest reprojection error [px]
        error: Real,
    },
    /// The blob's size does not fit a ball of the known radius at the triangulated depth.
    ImplausibleSize {
        /// which image
        camera: Camera,
        /// area / expected area [-]
        ratio: Real,
    },
    /// The triangulated point is outside the workspace box.
    OutsideWorkspace,
    /// The point jumped further from the prediction than the ball can move.
    ImplausibleJump {
        /// distance from the predicted position [m]
        distance: Real,
    },
}

impl fmt::Display for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Rejection::BadImage => write!(f, "unusable image"),
            Rejection::Stale { age } => {
                write!(f, "frame arrived {:.0} ms after capture", age * 1e3)
            }
            Rejection::NoBlob { camera, area } => {
                write!(f, "no ball in the {camera} image (blob {area:.0} px²)")
            }
            Rejection::AtImageBorder { camera } => {
                write!(f, "ball touches the {camera} image border")
            }
            Rejection::SecondBlob { camera, ratio } => {
                write!(
                    f,
                    "a second blob {ratio:.2}× the ball's size in the {camera} image"
                )
            }
            Rejection::NotCompact {
                camera,
                compactness,
            } => {
                write!(
                    f,
                    "{camera} blob is not a disc (compactness {compactness:.2})"
                )
            }
            Rejection::NotRound { camera, roundness } => {
                write!(
                    f,
                    "{camera} blob is elongated (roundness {roundness:.2}): partly hidden?"
                )
            }
            Rejection::Brightness { camera, ratio } => {
                write!(
                    f,
                    "{camera} blob brightness {ratio:.2}× the model's (exposure change)"
                )
            }
            Rejection::AreaMismatch { ratio } => write!(f, "left/right blob area ratio {ratio:.2}"),
            Rejection::Triangulation => write!(f, "triangulation failed"),
            Rejection::Reprojection { error } => write!(f, "reprojection error {error:.2} px"),
            Rejection::ImplausibleSize { camera, ratio } => {
                write!(
                    f,
                    "{camera} blob area {ratio:.2}× that of the ball at its depth"
                )
            }
            Rejection::OutsideWorkspace => write!(f, "outside the workspace"),
            Rejection::ImplausibleJump { distance } => {
                write!(f, "jumped {:.0} mm from the prediction", distance * 1e3)
            }
        }
    }
}

/// The verdict on one pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// Every gate passed.
    Valid,
    /// A gate failed.
    Rejected(Rejection),
}

/// The tracker's output for one pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tracked {
    /// The hand-off to the supervisor. When invalid, `position` holds the raw triangulation
    /// if there was one (for diagnostics only), else zero; `velocity` is zero.
    pub measurement: TargetMeasurement,
    /// Valid, or the first gate that failed.
    pub verdict: Verdict,
    /// Blob centroid in the left image, as measured (distorted) [px].
    pub pixel_left: Option<[Real; 2]>,
    /// Blob centroid in the right image, as measured (distorted) [px].
    pub pixel_right: Option<[Real; 2]>,
    /// Time spent in [`BallTracker::track`] [µs].
    pub compute_time_us: Real,
}

/// The segmented ball candidate in one image (the largest blob after erosion).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Blob {
    /// Area of the largest blob [px²] (0: nothing segmented).
    pub area: Real,
    /// Area of the second-largest blob [px²].
    pub second_area: Real,
    /// Centroid, full-image pixel coordinates (distorted) [px].
    pub centroid: [Real; 2],
    /// `2π (μ20 + μ02) / m00²` (1 for a disc) [-].
    pub compactness: Real,
    /// Smaller / larger eigenvalue of the pixel covariance (1 for a disc) [-].
    pub roundness: Real,
    /// Mean HSV value of the blob's pixels [0–255].
    pub brightness: Real,
    /// Whether the blob touches the search window's edge.
    pub touches_window: bool,
    /// Whether the blob touches the image's edge.
    pub touches_image: bool,
}

#[derive(Debug, Default)]
struct Buffers {
    small: Mat,
    blurred: Mat,
    hsv: Mat,
    /// `hsv` as the one-element image array `calcBackProject` takes (shares its pixels)
    images: Vector<Mat>,
    sv: Mat,
    backprojection: Mat,
    binary: Mat,
    masked: Mat,
    eroded: Mat,
    labels: Mat,
    stats: Mat,
    centroids: Mat,
    component: Mat,
}

/// Downscaling factor of the cold-start locator.
const COARSE: i32 = 4;

#[derive(Clone, Copy, Debug)]
struct Fix {
    time: Real,
    position: Point3<Real>,
    velocity: Vector3<Real>,
    pixels: [[Real; 2]; 2],
    radii: [Real; 2],
}

/// The stereo ball tracker (see the module docs). Buffers are allocated on the first frames
/// and reused; it is meant for the vision thread, not the 1 kHz loop.
#[derive(Debug)]
pub struct BallTracker {
    rig: StereoRig,
    model: ColorModel,
    config: TrackerConfig,
    kernel: Mat,
    channels: Vector<i32>,
    ranges: Vector<f32>,
    buffers: [Buffers; 2],
    coarse: [Buffers; 2],
    projections: [Mat; 2],
    points: [Mat; 2],
    homogeneous: Mat,
    last: Option<Fix>,
    velocity: VelocityFilter,
}

fn check_image(image: &Mat, camera: Camera, rig: &StereoRig) -> Result<(), VisionError> {
    if image.empty() {
        return Err(VisionError::EmptyImage { camera });
    }
    if image.cols() != rig.left.width || image.rows() != rig.left.height {
        return Err(VisionError::WrongImageSize {
            camera,
            width: image.cols(),
            height: image.rows(),
            expected_width: rig.left.width,
            expected_height: rig.left.height,
        });
    }
    if image.typ() != core::CV_8UC3 {
        return Err(VisionError::WrongImageType {
            camera,
            cv_type: image.typ(),
        });
    }
    Ok(())
}

impl BallTracker {
    /// A tracker for `rig` with colour `model` and `config`.
    ///
    /// # Errors
    /// Invalid rig or configuration (naming the field); OpenCV failures.
    pub fn new(
        rig: StereoRig,
        model: ColorModel,
        config: TrackerConfig,
    ) -> Result<Self, VisionError> {
        rig.validate()?;
        validate_config(&config)?;
        let mut projections = [Mat::default(), Mat::default()];
        for (m, cam) in projections.iter_mut().zip([rig.left, rig.right]) {
            let p = cam.projection_matrix();
            *m = Mat::new_rows_cols_with_default(3, 4, core::CV_64F, Scalar::all(0.0))?;
            for r in 0..3 {
                for c in 0..4 {
                    *m.at_2d_mut::<f64>(r as i32, c as i32)? = p[(r, c)];
                }
            }
        }
        let size = config.erosion_size;
        Ok(Self {
            rig,
            model,
            config,
            kernel: imgproc::get_structuring_element_def(
                imgproc::MORPH_ELLIPSE,
                core::Size::new(size, size),
            )?,
            channels: Vector::from_slice(&[0]),
            ranges: Vector::from_slice(&[0.0, 180.0]),
            buffers: [Buffers::default(), Buffers::default()],
            coarse: [Buffers::default(), Buffers::default()],
            projections,
            points: [
                Mat::new_rows_cols_with_default(2, 1, core::CV_64F, Scalar::all(0.0))?,
                Mat::new_rows_cols_with_default(2, 1, core::CV_64F, Scalar::all(0.0))?,
            ],
            homogeneous: Mat::new_rows_cols_with_default(4, 1, core::CV_64F, Scalar::all(0.0))?,
            last: None,
            velocity: VelocityFilter::new(config.velocity, config.max_gap),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TrackerConfig {
        &self.config
    }

    /// The calibrated rig.
    pub fn rig(&self) -> &StereoRig {
        &self.rig
    }

    /// Forgets the last fix and the velocity filter (the next pair is searched in full).
    pub fn reset(&mut self) {
        self.last = None;
        self.velocity.reset();
    }

    /// Segments one whole image of `camera` (no search window, no gates): the first half of
    /// the per-image pipeline, for monocular use and for timing.
    ///
    /// # Errors
    /// An empty, wrong-size or non-BGR image; an OpenCV failure.
    pub fn segment(&mut self, camera: Camera, image: &Mat) -> Result<Blob, VisionError> {
        check_image(image, camera, &self.rig)?;
        let index = match camera {
            Camera::Left => 0,
            Camera::Right => 1,
        };
        let full = Rect::new(0, 0, image.cols(), image.rows());
        Ok(self.detect(index, image, full)?.unwrap_or(Blob {
            area: 0.0,
            second_area: 0.0,
            centroid: [0.0; 2],
            compactness: 0.0,
            roundness: 0.0,
            brightness: 0.0,
            touches_window: false,
            touches_image: false,
        }))
    }

    /// Like [`Self::track`], but an unusable input or an OpenCV failure gives an invalid
    /// measurement ([`Rejection::BadImage`]) instead of an error: for the vision thread, which
    /// must publish something for every frame.
    pub fn track_or_invalid(&mut self, frame: &StereoFrame) -> Tracked {
        let start = Instant::now();
        self.track(frame).unwrap_or_else(|_| Tracked {
            measurement: invalid_measurement(
                frame.capture_time,
                None,
                MeasurementQuality::default(),
            ),
            verdict: Verdict::Rejected(Rejection::BadImage),
            pixel_left: None,
            pixel_right: None,
            compute_time_us: start.elapsed().as_secs_f64() * 1e6,
        })
    }

    /// Measures the ball in one stereo pair. Gate failures are `Ok` with an invalid
    /// measurement; see [`Rejection`].
    ///
    /// # Errors
    /// An empty image (dropped frame), an image of the wrong size or type, an OpenCV failure.
    pub fn track(&mut self, frame: &StereoFrame) -> Result<Tracked, VisionError> {
        let start = Instant::now();
        check_image(&frame.left, Camera::Left, &self.rig)?;
        check_image(&frame.right, Camera::Right, &self.rig)?;
        let t = frame.capture_time;
        let fix = self
            .last
            .filter(|f| t > f.time && t - f.time <= self.config.max_gap);
        if fix.is_none() {
            self.last = None;
        }
        let mut out = Tracked {
            measurement: invalid_measurement(t, None, MeasurementQuality::default()),
            verdict: Verdict::Valid,
            pixel_left: None,
            pixel_right: None,
            compute_time_us: 0.0,
        };
        let verdict = self.evaluate(frame, fix, &mut out)?;
        out.verdict = verdict;
        if verdict == Verdict::Valid {
            out.measurement.valid = true;
            out.measurement.velocity = self.velocity.update(t, out.measurement.position);
            if let (Some(pl), Some(pr)) = (out.pixel_left, out.pixel_right) {
                let p = Point3::from(out.measurement.position);
                let r = |cam: &PinholeCamera| {
                    cam.apparent_radius(&p, self.config.ball_radius)
                        .unwrap_or(1.0)
                };
                self.last = Some(Fix {
                    time: t,
                    position: p,
                    velocity: out.measurement.velocity,
                    pixels: [pl, pr],
                    radii: [r(&self.rig.left), r(&self.rig.right)],
                });
            }
        } else {
            out.measurement.valid = false;
            out.measurement.velocity = Vector3::zeros();
        }
        out.compute_time_us = start.elapsed().as_secs_f64() * 1e6;
        Ok(out)
    }

    fn evaluate(
        &mut self,
        frame: &StereoFrame,
        fix: Option<Fix>,
        out: &mut Tracked,
    ) -> Result<Verdict, VisionError> {
        let cfg = self.config;
        let age = frame.arrival_time - frame.capture_time;
        if !(age <= cfg.max_age) {
            return Ok(Verdict::Rejected(Rejection::Stale { age }));
        }
        let mut blobs = [None, None];
        for (i, camera) in [Camera::Left, Camera::Right].into_iter().enumerate() {
            let image = if i == 0 { &frame.left } else { &frame.right };
            let full = Rect::new(0, 0, image.cols(), image.rows());
            let window = match fix {
                Some(f) => window_around(
                    self.predicted_pixel(&f, i, frame.capture_time),
                    cfg.window_radii * f.radii[i] + cfg.window_margin,
                    full,
                ),
                None => match self.locate_coarse(i, image)? {
                    Some((centre, radius)) => {
                        window_around(centre, cfg.window_radii * radius + cfg.window_margin, full)
                    }
                    None => full,
                },
            };
            let mut blob = self.detect(i, image, window)?;
            // Search the whole image when the window lost the ball or cuts through it.
            if window != full
                && blob
                    .is_none_or(|b| b.area < cfg.min_area || (b.touches_window && !b.touches_image))
            {
                blob = self.detect(i, image, full)?;
            }
            let Some(b) = blob.filter(|b| b.area >= cfg.min_area) else {
                let area = blob.map_or(0.0, |b| b.area);
                return Ok(Verdict::Rejected(Rejection::NoBlob { camera, area }));
            };
            if b.touches_image {
                return Ok(Verdict::Rejected(Rejection::AtImageBorder { camera }));
            }
            if i == 0 {
                out.pixel_left = Some(b.centroid);
                out.measurement.quality.area_left = b.area;
            } else {
                out.pixel_right = Some(b.centroid);
                out.measurement.quality.area_right = b.area;
            }
            let ambiguity = b.second_area / b.area;
            if !(ambiguity <= cfg.max_second_blob) {
                return Ok(Verdict::Rejected(Rejection::SecondBlob {
                    camera,
                    ratio: ambiguity,
                }));
            }
            if !(b.compactness <= cfg.max_compactness) {
                return Ok(Verdict::Rejected(Rejection::NotCompact {
                    camera,
                    compactness: b.compactness,
                }));
            }
            if !(b.roundness >= cfg.min_roundness) {
                return Ok(Verdict::Rejected(Rejection::NotRound {
                    camera,
                    roundness: b.roundness,
                }));
            }
            let ratio = b.brightness / self.model.value_mean().max(1.0);
            if !(cfg.brightness_ratio.0..=cfg.brightness_ratio.1).contains(&ratio) {
                return Ok(Verdict::Rejected(Rejection::Brightness { camera, ratio }));
            }
            blobs[i] = Some(b);
        }
        let (Some(bl), Some(br)) = (blobs[0], blobs[1]) else {
            return Ok(Verdict::Rejected(Rejection::Triangulation));
        };
        let ratio = bl.area.min(br.area) / bl.area.max(br.area);
        if !(ratio >= cfg.min_area_ratio) {
            return Ok(Verdict::Rejected(Rejection::AreaMismatch { ratio }));
        }
        let ideal = [
            self.rig.left.undistort_pixel(bl.centroid),
            self.rig.right.undistort_pixel(br.centroid),
        ];
        let Some(p) = self.triangulate(ideal)? else {
            return Ok(Verdict::Rejected(Rejection::Triangulation));
        };
        out.measurement.position = p.coords;
        let mut error: Real = 0.0;
        for (cam, uv) in [self.rig.left, self.rig.right].iter().zip(ideal) {
            let Some(q) = cam.project_ideal(&p) else {
                return Ok(Verdict::Rejected(Rejection::Triangulation));
            };
            error = error.max((q[0] - uv[0]).hypot(q[1] - uv[1]));
        }
        out.measurement.quality.reprojection_error = error;
        if !(error <= cfg.max_reprojection_error) {
            return Ok(Verdict::Rejected(Rejection::Reprojection { error }));
        }
        let shrink = Real::from((cfg.erosion_size - 1) / 2);
        for (camera, cam, b) in [
            (Camera::Left, &self.rig.left, bl),
            (Camera::Right, &self.rig.right, br),
        ] {
            let Some(r) = cam.apparent_radius(&p, cfg.ball_radius) else {
                return Ok(Verdict::Rejected(Rejection::Triangulation));
            };
            let expected = PI * (r - shrink).max(0.5).powi(2);
            let ratio = b.area / expected;
            if !(cfg.size_ratio.0..=cfg.size_ratio.1).contains(&ratio) {
                return Ok(Verdict::Rejected(Rejection::ImplausibleSize {
                    camera,
                    ratio,
                }));
            }
        }
        let inside = (0..3).all(|k| p[k] >= cfg.workspace_min[k] && p[k] <= cfg.workspace_max[k]);
        if !inside {
            return Ok(Verdict::Rejected(Rejection::OutsideWorkspace));
        }
        if let Some(f) = fix {
            let dt = frame.capture_time - f.time;
            let predicted = f.position + f.velocity * dt;
            let distance = (p - predicted).norm();
            if !(distance <= cfg.max_speed * dt + cfg.jump_margin) {
                return Ok(Verdict::Rejected(Rejection::ImplausibleJump { distance }));
            }
        }
        Ok(Verdict::Valid)
    }

    fn detect(
        &mut self,
        index: usize,
        image: &Mat,
        window: Rect,
    ) -> Result<Option<Blob>, VisionError> {
        let roi = Mat::roi(image, window)?;
        let blur = self.config.blur_size;
        let b = &mut self.buffers[index];
        segment_into(
            b,
            &roi,
            blur,
            &self.model,
            &self.channels,
            &self.ranges,
            self.config.backprojection_threshold,
        )?;
        imgproc::erode_def(&b.masked, &mut b.eroded, &self.kernel)?;
        // The largest 8-connected component is the ball candidate; a second one of comparable
        // size means a distractor (or a split ball) and makes the image ambiguous.
        let count = imgproc::connected_components_with_stats(
            &b.eroded,
            &mut b.labels,
            &mut b.stats,
            &mut b.centroids,
            8,
            core::CV_32S,
        )?;
        let (mut best, mut best_area, mut second_area) = (0, 0, 0);
        for label in 1..count {
            let area = *b.stats.at_2d::<i32>(label, imgproc::CC_STAT_AREA)?;
            if area > best_area {
                second_area = best_area;
                best_area = area;
                best = label;
            } else if area > second_area {
                second_area = area;
            }
        }
        if best == 0 {
            return Ok(Some(Blob {
                area: 0.0,
                second_area: 0.0,
                centroid: [0.0; 2],
                compactness: 0.0,
                roundness: 0.0,
                brightness: 0.0,
                touches_window: false,
                touches_image: false,
            }));
        }
        let stat =
            |field: i32| -> Result<i32, VisionError> { Ok(*b.stats.at_2d::<i32>(best, field)?) };
        let (x, y) = (stat(imgproc::CC_STAT_LEFT)?, stat(imgproc::CC_STAT_TOP)?);
        let (w, h) = (
            stat(imgproc::CC_STAT_WIDTH)?,
            stat(imgproc::CC_STAT_HEIGHT)?,
        );
        // Mask, moments and brightness of the component, inside its bounding box only.
        let bbox = Rect::new(x, y, w, h);
        core::compare(
            &Mat::roi(&b.labels, bbox)?,
            &Scalar::all(Real::from(best)),
            &mut b.component,
            core::CMP_EQ,
        )?;
        let m = imgproc::moments(&b.component, true)?;
        let at_left = x == 0;
        let at_top = y == 0;
        let at_right = x + w == window.width;
        let at_bottom = y + h == window.height;
        let touches_window = at_left || at_top || at_right || at_bottom;
        let touches_image = (at_left && window.x == 0)
            || (at_top && window.y == 0)
            || (at_right && window.x + window.width == image.cols())
            || (at_bottom && window.y + window.height == image.rows());
        let brightness = core::mean(&Mat::roi(&b.hsv, bbox)?, &b.component)?[2];
        Ok(Some(Blob {
            area: m.m00,
            second_area: Real::from(second_area),
            centroid: [
                m.m10 / m.m00 + Real::from(window.x + x),
                m.m01 / m.m00 + Real::from(window.y + y),
            ],
            compactness: TAU * (m.mu20 + m.mu02) / (m.m00 * m.m00),
            roundness: roundness(m.mu20, m.mu11, m.mu02),
            brightness,
            touches_window,
            touches_image,
        }))
    }

    /// Where the ball should appear in image `index` at `t`: the last fix moved on with its
    /// velocity estimate, projected (the last measured pixel if that projection fails).
    fn predicted_pixel(&self, fix: &Fix, index: usize, t: Real) -> [Real; 2] {
        let cam = if index == 0 {
            &self.rig.left
        } else {
            &self.rig.right
        };
        let predicted = fix.position + fix.velocity * (t - fix.time);
        cam.project(&predicted).unwrap_or(fix.pixels[index])
    }

    /// Locates the largest candidate blob on a 4× subsampled copy of the whole image: the
    /// cold-start search, which then runs the full pipeline in a window around it. Returns the
    /// centre and the radius estimate, full-resolution pixels.
    fn locate_coarse(
        &mut self,
        index: usize,
        image: &Mat,
    ) -> Result<Option<([Real; 2], Real)>, VisionError> {
        let c = &mut self.coarse[index];
        let size = core::Size::new(image.cols() / COARSE, image.rows() / COARSE);
        imgproc::resize(image, &mut c.small, size, 0.0, 0.0, imgproc::INTER_NEAREST)?;
        let src = std::mem::take(&mut c.small);
        let result = segment_into(
            c,
            &src,
            1,
            &self.model,
            &self.channels,
            &self.ranges,
            self.config.backprojection_threshold,
        );
        c.small = src;
        result?;
        let count = imgproc::connected_components_with_stats(
            &c.masked,
            &mut c.labels,
            &mut c.stats,
            &mut c.centroids,
            8,
            core::CV_32S,
        )?;
        let mut best: Option<(i32, i32)> = None;
        for label in 1..count {
            let area = *c.stats.at_2d::<i32>(label, imgproc::CC_STAT_AREA)?;
            if best.is_none_or(|(_, a)| area > a) {
                best = Some((label, area));
            }
        }
        let Some((label, area)) = best.filter(|&(_, a)| a >= 2) else {
            return Ok(None);
        };
        let scale = Real::from(COARSE);
        let cx = *c.centroids.at_2d::<f64>(label, 0)?;
        let cy = *c.centroids.at_2d::<f64>(label, 1)?;
        Ok(Some((
            [(cx + 0.5) * scale - 0.5, (cy + 0.5) * scale - 0.5],
            (Real::from(area) / PI).sqrt() * scale,
        )))
    }

    /// Triangulates two ideal (undistorted) pixels with OpenCV `triangulatePoints` and the
    /// rig's projection matrices: the point in the base frame, `None` at infinity.
    ///
    /// # Errors
    /// An OpenCV failure.
    pub fn triangulate(
        &mut self,
        ideal: [[Real; 2]; 2],
    ) -> Result<Option<Point3<Real>>, VisionError> {
        for (m, uv) in self.points.iter_mut().zip(ideal) {
            *m.at_2d_mut::<f64>(0, 0)? = uv[0];
            *m.at_2d_mut::<f64>(1, 0)? = uv[1];
        }
        opencv::calib3d::triangulate_points(
            &self.projections[0],
            &self.projections[1],
            &self.points[0],
            &self.points[1],
            &mut self.homogeneous,
        )?;
        let h = &self.homogeneous;
        let get = |r: i32| -> Result<Real, VisionError> {
            Ok(if h.typ() == core::CV_32F {
                Real::from(*h.at_2d::<f32>(r, 0)?)
            } else {
                *h.at_2d::<f64>(r, 0)?
            })
        };
        let w = get(3)?;
        if !(w.abs() > 1e-12) {
            return Ok(None);
        }
        let p = Point3::new(get(0)? / w, get(1)? / w, get(2)? / w);
        Ok(p.coords.iter().all(|c| c.is_finite()).then_some(p))
    }
}

/// Blur (if `blur` > 1), HSV, saturation/value gate, hue backprojection, threshold, AND:
/// the binary candidate mask of `src` in `b.masked`.
fn segment_into(
    b: &mut Buffers,
    src: &impl core::ToInputArray,
    blur: i32,
    model: &ColorModel,
    channels: &Vector<i32>,
    ranges: &Vector<f32>,
    threshold: Real,
) -> Result<(), VisionError> {
    if blur > 1 {
        imgproc::gaussian_blur_def(src, &mut b.blurred, core::Size::new(blur, blur), 0.0)?;
        imgproc::cvt_color_def(&b.blurred, &mut b.hsv, imgproc::COLOR_BGR2HSV)?;
    } else {
        imgproc::cvt_color_def(src, &mut b.hsv, imgproc::COLOR_BGR2HSV)?;
    }
    // A bare Mat passed as an image array would be read as an array of rows: hand over a
    // one-element vector sharing the pixels (no copy).
    if b.images.is_empty() {
        b.images.push(std::mem::take(&mut b.hsv));
    } else {
        b.images.set(0, std::mem::take(&mut b.hsv))?;
    }
    b.hsv = b.images.get(0)?;
    core::in_range(&b.hsv, &model.lower(), &model.upper(), &mut b.sv)?;
    imgproc::calc_back_project(
        &b.images,
        channels,
        model.histogram(),
        &mut b.backprojection,
        ranges,
        1.0,
    )?;
    imgproc::threshold(
        &b.backprojection,
        &mut b.binary,
        threshold,
        255.0,
        imgproc::THRESH_BINARY,
    )?;
    core::bitwise_and_def(&b.binary, &b.sv, &mut b.masked)?;
    Ok(())
}

/// Smaller / larger eigenvalue of the 2×2 covariance [[μ20 μ11] [μ11 μ02]].
fn roundness(mu20: Real, mu11: Real, mu02: Real) -> Real {
    let mean = 0.5 * (mu20 + mu02);
    let spread = (0.25 * (mu20 - mu02).powi(2) + mu11 * mu11).sqrt();
    if mean + spread <= 0.0 {
        return 0.0;
    }
    ((mean - spread) / (mean + spread)).max(0.0)
}

fn window_around(center: [Real; 2], half: Real, full: Rect) -> Rect {
    let x0 = ((center[0] - half).floor() as i32).clamp(0, full.width - 1);
    let y0 = ((center[1] - half).floor() as i32).clamp(0, full.height - 1);
    let x1 = ((center[0] + half).ceil() as i32).clamp(x0 + 1, full.width);
    let y1 = ((center[1] + half).ceil() as i32).clamp(y0 + 1, full.height);
    Rect::new(x0, y0, x1 - x0, y1 - y0)
}

fn invalid_measurement(
    t: Real,
    p: Option<Point3<Real>>,
    quality: MeasurementQuality,
) -> TargetMeasurement {
    TargetMeasurement {
        capture_time: t,
        position: p.map_or(Vector3::zeros(), |p| p.coords),
        velocity: Vector3::zeros(),
        orientation: None,
        valid: false,
        quality,
    }
}

fn validate_config(c: &TrackerConfig) -> Result<(), VisionError> {
    let positive = [
        ("ball_radius", c.ball_radius),
        ("max_speed", c.max_speed),
        ("max_age", c.max_age),
        ("max_gap", c.max_gap),
        ("max_reprojection_error", c.max_reprojection_error),
        ("max_compactness", c.max_compactness),
    ];
    for (field, value) in positive {
        if !(value.is_finite() && value > 0.0) {
            return Err(VisionError::InvalidParameter {
                field,
                value,
                reason: "must be positive and finite",
            });
        }
    }
    if c.blur_size < 1 || c.blur_size % 2 == 0 {
        return Err(VisionError::InvalidParameter {
            field: "blur_size",
            value: Real::from(c.blur_size),
            reason: "must be an odd number ≥ 1",
        });
    }
    if c.erosion_size < 1 || c.erosion_size % 2 == 0 {
        return Err(VisionError::InvalidParameter {
            field: "erosion_size",
            value: Real::from(c.erosion_size),
            reason: "must be an odd number ≥ 1",
        });
    }
    match c.velocity {
        VelocityEstimator::LowPass { alpha } if !(0.0..1.0).contains(&alpha) => {
            return Err(VisionError::InvalidParameter {
                field: "velocity alpha",
                value: alpha,
                reason: "must be in [0, 1)",
            });
        }
        VelocityEstimator::Kalman {
            acceleration_noise,
            position_noise,
        } => {
            for (field, value) in [
                ("velocity acceleration_noise", acceleration_noise),
                ("velocity position_noise", position_noise),
            ] {
                if !(value.is_finite() && value > 0.0) {
                    return Err(VisionError::InvalidParameter {
                        field,
                        value,
                        reason: "must be positive and finite",
                    });
                }
            }
        }
        VelocityEstimator::LowPass { .. } => {}
    }
    if (0..3).any(|k| !(c.workspace_min[k] < c.workspace_max[k])) {
        return Err(VisionError::InvalidParameter {
            field: "workspace_min",
            value: c.workspace_min.min(),
            reason: "each lower corner coordinate must be below the upper corner's",
        });
    }
    Ok(())
}
