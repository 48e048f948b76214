//! `otg-servo dynamics --urdf PATH [--frame NAME]`: the robot model as a line-oriented tool.
//!
//! Reads one JSON object per stdin line, `{"q":[..], "v":[..], "a":[..]}` (`v`, `a` default to
//! zeros), and writes one JSON object per line:
//! `M` (nv×nv, rows), `nle`, `gravity`, `tau` (= rnea(q, v, a)), `frame`
//! (`{"translation":[3], "rotation":[[3],[3],[3]]}` in the base frame), `jacobian` (6×nv rows,
//! linear x y z then angular x y z, LOCAL_WORLD_ALIGNED) and `jdot_qdot` (6, same convention).
//! A bad line gets `{"error":"..."}` and the tool goes on; blank lines are skipped.

use std::io::{BufRead, Write};
use std::path::PathBuf;

use anyhow::Context;
use nalgebra::{DMatrix, Matrix6xX};
use otg_servo::model::{
    Data, FrameId, Model, ReferenceFrame, compute_all_terms, frame_classical_acceleration,
    frame_jacobian, frame_placement, rnea,
};
use serde::Deserialize;
use serde_json::{Value, json};

/// Arguments of `otg-servo dynamics`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// URDF file of the robot.
    #[arg(long)]
    pub urdf: PathBuf,
    /// Frame (link or joint name) for `frame`, `jacobian` and `jdot_qdot`; default: the URDF's
    /// last link.
    #[arg(long)]
    pub frame: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Request {
    q: Vec<f64>,
    #[serde(default)]
    v: Option<Vec<f64>>,
    #[serde(default)]
    a: Option<Vec<f64>>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

struct Tool {
    model: Model,
    data: Data,
    frame: FrameId,
    jacobian: Matrix6xX<f64>,
}

impl Tool {
    fn answer(&mut self, line: &str) -> Result<Value, String> {
        let req: Request = serde_json::from_str(line).map_err(|e| format!("bad request: {e}"))?;
        let n = self.model.nv();
        let zeros = vec![0.0; n];
        let v = req.v.unwrap_or_else(|| zeros.clone());
        let a = req.a.unwrap_or(zeros);
        let (model, data) = (&self.model, &mut self.data);
        compute_all_terms(model, data, &req.q, &v).map_err(|e| e.to_string())?;
        frame_jacobian(
            model,
            data,
            self.frame,
            ReferenceFrame::LocalWorldAligned,
            &mut self.jacobian,
        )
        .map_err(|e| e.to_string())?;
        let x = frame_placement(model, data, self.frame);
        let acc = frame_classical_acceleration(model, data, self.frame);
        let m = rows(data.mass_matrix());
        let nle: Vec<f64> = data.nle().iter().copied().collect();
        let g: Vec<f64> = data.gravity_torque().iter().copied().collect();
        let tau: Vec<f64> = rnea(model, data, &req.q, &v, &a)
            .map_err(|e| e.to_string())?
            .iter()
            .copied()
            .collect();
        let jac: Vec<Vec<f64>> = (0..6)
            .map(|i| self.jacobian.row(i).iter().copied().collect())
            .collect();
        let rot: Vec<Vec<f64>> = (0..3)
            .map(|i| x.rotation.row(i).iter().copied().collect())
            .collect();
        Ok(json!({
            "M": m,
            "nle": nle,
            "gravity": g,
            "tau": tau,
            "frame": { "translation": [x.translation.x, x.translation.y, x.translation.z], "rotation": rot },
            "jacobian": jac,
            "jdot_qdot": [acc.linear.x, acc.linear.y, acc.linear.z, acc.angular.x, acc.angular.y, acc.angular.z],
        }))
    }
}

/// Runs the tool on stdin / stdout.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let model =
        Model::from_urdf(&args.urdf).with_context(|| format!("loading {}", args.urdf.display()))?;
    let frame = match &args.frame {
        Some(name) => model.frame_id(name)?,
        None => model.last_link_frame(),
    };
    let data = Data::new(&model);
    let jacobian = Matrix6xX::zeros(model.nv());
    let mut tool = Tool {
        model,
        data,
        frame,
        jacobian,
    };
    let stdin = std::io::stdin();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    for line in stdin.lock().lines() {
        let line = line.context("reading stdin")?;
        if line.trim().is_empty() {
            continue;
        }
        let reply = tool.answer(&line).unwrap_or_else(|e| json!({ "error": e }));
        writeln!(out, "{reply}")?;
        out.flush()?;
    }
    Ok(())
}
