//! `otg-servo learn-model` and `otg-servo track`: the vision stage's tools for recorded
//! frames and real calibration files.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use opencv::core::Mat;
use opencv::imgcodecs;
use opencv::prelude::*;
use otg_servo::vision::{
    BallTracker, ColorModel, ColorModelParams, StereoFrame, StereoRig, TrackerConfig, Verdict,
};
use serde::Serialize;

/// `learn-model --image IMG --mask MASK --out MODEL.yml`.
pub fn learn_model(image: &Path, mask: &Path, out: &Path) -> anyhow::Result<()> {
    let img = read(image, imgcodecs::IMREAD_COLOR)?;
    let msk = read(mask, imgcodecs::IMREAD_GRAYSCALE)?;
    let model = ColorModel::learn(&img, &msk, ColorModelParams::default())
        .with_context(|| format!("learning the colour model from {}", image.display()))?;
    model
        .save(out)
        .with_context(|| format!("writing {}", out.display()))?;
    println!(
        "wrote {} (ball brightness {:.0})",
        out.display(),
        model.value_mean()
    );
    Ok(())
}

fn read(path: &Path, flags: i32) -> anyhow::Result<Mat> {
    if !path.is_file() {
        bail!("image not found: {}", path.display());
    }
    let m =
        imgcodecs::imread(path, flags).with_context(|| format!("reading {}", path.display()))?;
    if m.empty() {
        bail!("cannot decode image {}", path.display());
    }
    Ok(m)
}

#[derive(Serialize)]
struct Line {
    valid: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    position: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pixel_left: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pixel_right: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<String>,
}

/// `track --rig RIG.yml --model MODEL.yml LEFT RIGHT [LEFT RIGHT ...]`: one JSON line per pair.
/// Pairs are taken as consecutive frames at 60 Hz (so the search window and the jump gate
/// apply); an unreadable image gives an invalid line naming it.
pub fn track(rig: &Path, model: &Path, images: &[PathBuf]) -> anyhow::Result<()> {
    if images.is_empty() || !images.len().is_multiple_of(2) {
        bail!(
            "expected LEFT RIGHT image pairs, got {} path(s)",
            images.len()
        );
    }
    let rig =
        StereoRig::load_opencv(rig).with_context(|| format!("loading rig {}", rig.display()))?;
    let model =
        ColorModel::load(model).with_context(|| format!("loading model {}", model.display()))?;
    let mut tracker = BallTracker::new(rig, model, TrackerConfig::default())?;
    for (k, pair) in images.chunks(2).enumerate() {
        let t = k as f64 / 60.0;
        let line = match (
            read(&pair[0], imgcodecs::IMREAD_COLOR),
            read(&pair[1], imgcodecs::IMREAD_COLOR),
        ) {
            (Ok(left), Ok(right)) => {
                let frame = StereoFrame::from_images(k as u64, t, left, right);
                match tracker.track(&frame) {
                    Ok(out) => {
                        let p = out.measurement.position;
                        let reason = match out.verdict {
                            Verdict::Valid => None,
                            Verdict::Rejected(r) => Some(r.to_string()),
                        };
                        Line {
                            valid: out.measurement.valid,
                            position: out.measurement.valid.then_some([p.x, p.y, p.z]),
                            pixel_left: out.pixel_left,
                            pixel_right: out.pixel_right,
                            reason,
                        }
                    }
                    Err(e) => invalid(e.to_string()),
                }
            }
            (Err(e), _) | (_, Err(e)) => invalid(format!("{e:#}")),
        };
        println!("{}", serde_json::to_string(&line)?);
    }
    Ok(())
}

fn invalid(reason: String) -> Line {
    Line {
        valid: false,
        position: None,
        pixel_left: None,
        pixel_right: None,
        reason: Some(reason),
    }
}
