//! A synthetic stereo rig: renders real images (OpenCV `Mat`s) of a coloured ball seen by two
//! calibrated pinhole cameras, with seeded noise, injected faults and ground truth, on a
//! simulated 60 Hz clock. For eye-to-hand experiments without cameras.
//!
//! Rendering: a per-camera background of grey and blue/green/purple patches (no hue near the
//! ball's), the ball as a filled anti-aliased circle drawn with 8 fractional bits (sub-pixel
//! centre and radius) at the projection of its centre with its apparent radius
//! `f R / √(d² − R²)`, then Gaussian pixel noise of `noise_std` grey levels per channel (a
//! seeded, shifted window of one of 8 pre-drawn noise fields, which keeps rendering at ~1 ms).
//! Simplification: the perspective elongation of an off-axis sphere (an ellipse whose centre
//! lies ≤ 0.3 px off the projected centre at these distances) is not modelled.
//!
//! Faults ([`Fault`], injected for one frame with [`SyntheticRig::inject`]): partial occlusion,
//! covered camera, dropped frame, a same-colour distractor, latency and an exposure change.
//! [`Fault::draw`] samples each kind over the documented ranges.

use std::f64::consts::{PI, TAU};

use nalgebra::{Point3, Vector3};
use opencv::core::{self, Mat, Point, Scalar, Vector};
use opencv::imgproc;
use opencv::prelude::*;

use crate::Real;
use crate::math::SplitMix;
use crate::vision::camera::{PinholeCamera, StereoRig};
use crate::vision::error::{Camera, VisionError};
use crate::vision::source::{Grab, StereoFrame, StereoSource};

/// Parameters of the synthetic scene. Defaults: a 30 mm-radius orange ball, noise σ = 4 grey
/// levels, 60 Hz, 8 ms transport latency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneParams {
    /// Ball radius [m].
    pub ball_radius: Real,
    /// Ball colour, BGR [0–255].
    pub ball_bgr: [u8; 3],
    /// Standard deviation of the pixel noise [grey levels].
    pub noise_std: Real,
    /// Frame rate of the simulated clock [Hz].
    pub frame_rate: Real,
    /// Capture time of frame 0 [s].
    pub start_time: Real,
    /// Capture-to-arrival latency of a normal frame [s].
    pub latency: Real,
    /// Seed of the background, the noise and nothing else.
    pub seed: u64,
}

impl Default for SceneParams {
    fn default() -> Self {
        Self {
            ball_radius: 0.03,
            ball_bgr: [40, 80, 200],
            noise_std: 4.0,
            frame_rate: 60.0,
            start_time: 0.0,
            latency: 0.008,
            seed: 1,
        }
    }
}

/// Which cameras a fault affects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cameras {
    /// Only one camera.
    One(Camera),
    /// Both cameras.
    Both,
}

impl Cameras {
    fn includes(self, camera: Camera) -> bool {
        match self {
            Cameras::One(c) => c == camera,
            Cameras::Both => true,
        }
    }
}

/// A fault injected into one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// An obstacle (grey, 70 grey levels) hides the part of the ball's disc beyond a chord.
    PartialOcclusion {
        /// affected cameras
        cameras: Cameras,
        /// fraction of the disc's area hidden [-]
        fraction: Real,
        /// direction from the ball centre towards the hidden part, image plane [rad]
        direction: Real,
    },
    /// The camera sees only a dark, uniform cover (a hand on the lens).
    CoveredCamera {
        /// the covered camera
        camera: Camera,
    },
    /// The camera delivers no image (the frame holds an empty `Mat`).
    DroppedFrame {
        /// the camera whose image is missing
        camera: Camera,
    },
    /// A second ball of the same colour next to the target, at the same depth.
    Distractor {
        /// centre-to-centre distance in the left image [ball radii]
        distance: Real,
        /// direction in the left image [rad]
        direction: Real,
        /// distractor radius / ball radius [-]
        radius_scale: Real,
    },
    /// The pair arrives late.
    Latency {
        /// extra delay on top of the normal latency [s]
        extra: Real,
    },
    /// Both images are scaled in brightness (clipped at 255).
    Exposure {
        /// brightness gain [-]
        gain: Real,
    },
}

