//! Every model algorithm runs without touching the heap (the 1 kHz cycle contract).
//!
//! A counting global allocator counts allocations made on the current thread while a
//! thread-local flag is set (tests run on several threads).

mod alloc_support;
use alloc_support::heap_operations;

mod model_support;

use model_support::{models, random_state, rng};
use nalgebra::Matrix6xX;
use otg_servo::model::{
    Data, ReferenceFrame, aba, compute_all_terms, compute_frame_jacobian, crba, forward_kinematics,
    forward_kinematics_acceleration, forward_kinematics_velocity, frame_acceleration,
    frame_classical_acceleration, frame_jacobian, frame_placement, frame_velocity,
    generalized_gravity, mass_matrix_factorize, mass_matrix_inverse, mass_matrix_solve,
    nonlinear_effects, rnea,
};

#[test]
fn no_algorithm_allocates() {
    for (name, model) in models() {
        let mut d = Data::new(&model);
        let nv = model.nv();
        let mut j = Matrix6xX::zeros(nv);
        let mut r = rng(11);
        let frame = model.last_link_frame();
        for _ in 0..20 {
            let (q, v, a) = random_state(&model, &mut r);
            let mut x = a.clone();
            let n = heap_operations(|| {
                forward_kinematics(&model, &mut d, &q).unwrap();
                std::hint::black_box(frame_placement(&model, &d, frame));
                forward_kinematics_velocity(&model, &mut d, &q, &v).unwrap();
                std::hint::black_box(frame_velocity(&model, &d, frame, ReferenceFrame::Local));
                forward_kinematics_acceleration(&model, &mut d, &q, &v, &a).unwrap();
                std::hint::black_box(frame_acceleration(&model, &d, frame, ReferenceFrame::World));
                for rf in [
                    ReferenceFrame::World,
                    ReferenceFrame::Local,
                    ReferenceFrame::LocalWorldAligned,
                ] {
                    frame_jacobian(&model, &d, frame, rf, &mut j).unwrap();
                }
                compute_frame_jacobian(
                    &model,
                    &mut d,
                    &q,
                    frame,
                    ReferenceFrame::LocalWorldAligned,
                )
                .unwrap();
                std::hint::black_box(rnea(&model, &mut d, &q, &v, &a).unwrap());
                std::hint::black_box(nonlinear_effects(&model, &mut d, &q, &v).unwrap());
                std::hint::black_box(generalized_gravity(&model, &mut d, &q).unwrap());
                std::hint::black_box(crba(&model, &mut d, &q).unwrap());
                mass_matrix_factorize(&model, &mut d).unwrap();
                mass_matrix_solve(&model, &d, &mut x).unwrap();
                std::hint::black_box(mass_matrix_inverse(&model, &mut d, &q).unwrap());
                std::hint::black_box(aba(&model, &mut d, &q, &v, &a).unwrap());
                // The whole per-cycle update of the controller.
                compute_all_terms(&model, &mut d, &q, &v).unwrap();
                frame_jacobian(&model, &d, frame, ReferenceFrame::LocalWorldAligned, &mut j)
                    .unwrap();
                std::hint::black_box(frame_classical_acceleration(&model, &d, frame));
                // Errors are allocation-free too.
                assert!(rnea(&model, &mut d, &q[1..], &v, &a).is_err());
            });
            assert_eq!(n, 0, "{name}: {n} heap operations in the algorithms");
        }
    }
}
