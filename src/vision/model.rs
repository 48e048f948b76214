//! The ball's colour model: a hue histogram learned from a sample image and a mask, with the
//! saturation/value gates that decide which pixels have a meaningful hue.

use std::path::Path;

use opencv::core::{self, Mat, Scalar, Vector};
use opencv::imgproc;
use opencv::prelude::*;

use crate::Real;
use crate::vision::error::VisionError;
use crate::vision::storage;

/// Fewest usable mask pixels a model may be learned from.
pub const MIN_MODEL_PIXELS: i32 = 20;

/// Parameters of a colour model. Defaults suit a saturated ball on a mostly grey scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColorModelParams {
    /// Number of hue bins over OpenCV's hue range [0, 180). Default 30 (6 hue units a bin).
    pub hue_bins: i32,
    /// Minimum saturation of a pixel to count [0–255]. Default 70.
    pub saturation_min: u8,
    /// Minimum value (brightness) of a pixel to count [0–255]. Default 50.
    pub value_min: u8,
    /// Maximum value of a pixel to count [0–255]. Default 255.
    pub value_max: u8,
}

impl Default for ColorModelParams {
    fn default() -> Self {
        Self {
            hue_bins: 30,
            saturation_min: 70,
            value_min: 50,
            value_max: 255,
        }
    }
}

/// A learned colour model: normalized hue histogram (maximum 255) plus the ball's mean
/// brightness, which the tracker uses to reject frames whose exposure changed.
#[derive(Debug)]
pub struct ColorModel {
    params: ColorModelParams,
    histogram: Mat,
    value_mean: Real,
}

fn check_bgr(image: &Mat) -> Result<(), VisionError> {
    if image.empty() {
        return Err(VisionError::BadSample {
            reason: "is empty",
            cv_type: image.typ(),
        });
    }
    if image.typ() != core::CV_8UC3 {
        return Err(VisionError::BadSample {
            reason: "is not 8-bit BGR",
            cv_type: image.typ(),
        });
    }
    Ok(())
}

impl ColorModel {
    /// Learns the model from a BGR `image` and a `mask` of the ball's pixels (8-bit, non-zero =
    /// ball). Only mask pixels passing the saturation/value gates enter the histogram, which is
    /// smoothed circularly with the kernel [¼ ½ ¼] and normalized to a maximum of 255; learn
    /// from a *noisy* sample like the images to be tracked (a clean-patch model loses the ball
    /// under noise).
    ///
    /// # Errors
    /// Empty or non-BGR image, a mask of another size, or fewer than [`MIN_MODEL_PIXELS`]
    /// usable pixels.
    pub fn learn(image: &Mat, mask: &Mat, params: ColorModelParams) -> Result<Self, VisionError> {
        validate_params(&params)?;
        check_bgr(image)?;
        if mask.empty() || mask.rows() != image.rows() || mask.cols() != image.cols() {
            return Err(VisionError::MaskSizeMismatch {
                mask_width: mask.cols(),
                mask_height: mask.rows(),
                width: image.cols(),
                height: image.rows(),
            });
        }
        let mut mask8 = Mat::default();
        if mask.typ() == core::CV_8UC1 {
            mask8 = mask.try_clone()?;
        } else if mask.channels() == 1 {
            mask.convert_to(&mut mask8, core::CV_8U, 1.0, 0.0)?;
        } else {
            imgproc::cvt_color_def(mask, &mut mask8, imgproc::COLOR_BGR2GRAY)?;
        }
        let mut ball = Mat::default();
        imgproc::threshold(&mask8, &mut ball, 0.0, 255.0, imgproc::THRESH_BINARY)?;
        let mut converted = Mat::default();
        imgproc::cvt_color_def(image, &mut converted, imgproc::COLOR_BGR2HSV)?;
        // `calcHist` takes an array of images; a bare Mat would be read as an array of rows.
        let images = Vector::<Mat>::from_iter([converted]);
        let hsv = images.get(0)?;
        let mut sv = Mat::default();
        core::in_range(&hsv, &lower(&params), &upper(&params), &mut sv)?;
        let mut usable = Mat::default();
        core::bitwise_and_def(&ball, &sv, &mut usable)?;
        let pixels = core::count_non_zero(&usable)?;
        if pixels < MIN_MODEL_PIXELS {
            return Err(VisionError::EmptyMask {
                pixels,
                needed: MIN_MODEL_PIXELS,
            });
        }
        let mut raw = Mat::default();
        imgproc::calc_hist_def(
            &images,
            &Vector::from_slice(&[0]),
            &usable,
            &mut raw,
            &Vector::from_slice(&[params.hue_bins]),
            &Vector::from_slice(&[0.0_f32, 180.0]),
        )?;
        // Circular smoothing [¼ ½ ¼] over hue: a ball whose hue sits near a bin edge would
        // otherwise lose the pixels that noise pushes into the neighbouring bin.
        let bins = params.hue_bins;
        let mut smoothed =
            Mat::new_rows_cols_with_default(bins, 1, core::CV_32F, Scalar::all(0.0))?;
        for i in 0..bins {
            let at = |k: i32| -> Result<f32, VisionError> {
                Ok(*raw.at_2d::<f32>((k + bins) % bins, 0)?)
            };
            *smoothed.at_2d_mut::<f32>(i, 0)? =
                0.25 * at(i - 1)? + 0.5 * at(i)? + 0.25 * at(i + 1)?;
        }
        let mut histogram = Mat::default();
        core::normalize(
            &smoothed,
            &mut histogram,
            0.0,
            255.0,
            core::NORM_MINMAX,
            -1,
            &core::no_array(),
        )?;
        // Mean brightness of the ball's interior (the mask eroded by one pixel, so that the
        // anti-aliased rim does not pull it down).
        let kernel =
            imgproc::get_structuring_element_def(imgproc::MORPH_ELLIPSE, core::Size::new(3, 3))?;
        let mut interior = Mat::default();
        imgproc::erode_def(&usable, &mut interior, &kernel)?;
        let inner = if core::count_non_zero(&interior)? >= MIN_MODEL_PIXELS {
            &interior
        } else {
            &usable
        };
        let value_mean = core::mean(&hsv, inner)?[2];
        Ok(Self {
            params,
            histogram,
            value_mean,
        })
    }