/// The kinds of [`Fault`], for drawing them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FaultKind {
    /// [`Fault::PartialOcclusion`]
    PartialOcclusion,
    /// [`Fault::CoveredCamera`]
    CoveredCamera,
    /// [`Fault::DroppedFrame`]
    DroppedFrame,
    /// [`Fault::Distractor`]
    Distractor,
    /// [`Fault::Latency`]
    Latency,
    /// [`Fault::Exposure`]
    Exposure,
}

impl FaultKind {
    /// Every kind.
    pub const ALL: [FaultKind; 6] = [
        FaultKind::PartialOcclusion,
        FaultKind::CoveredCamera,
        FaultKind::DroppedFrame,
        FaultKind::Distractor,
        FaultKind::Latency,
        FaultKind::Exposure,
    ];
}

impl Fault {
    /// Draws a fault of `kind` from `uniform` (values in [0, 1)) over these ranges:
    /// occlusion of one camera (2/3 of draws) hiding 30–70 % of the disc, or of both cameras
    /// hiding 40–70 %, from any direction; covered or dropped: either camera; distractor
    /// 2.2–3.5 ball radii away (inside the tracker's search window), 0.6–1.2× the ball's size;
    /// latency +60–300 ms; exposure gain 0.30–0.55 or 1.8–3.0.
    pub fn draw(kind: FaultKind, uniform: &mut impl FnMut() -> Real) -> Fault {
        let camera = |u: Real| if u < 0.5 { Camera::Left } else { Camera::Right };
        match kind {
            FaultKind::PartialOcclusion => {
                let u = uniform();
                let (cameras, fraction) = if u < 2.0 / 3.0 {
                    (Cameras::One(camera(u * 1.5)), 0.3 + 0.4 * uniform())
                } else {
                    (Cameras::Both, 0.4 + 0.3 * uniform())
                };
                Fault::PartialOcclusion {
                    cameras,
                    fraction,
                    direction: TAU * uniform(),
                }
            }
            FaultKind::CoveredCamera => Fault::CoveredCamera {
                camera: camera(uniform()),
            },
            FaultKind::DroppedFrame => Fault::DroppedFrame {
                camera: camera(uniform()),
            },
            FaultKind::Distractor => Fault::Distractor {
                distance: 2.2 + 1.3 * uniform(),
                direction: TAU * uniform(),
                radius_scale: 0.6 + 0.6 * uniform(),
            },
            FaultKind::Latency => Fault::Latency {
                extra: 0.06 + 0.24 * uniform(),
            },
            FaultKind::Exposure => {
                let gain = if uniform() < 0.5 {
                    0.30 + 0.25 * uniform()
                } else {
                    1.8 + 1.2 * uniform()
                };
                Fault::Exposure { gain }
            }
        }
    }

    /// The kind of this fault.
    pub fn kind(&self) -> FaultKind {
        match self {
            Fault::PartialOcclusion { .. } => FaultKind::PartialOcclusion,
            Fault::CoveredCamera { .. } => FaultKind::CoveredCamera,
            Fault::DroppedFrame { .. } => FaultKind::DroppedFrame,
            Fault::Distractor { .. } => FaultKind::Distractor,
            Fault::Latency { .. } => FaultKind::Latency,
            Fault::Exposure { .. } => FaultKind::Exposure,
        }
    }
}

/// What the rig rendered in its last frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundTruth {
    /// Frame counter.
    pub sequence: u64,
    /// Capture time [s].
    pub capture_time: Real,
    /// Ball centre, base frame [m].
    pub position: Point3<Real>,
    /// Projected ball centre in the left image (`None`: behind the camera) [px].
    pub pixel_left: Option<[Real; 2]>,
    /// Projected ball centre in the right image [px].
    pub pixel_right: Option<[Real; 2]>,
    /// Apparent ball radius in the left image [px].
    pub radius_left: Option<Real>,
    /// Apparent ball radius in the right image [px].
    pub radius_right: Option<Real>,
    /// The fault injected into this frame, if any.
    pub fault: Option<Fault>,
}

