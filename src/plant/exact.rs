//! The exact plant: the model's own forward dynamics (ABA) integrated with classical RK4.
//!
//! Used by the controller's closed-loop tests and timing example: the controller and the plant
//! share one model, so tracking errors come from the control law and the time discretisation
//! (zero-order hold of τ over each step), never from model mismatch.

use nalgebra::DVector;

use crate::math::Real;
use crate::model::{Data, DynamicsError, Model, aba};
use crate::osc::JointState;

/// A simulated robot that follows `M(q) q̈ + h(q, q̇) = τ` exactly (up to RK4 error).
///
/// `step` holds τ constant over the step (zero-order hold, as a real 1 kHz torque interface
/// does). No allocation after [`ExactPlant::new`].
#[derive(Clone, Debug)]
pub struct ExactPlant {
    model: Model,
    data: Data,
    state: JointState,
    /// RK4 stage buffers: positions, velocities, and the four (q̇, q̈) slopes.
    q_stage: DVector<Real>,
    v_stage: DVector<Real>,
    kq: [DVector<Real>; 4],
    kv: [DVector<Real>; 4],
    time: Real,
}

impl ExactPlant {
    /// A plant at `q0` [rad] with velocity `v0` [rad/s] (each of length `model.nv()`).
    pub fn new(model: &Model, q0: &[Real], v0: &[Real]) -> Result<Self, DynamicsError> {
        let n = model.nv();
        for (argument, x) in [("q0", q0), ("v0", v0)] {
            if x.len() != n {
                return Err(DynamicsError::DimensionMismatch {
                    argument,
                    expected: n,
                    got: x.len(),
                });
            }
        }
        let z = || DVector::zeros(n);
        Ok(Self {
            model: model.clone(),
            data: Data::new(model),
            state: JointState {
                q: DVector::from_column_slice(q0),
                v: DVector::from_column_slice(v0),
            },
            q_stage: z(),
            v_stage: z(),
            kq: [z(), z(), z(), z()],
            kv: [z(), z(), z(), z()],
            time: 0.0,
        })
    }

    /// The current joint state.
    pub fn state(&self) -> &JointState {
        &self.state
    }

    /// Simulated time since construction [s].
    pub fn time(&self) -> Real {
        self.time
    }

    /// Advances by `dt` [s] with the joint torques `tau` [N·m] held constant (RK4, one step).
    /// Hot path: no allocation.
    pub fn step(&mut self, tau: &[Real], dt: Real) -> Result<(), DynamicsError> {
        let n = self.model.nv();
        if tau.len() != n {
            return Err(DynamicsError::DimensionMismatch {
                argument: "tau",
                expected: n,
                got: tau.len(),
            });
        }
        // Stage offsets from the state: 0, dt/2, dt/2, dt along the previous slope.
        let offsets = [0.0, 0.5 * dt, 0.5 * dt, dt];
        for (s, offset) in offsets.iter().enumerate() {
            for i in 0..n {
                let (dq, dv) = if s == 0 {
                    (0.0, 0.0)
                } else {
                    (self.kq[s - 1][i], self.kv[s - 1][i])
                };
                self.q_stage[i] = self.state.q[i] + offset * dq;
                self.v_stage[i] = self.state.v[i] + offset * dv;
            }
            let a = aba(
                &self.model,
                &mut self.data,
                self.q_stage.as_slice(),
                self.v_stage.as_slice(),
                tau,
            )?;
            self.kq[s].copy_from(&self.v_stage);
            self.kv[s].copy_from(a);
        }
        for i in 0..n {
            let slope =
                |k: &[DVector<Real>; 4]| (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]) / 6.0;
            self.state.q[i] += dt * slope(&self.kq);
            self.state.v[i] += dt * slope(&self.kv);
        }
        self.time += dt;
        Ok(())
    }
}
