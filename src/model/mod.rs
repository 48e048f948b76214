//! Robot model from URDF and allocation-free rigid-body dynamics (support module).
//!
//! ```text
//! Model::from_urdf(path) ──► Model (immutable tree) ──► Data::new(&model) (all buffers)
//!   every cycle:  compute_all_terms(&model, &mut data, q, v)   // FK + M + h + g + drift
//!                 frame_placement / frame_jacobian / frame_classical_acceleration (= J̇q̇)
//!   or one at a time: forward_kinematics*, rnea, nonlinear_effects, generalized_gravity,
//!                 crba, aba, mass_matrix_factorize / _solve / _inverse
//! ```
//!
//! Conventions (Pinocchio's):
//! * `q`, `v = q̇`, `a = q̈`, `τ` are slices of length [`Model::nv`] (one coordinate per moving
//!   joint, revolute [rad] or prismatic [m]); coordinate `i` is joint `i` is body `i`.
//! * Spatial vectors are **linear first, then angular**: a twist `(v, ω)` [m/s, rad/s], a wrench
//!   `(f, n)` [N, N·m].
//! * The base frame ("world") is the URDF root link's frame, fixed. Gravity is
//!   `(0, 0, −9.81)` m/s² in it unless [`Model::set_gravity`] changes it.
//! * [`ReferenceFrame`]: `World` (spatial, base axes, base origin), `Local` (the frame's own
//!   axes and origin), `LocalWorldAligned` (origin at the frame, base axes — the task-space
//!   controller's choice; linear part = velocity of the frame origin).
//! * Jacobians are 6×nv (`Matrix6xX`), M is nv×nv (`DMatrix`), both sized in [`Data::new`].
//!
//! ```
//! use otg_servo::model::{Data, Model, ReferenceFrame, compute_all_terms, frame_classical_acceleration, frame_jacobian};
//!
//! let model = Model::from_urdf(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/kuka_lwr4/kuka_lwr4.urdf"))?;
//! let flange = model.frame_id("lwr_flange")?;
//! let mut data = Data::new(&model);
//! let mut j = nalgebra::Matrix6xX::zeros(model.nv());
//! let (q, v) = ([0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0], [0.0; 7]);
//! compute_all_terms(&model, &mut data, &q, &v)?;
//! frame_jacobian(&model, &data, flange, ReferenceFrame::LocalWorldAligned, &mut j)?;
//! let jdot_qdot = frame_classical_acceleration(&model, &data, flange);
//! assert!((data.gravity_torque()[1] + 28.94).abs() < 0.01); // A2 holds the arm [N m]
//! assert_eq!(jdot_qdot.linear.norm(), 0.0); // at rest
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Hot path: every algorithm is `fn(&Model, &mut Data, …)`, does not allocate, lock, log or
//! format (proved by `tests/model_alloc.rs`), and reports wrong input lengths or a singular
//! mass matrix with the `Copy` enum [`DynamicsError`]. Set-up problems are [`LoadError`]s.

mod aba;
mod all_terms;
mod cholesky;
mod crba;
mod data;
mod error;
mod frames;
mod joint_transform;
mod kinematics;
mod rnea;
mod sincos;
pub mod spatial;
mod tree;
mod urdf;

pub use aba::aba;
pub use all_terms::compute_all_terms;
pub use cholesky::{mass_matrix_factorize, mass_matrix_inverse, mass_matrix_solve};
pub use crba::crba;
pub use data::Data;
pub use error::{DynamicsError, LoadError};
pub use frames::{
    ReferenceFrame, compute_frame_jacobian, frame_acceleration, frame_classical_acceleration,
    frame_jacobian, frame_placement, frame_velocity,
};
pub use kinematics::{
    forward_kinematics, forward_kinematics_acceleration, forward_kinematics_velocity,
};
pub use rnea::{generalized_gravity, nonlinear_effects, rnea};
pub use spatial::{Force, Inertia, Motion, Transform};
pub use tree::{
    Body, CollisionShape, Frame, FrameId, FrameKind, Geometry, Joint, JointKind, JointLimits, Link,
    LinkInertial, Model, STANDARD_GRAVITY,
};