/// The synthetic stereo rig (see the module docs).
#[derive(Debug)]
pub struct SyntheticRig {
    rig: StereoRig,
    params: SceneParams,
    backgrounds: [Mat; 2],
    /// Pre-drawn noise fields, `NOISE_MARGIN` px larger than the image each way, for
    /// `noise_bank_std`.
    noise_bank: Vec<Mat>,
    noise_bank_std: Real,
    canvas: Mat,
    ball: Point3<Real>,
    pending: Option<Fault>,
    next_sequence: u64,
    truth: GroundTruth,
}

fn color(bgr: [u8; 3]) -> Scalar {
    Scalar::new(
        Real::from(bgr[0]),
        Real::from(bgr[1]),
        Real::from(bgr[2]),
        0.0,
    )
}

fn fixed(v: Real) -> i32 {
    (v * 256.0).round().clamp(-1.0e9, 1.0e9) as i32
}

/// Fraction of a unit disc's area beyond a chord at signed distance `s` ∈ [−1, 1] from the centre.
fn segment_fraction(s: Real) -> Real {
    let s = s.clamp(-1.0, 1.0);
    (s.acos() - s * (1.0 - s * s).sqrt()) / PI
}

impl SyntheticRig {
    /// A rig over the calibrated cameras `rig` showing a scene with `params`; the ball starts
    /// 1.5 m in front of the left camera.
    ///
    /// # Errors
    /// Invalid rig or parameters; OpenCV failures.
    pub fn new(rig: StereoRig, params: SceneParams) -> Result<Self, VisionError> {
        rig.validate()?;
        for (field, value, ok) in [
            ("ball_radius", params.ball_radius, params.ball_radius > 0.0),
            ("noise_std", params.noise_std, params.noise_std >= 0.0),
            ("frame_rate", params.frame_rate, params.frame_rate > 0.0),
            ("latency", params.latency, params.latency >= 0.0),
        ] {
            if !(value.is_finite() && ok) {
                return Err(VisionError::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite and positive (noise, latency: non-negative)",
                });
            }
        }
        let mut rng = SplitMix(params.seed ^ 0xB4C6_0000_0000_0001);
        let backgrounds = [
            Self::background(&rig.left, &mut rng)?,
            Self::background(&rig.right, &mut rng)?,
        ];
        let ball = rig.left.base_from_camera * Point3::new(0.0, 0.0, 1.5);
        let (w, h) = (rig.left.width, rig.left.height);
        let mut this = Self {
            rig,
            params,
            backgrounds,
            noise_bank: Vec::new(),
            noise_bank_std: Real::NAN,
            canvas: Mat::new_rows_cols_with_default(h, w, core::CV_8UC3, Scalar::all(0.0))?,
            ball,
            pending: None,
            next_sequence: 0,
            truth: GroundTruth {
                sequence: 0,
                capture_time: params.start_time,
                position: ball,
                pixel_left: None,
                pixel_right: None,
                radius_left: None,
                radius_right: None,
                fault: None,
            },
        };
        this.truth = this.truth_for(None);
        Ok(this)
    }

    fn background(cam: &PinholeCamera, rng: &mut SplitMix) -> Result<Mat, VisionError> {
        let (w, h) = (cam.width, cam.height);
        let grey = 110.0 + 30.0 * rng.uniform();
        let mut bg = Mat::new_rows_cols_with_default(h, w, core::CV_8UC3, Scalar::all(grey))?;
        // Greys, blue, green, purple and a desaturated brown: nothing the ball's hue model
        // (with its saturation gate) should accept.
        let palette: [[Real; 3]; 6] = [
            [60.0, 60.0, 60.0],
            [190.0, 190.0, 190.0],
            [170.0, 90.0, 40.0],
            [60.0, 150.0, 50.0],
            [150.0, 60.0, 120.0],
            [95.0, 110.0, 125.0],
        ];
        for _ in 0..14 {
            let x = (rng.uniform() * Real::from(w)) as i32;
            let y = (rng.uniform() * Real::from(h)) as i32;
            let rw = 20 + (rng.uniform() * Real::from(w) * 0.3) as i32;
            let rh = 20 + (rng.uniform() * Real::from(h) * 0.3) as i32;
            let c = palette[(rng.next_u64() % palette.len() as u64) as usize];
            imgproc::rectangle(
                &mut bg,
                core::Rect::new(x - rw / 2, y - rh / 2, rw, rh),
                Scalar::new(c[0], c[1], c[2], 0.0),
                imgproc::FILLED,
                imgproc::LINE_8,
                0,
            )?;
        }
        Ok(bg)
    }

    /// The calibrated cameras.
    pub fn rig(&self) -> &StereoRig {
        &self.rig
    }

    /// The scene parameters.
    pub fn params(&self) -> &SceneParams {
        &self.params
    }

    /// Changes the pixel noise for the following frames [grey levels].
    pub fn set_noise_std(&mut self, noise_std: Real) {
        if noise_std.is_finite() && noise_std >= 0.0 {
            self.params.noise_std = noise_std;
        }
    }

    /// Places the ball for the next frame (in closed loop: the simulated ball's pose) [m, base].
    pub fn set_ball_position(&mut self, position: Point3<Real>) {
        self.ball = position;
    }

    /// Injects `fault` into the next frame only.
    pub fn inject(&mut self, fault: Fault) {
        self.pending = Some(fault);
    }

    /// Capture time of the next frame [s].
    pub fn next_capture_time(&self) -> Real {
        self.params.start_time + self.next_sequence as Real / self.params.frame_rate
    }

    /// What the last frame showed.
    pub fn ground_truth(&self) -> &GroundTruth {
        &self.truth
    }

    /// A random ball position whose whole disc is inside both images with `margin_px` to spare,
    /// at a depth `depth` [m] in front of the left camera, drawn from `uniform` (values in
    /// [0, 1)); `None` after 100 unsuccessful draws.
    pub fn random_visible_position(
        &self,
        depth: Real,
        margin_px: Real,
        uniform: &mut impl FnMut() -> Real,
    ) -> Option<Point3<Real>> {
        let k = self.rig.left.intrinsics;
        for _ in 0..100 {
            let u = uniform() * Real::from(self.rig.left.width);
            let v = uniform() * Real::from(self.rig.left.height);
            let c = Point3::new((u - k.cx) / k.fx * depth, (v - k.cy) / k.fy * depth, depth);
            let p = self.rig.left.base_from_camera * c;
            if self.fully_visible(&p, margin_px) {
                return Some(p);
            }
        }
        None
    }

    /// Whether the ball's disc at `p` lies inside both images with `margin_px` to spare.
    pub fn fully_visible(&self, p: &Point3<Real>, margin_px: Real) -> bool {
        [self.rig.left, self.rig.right].iter().all(|cam| {
            match (
                cam.project(p),
                cam.apparent_radius(p, self.params.ball_radius),
            ) {
                (Some(px), Some(r)) => cam.contains(px, r + margin_px),
                _ => false,
            }
        })
    }

    /// A noise-free 8-bit mask (255 = ball) of the ball at `position` as `camera` sees it, for
    /// learning a colour model.
    ///
    /// # Errors
    /// OpenCV failures.
    pub fn ball_mask(&self, camera: Camera, position: &Point3<Real>) -> Result<Mat, VisionError> {
        let cam = self.camera(camera);
        let mut mask = Mat::new_rows_cols_with_default(
            cam.height,
            cam.width,
            core::CV_8UC1,
            Scalar::all(0.0),
        )?;
        if let (Some(px), Some(r)) = (
            cam.project(position),
            cam.apparent_radius(position, self.params.ball_radius),
        ) {
            imgproc::circle(
                &mut mask,
                Point::new(fixed(px[0]), fixed(px[1])),
                fixed(r),
                Scalar::all(255.0),
                imgproc::FILLED,
                imgproc::LINE_8,
                8,
            )?;
        }
        Ok(mask)
    }

    fn camera(&self, camera: Camera) -> &PinholeCamera {
        match camera {
            Camera::Left => &self.rig.left,
            Camera::Right => &self.rig.right,
        }
    }

    fn truth_for(&self, fault: Option<Fault>) -> GroundTruth {
        let r = self.params.ball_radius;
        GroundTruth {
            sequence: self.next_sequence,
            capture_time: self.next_capture_time(),
            position: self.ball,
            pixel_left: self.rig.left.project(&self.ball),
            pixel_right: self.rig.right.project(&self.ball),
            radius_left: self.rig.left.apparent_radius(&self.ball, r),
            radius_right: self.rig.right.apparent_radius(&self.ball, r),
            fault,
        }
    }

    fn draw_ball(
        img: &mut Mat,
        cam: &PinholeCamera,
        p: &Point3<Real>,
        radius: Real,
        bgr: [u8; 3],
    ) -> Result<(), VisionError> {
        if let (Some(px), Some(r)) = (cam.project(p), cam.apparent_radius(p, radius)) {
            imgproc::circle(
                img,
                Point::new(fixed(px[0]), fixed(px[1])),
                fixed(r),
                color(bgr),
                imgproc::FILLED,
                imgproc::LINE_AA,
                8,
            )?;
        }
        Ok(())
    }

    fn draw_occluder(
        img: &mut Mat,
        center: [Real; 2],
        r: Real,
        fraction: Real,
        direction: Real,
    ) -> Result<(), VisionError> {
        // Bisection for the chord distance s (in radii) that hides `fraction` of the disc.
        let (mut lo, mut hi) = (-1.0, 1.0);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if segment_fraction(mid) > fraction {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let s = 0.5 * (lo + hi) * r;
        let n = [direction.cos(), direction.sin()];
        let t = [-n[1], n[0]];
        let l = 4.0 * r + 20.0;
        let corner = |a: Real, b: Real| {
            Point::new(
                fixed(center[0] + a * n[0] + b * t[0]),
                fixed(center[1] + a * n[1] + b * t[1]),
            )
        };
        let pts = Vector::<Point>::from_iter([
            corner(s, -l),
            corner(s, l),
            corner(s + l, l),
            corner(s + l, -l),
        ]);
        imgproc::fill_convex_poly(img, &pts, Scalar::all(70.0), imgproc::LINE_AA, 8)?;
        Ok(())
    }

    fn render(
        &mut self,
        camera: Camera,
        fault: Option<Fault>,
        out: &mut Mat,
    ) -> Result<(), VisionError> {
        let index = match camera {
            Camera::Left => 0,
            Camera::Right => 1,
        };
        let cam = *self.camera(camera);
        self.backgrounds[index].copy_to(&mut self.canvas)?;
        let covered = matches!(fault, Some(Fault::CoveredCamera { camera: c }) if c == camera);
        if covered {
            self.canvas
                .set_to_def(&Scalar::new(25.0, 30.0, 40.0, 0.0))?;
        } else {
            let radius = self.params.ball_radius;
            Self::draw_ball(
                &mut self.canvas,
                &cam,
                &self.ball,
                radius,
                self.params.ball_bgr,
            )?;
            if let Some(Fault::Distractor {
                distance,
                direction,
                radius_scale,
            }) = fault
            {
                // Place it at the ball's depth, `distance` ball radii away in the left image.
                let left = self.rig.left;
                let c = left.to_camera(&self.ball);
                let r_px = left.apparent_radius(&self.ball, radius).unwrap_or(1.0);
                let shift = distance * r_px / left.intrinsics.fx * c.z;
                let c2 = c + Vector3::new(shift * direction.cos(), shift * direction.sin(), 0.0);
                let p2 = left.base_from_camera * c2;
                Self::draw_ball(
                    &mut self.canvas,
                    &cam,
                    &p2,
                    radius * radius_scale,
                    self.params.ball_bgr,
                )?;
            }
            if let Some(Fault::PartialOcclusion {
                cameras,
                fraction,
                direction,
            }) = fault
                && cameras.includes(camera)
                && let (Some(px), Some(r)) = (
                    cam.project(&self.ball),
                    cam.apparent_radius(&self.ball, self.params.ball_radius),
                )
            {
                Self::draw_occluder(&mut self.canvas, px, r, fraction, direction)?;
            }
        }
        self.ensure_noise_bank()?;
        // A window of one of the pre-drawn fields, chosen per frame and camera from the seed,
        // so that a frame's noise does not depend on what came before.
        let seed = self
            .params
            .seed
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(
                self.next_sequence
                    .wrapping_mul(2)
                    .wrapping_add(index as u64 + 1),
            );
        let mut pick = SplitMix(seed);
        let field = &self.noise_bank[(pick.next_u64() % NOISE_FIELDS as u64) as usize];
        let dx = (pick.next_u64() % (2 * NOISE_MARGIN as u64 + 1)) as i32;
        let dy = (pick.next_u64() % (2 * NOISE_MARGIN as u64 + 1)) as i32;
        let noise = Mat::roi(field, core::Rect::new(dx, dy, cam.width, cam.height))?;
        core::add(&self.canvas, &noise, out, &core::no_array(), core::CV_8UC3)?;
        if let Some(Fault::Exposure { gain }) = fault {
            out.copy_to(&mut self.canvas)?;
            self.canvas.convert_to(out, -1, gain, 0.0)?;
        }
        Ok(())
    }
}

