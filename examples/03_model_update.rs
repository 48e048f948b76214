//! The controller's per-cycle model update on the LWR IV, once: load the URDF, then
//! `compute_all_terms` + frame Jacobian + J̇q̇, and print the pieces the task-space QP uses.
//!
//! `cargo run --release --example 03_model_update`

use nalgebra::Matrix6xX;
use otg_servo::model::{
    Data, Model, ReferenceFrame, compute_all_terms, frame_classical_acceleration, frame_jacobian,
    frame_placement,
};

fn main() -> anyhow::Result<()> {
    let model = Model::from_urdf(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/kuka_lwr4/kuka_lwr4.urdf"
    ))?;
    let flange = model.frame_id("lwr_flange")?;
    let mut data = Data::new(&model); // all buffers, once
    let mut jacobian = Matrix6xX::zeros(model.nv());

    let q = [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0];
    let v = [0.1, -0.2, 0.3, 0.1, -0.5, 0.2, 0.4];
    // Every cycle (no allocation):
    compute_all_terms(&model, &mut data, &q, &v)?;
    frame_jacobian(
        &model,
        &data,
        flange,
        ReferenceFrame::LocalWorldAligned,
        &mut jacobian,
    )?;
    let jdot_qdot = frame_classical_acceleration(&model, &data, flange);
    let pose = frame_placement(&model, &data, flange);

    println!("joints: {:?}", model.joint_names());
    println!("flange position [m]: {:.4?}", pose.translation.as_slice());
    println!("g(q) [N m]:    {:.3?}", data.gravity_torque().as_slice());
    println!("h(q, v) [N m]: {:.3?}", data.nle().as_slice());
    println!(
        "diag M(q) [kg m^2]: {:.4?}",
        data.mass_matrix().diagonal().as_slice()
    );
    println!("J (LOCAL_WORLD_ALIGNED), rows v_x v_y v_z w_x w_y w_z:");
    for i in 0..6 {
        let row: Vec<f64> = jacobian.row(i).iter().copied().collect();
        println!("  {row:7.3?}");
    }
    println!("J̇q̇ linear [m/s^2]: {:.4?}", jdot_qdot.linear.as_slice());
    Ok(())
}