    /// The parameters the model was learned with.
    pub fn params(&self) -> &ColorModelParams {
        &self.params
    }

    /// The normalized hue histogram (CV_32F, `hue_bins` × 1, maximum 255).
    pub fn histogram(&self) -> &Mat {
        &self.histogram
    }

    /// Mean brightness (HSV value, 0–255) of the ball in the sample.
    pub fn value_mean(&self) -> Real {
        self.value_mean
    }

    /// Lower HSV bound of the saturation/value gate.
    pub(crate) fn lower(&self) -> Scalar {
        lower(&self.params)
    }

    /// Upper HSV bound of the saturation/value gate.
    pub(crate) fn upper(&self) -> Scalar {
        upper(&self.params)
    }

    /// Saves the model as an OpenCV FileStorage file (`.yml`, `.yaml` or `.xml`).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), VisionError> {
        let mut fs = storage::open_write(path.as_ref())?;
        fs.write_str("kind", "otg-servo hue histogram colour model")?;
        fs.write_i32("hue_bins", self.params.hue_bins)?;
        fs.write_i32("saturation_min", i32::from(self.params.saturation_min))?;
        fs.write_i32("value_min", i32::from(self.params.value_min))?;
        fs.write_i32("value_max", i32::from(self.params.value_max))?;
        fs.write_f64("value_mean", self.value_mean)?;
        fs.write_mat("hue_histogram", &self.histogram)?;
        fs.release()?;
        Ok(())
    }

    /// Loads a model written by [`Self::save`].
    ///
    /// # Errors
    /// Missing file, missing field, or a histogram whose size disagrees with `hue_bins`.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, VisionError> {
        let path = path.as_ref();
        let fs = storage::open_read(path, "an OpenCV FileStorage colour model")?;
        let byte = |field: &'static str| -> Result<u8, VisionError> {
            let v = storage::int(&fs, path, field)?;
            u8::try_from(v).map_err(|_| VisionError::BadField {
                path: path.to_path_buf(),
                field,
                expected: "an integer in 0..=255",
                got: v.to_string(),
            })
        };
        let params = ColorModelParams {
            hue_bins: storage::int(&fs, path, "hue_bins")?,
            saturation_min: byte("saturation_min")?,
            value_min: byte("value_min")?,
            value_max: byte("value_max")?,
        };
        validate_params(&params)?;
        let value_mean = storage::real(&fs, path, "value_mean")?;
        let values = storage::matrix(&fs, path, "hue_histogram")?;
        if values.len() != params.hue_bins as usize {
            return Err(VisionError::BadField {
                path: path.to_path_buf(),
                field: "hue_histogram",
                expected: "hue_bins values",
                got: format!("{} values for {} bins", values.len(), params.hue_bins),
            });
        }
        let mut histogram =
            Mat::new_rows_cols_with_default(params.hue_bins, 1, core::CV_32F, Scalar::all(0.0))?;
        for (i, v) in values.iter().enumerate() {
            *histogram.at_2d_mut::<f32>(i as i32, 0)? = *v as f32;
        }
        Ok(Self {
            params,
            histogram,
            value_mean,
        })
    }
}

fn validate_params(p: &ColorModelParams) -> Result<(), VisionError> {
    if !(1..=180).contains(&p.hue_bins) {
        return Err(VisionError::InvalidParameter {
            field: "hue_bins",
            value: Real::from(p.hue_bins),
            reason: "must be in 1..=180",
        });
    }
    if p.value_min > p.value_max {
        return Err(VisionError::InvalidParameter {
            field: "value_min",
            value: Real::from(p.value_min),
            reason: "must not exceed value_max",
        });
    }
    Ok(())
}

fn lower(p: &ColorModelParams) -> Scalar {
    Scalar::new(
        0.0,
        Real::from(p.saturation_min),
        Real::from(p.value_min),
        0.0,
    )
}

fn upper(p: &ColorModelParams) -> Scalar {
    Scalar::new(180.0, 255.0, Real::from(p.value_max), 0.0)
}