/// Number of pre-drawn noise fields.
const NOISE_FIELDS: usize = 8;
/// Extra size of each noise field on every side [px]; frames use a shifted window of one.
const NOISE_MARGIN: i32 = 32;

impl SyntheticRig {
    fn ensure_noise_bank(&mut self) -> Result<(), VisionError> {
        if self.noise_bank_std == self.params.noise_std && self.noise_bank.len() == NOISE_FIELDS {
            return Ok(());
        }
        let (w, h) = (self.rig.left.width, self.rig.left.height);
        let mut rng = core::RNG::new(SplitMix(self.params.seed ^ 0x4E01_5E00).next_u64() | 1)?;
        self.noise_bank.clear();
        for _ in 0..NOISE_FIELDS {
            let mut field = Mat::new_rows_cols_with_default(
                h + 2 * NOISE_MARGIN,
                w + 2 * NOISE_MARGIN,
                core::CV_16SC3,
                Scalar::all(0.0),
            )?;
            rng.fill(
                &mut field,
                core::RNG_NORMAL,
                &Scalar::all(0.0),
                &Scalar::all(self.params.noise_std),
                false,
            )?;
            self.noise_bank.push(field);
        }
        self.noise_bank_std = self.params.noise_std;
        Ok(())
    }
}

impl StereoSource for SyntheticRig {
    /// Renders the next pair with the ball where [`SyntheticRig::set_ball_position`] put it and
    /// the fault [`SyntheticRig::inject`]ed (if any); records the ground truth.
    fn grab(&mut self, frame: &mut StereoFrame) -> Result<Grab, VisionError> {
        let fault = self.pending.take();
        self.truth = self.truth_for(fault);
        for camera in [Camera::Left, Camera::Right] {
            let dropped = matches!(fault, Some(Fault::DroppedFrame { camera: c }) if c == camera);
            let target = match camera {
                Camera::Left => &mut frame.left,
                Camera::Right => &mut frame.right,
            };
            if dropped {
                *target = Mat::default();
            } else {
                let mut image = std::mem::take(target);
                self.render(camera, fault, &mut image)?;
                match camera {
                    Camera::Left => frame.left = image,
                    Camera::Right => frame.right = image,
                }
            }
        }
        let extra = match fault {
            Some(Fault::Latency { extra }) => extra,
            _ => 0.0,
        };
        frame.sequence = self.next_sequence;
        frame.capture_time = self.truth.capture_time;
        frame.arrival_time = self.truth.capture_time + self.params.latency + extra;
        self.next_sequence += 1;
        Ok(Grab::Frame)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_fraction_is_monotonic_with_known_points() {
        assert!((segment_fraction(0.0) - 0.5).abs() < 1e-12);
        assert!(segment_fraction(1.0).abs() < 1e-12);
        assert!((segment_fraction(-1.0) - 1.0).abs() < 1e-12);
        assert!(segment_fraction(0.3) < segment_fraction(0.2));
    }
}
