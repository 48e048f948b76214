//! Identities of the rigid-body algorithms on seeded random states (LWR, LWR with armature,
//! branched two-arm robot). Cases: `OTG_SERVO_MODEL_CASES` (default 200 per robot).

mod model_support;

use model_support::{cases, models, random_state, rel_err, rng};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6xX, Vector3};
use otg_servo::model::{
    Data, Model, ReferenceFrame, aba, compute_all_terms, crba, forward_kinematics,
    forward_kinematics_acceleration, forward_kinematics_velocity, frame_classical_acceleration,
    frame_jacobian, frame_placement, frame_velocity, generalized_gravity, mass_matrix_factorize,
    mass_matrix_inverse, mass_matrix_solve, nonlinear_effects, rnea,
};

fn n_cases() -> usize {
    cases("MODEL", 200)
}

fn zeros(n: usize) -> Vec<f64> {
    vec![0.0; n]
}

#[test]
fn nle_and_gravity_are_rnea_special_cases() {
    for (name, model) in models() {
        let mut d = Data::new(&model);
        let mut r = rng(1);
        let n = model.nv();
        for _ in 0..n_cases() {
            let (q, v, _) = random_state(&model, &mut r);
            let tau0 = rnea(&model, &mut d, &q, &v, &zeros(n))
                .unwrap()
                .as_slice()
                .to_vec();
            let nle = nonlinear_effects(&model, &mut d, &q, &v)
                .unwrap()
                .as_slice()
                .to_vec();
            assert!(rel_err(&nle, &tau0) < 1e-13, "{name}: nle != rnea(q,v,0)");
            let g0 = rnea(&model, &mut d, &q, &zeros(n), &zeros(n))
                .unwrap()
                .as_slice()
                .to_vec();
            let g = generalized_gravity(&model, &mut d, &q)
                .unwrap()
                .as_slice()
                .to_vec();
            assert!(rel_err(&g, &g0) < 1e-13, "{name}: g != rnea(q,0,0)");
            // The fused per-cycle update agrees with the separate algorithms.
            let m = crba(&model, &mut d, &q).unwrap().clone();
            compute_all_terms(&model, &mut d, &q, &v).unwrap();
            assert!(
                rel_err(d.nle().as_slice(), &nle) < 1e-13,
                "{name}: all_terms nle"
            );
            assert!(
                rel_err(d.gravity_torque().as_slice(), &g) < 1e-13,
                "{name}: all_terms g"
            );
            assert!(
                rel_err(d.mass_matrix().as_slice(), m.as_slice()) < 1e-14,
                "{name}: all_terms M"
            );
        }
    }
}

#[test]
fn mass_matrix_is_spd_and_matches_rnea_columns() {
    for (name, model) in models() {
        let mut d = Data::new(&model);
        let mut r = rng(2);
        let n = model.nv();
        for _ in 0..n_cases() {
            let (q, _, _) = random_state(&model, &mut r);
            let m = crba(&model, &mut d, &q).unwrap().clone();
            assert!(
                (&m - m.transpose()).abs().max() == 0.0,
                "{name}: M not symmetric"
            );
            let eig = m.clone().symmetric_eigen().eigenvalues;
            assert!(eig.min() > 0.0, "{name}: M not positive definite: {eig}");
            // Column i of M = rnea(q, 0, e_i) − g(q): CRBA against an independent algorithm.
            let g = generalized_gravity(&model, &mut d, &q).unwrap().clone();
            for i in 0..n {
                let mut e = zeros(n);
                e[i] = 1.0;
                let col = rnea(&model, &mut d, &q, &zeros(n), &e).unwrap() - &g;
                let err = rel_err(col.as_slice(), m.column(i).as_slice());
                assert!(
                    err < 1e-12,
                    "{name}: M column {i} differs from RNEA by {err:e}"
                );
            }
            // M⁻¹ from the factorization.
            let minv = mass_matrix_inverse(&model, &mut d, &q).unwrap().clone();
            let eye = &m * &minv;
            let err = (eye - DMatrix::<f64>::identity(n, n)).abs().max();
            let cond = eig.max() / eig.min();
            assert!(
                err < 1e-14 * cond.max(1.0) * 10.0,
                "{name}: M·M⁻¹ − I = {err:e} (cond {cond:e})"
            );
        }
    }
}

#[test]
fn aba_inverts_rnea_and_the_mass_matrix() {
    for (name, model) in models() {
        let mut d = Data::new(&model);
        let mut r = rng(3);
        let mut worst = 0.0f64;
        for _ in 0..n_cases() {
            let (q, v, a) = random_state(&model, &mut r);
            let tau: Vec<f64> = a.iter().map(|x| 4.0 * x).collect();
            let ddq = aba(&model, &mut d, &q, &v, &tau)
                .unwrap()
                .as_slice()
                .to_vec();
            let back = rnea(&model, &mut d, &q, &v, &ddq)
                .unwrap()
                .as_slice()
                .to_vec();
            let e1 = rel_err(&back, &tau);
            // M·q̈ + h = τ
            let m = crba(&model, &mut d, &q).unwrap().clone();
            let h = nonlinear_effects(&model, &mut d, &q, &v).unwrap().clone();
            let lhs = &m * DVector::from_column_slice(&ddq) + h.clone();
            let e2 = rel_err(lhs.as_slice(), &tau);
            // and the Cholesky solve gives the same q̈.
            mass_matrix_factorize(&model, &mut d).unwrap();
            let mut x: Vec<f64> = tau.iter().zip(h.iter()).map(|(t, h)| t - h).collect();
            mass_matrix_solve(&model, &d, &mut x).unwrap();
            let e3 = rel_err(&x, &ddq);
            worst = worst.max(e1).max(e2);
            assert!(
                e1 < 1e-9 && e2 < 1e-9,
                "{name}: rnea(aba) err {e1:e}, M·aba+h err {e2:e}"
            );
            assert!(e3 < 1e-8, "{name}: Cholesky solve vs ABA {e3:e}");
        }
        eprintln!("{name}: worst ABA round-trip relative error {worst:e}");
    }
}

/// Angular velocity from two rotations h apart on each side: log(R₊ R₋ᵀ) / 2h (base axes), with
/// log(R) ≈ vee(R − Rᵀ)/2 (sin θ · axis; exact to θ³ for the tiny angles here, where an acos-based
/// logarithm would lose half the digits).
fn angular_fd(rp: &Matrix3<f64>, rm: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    let r = rp * rm.transpose();
    Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) / (4.0 * h)
}

fn step(q: &[f64], v: &[f64], h: f64) -> Vec<f64> {
    q.iter().zip(v).map(|(q, v)| q + h * v).collect()
}

#[test]
fn jacobian_times_v_is_the_finite_differenced_frame_velocity() {
    let h = 1e-6;
    for (name, model) in models() {
        let mut d = Data::new(&model);
        let mut r = rng(4);
        let n = model.nv();
        let mut j = Matrix6xX::zeros(n);
        for _ in 0..n_cases() {
            let (q, v, _) = random_state(&model, &mut r);
            for frame_index in 0..model.frames().len() {
                let frame = otg_servo::model::FrameId(frame_index);
                forward_kinematics(&model, &mut d, &step(&q, &v, h)).unwrap();
                let xp = frame_placement(&model, &d, frame);
                forward_kinematics(&model, &mut d, &step(&q, &v, -h)).unwrap();
                let xm = frame_placement(&model, &d, frame);
                let lin_fd = (xp.translation - xm.translation) / (2.0 * h);
                let ang_fd = angular_fd(&xp.rotation, &xm.rotation, h);
                forward_kinematics_velocity(&model, &mut d, &q, &v).unwrap();
                let x = frame_placement(&model, &d, frame);
                for rf in [
                    ReferenceFrame::LocalWorldAligned,
                    ReferenceFrame::Local,
                    ReferenceFrame::World,
                ] {
                    frame_jacobian(&model, &d, frame, rf, &mut j).unwrap();
                    let jv = &j * DVector::from_column_slice(&v);
                    let tw = frame_velocity(&model, &d, frame, rf);
                    let tw6 = [
                        tw.linear.x,
                        tw.linear.y,
                        tw.linear.z,
                        tw.angular.x,
                        tw.angular.y,
                        tw.angular.z,
                    ];
                    assert!(
                        rel_err(jv.as_slice(), &tw6) < 1e-13,
                        "{name}: J·v != frame velocity ({rf:?})"
                    );
                    // Finite differences, in the frame asked for.
                    let (lin, ang) = match rf {
                        ReferenceFrame::LocalWorldAligned => (lin_fd, ang_fd),
                        ReferenceFrame::Local => {
                            (x.rotation.tr_mul(&lin_fd), x.rotation.tr_mul(&ang_fd))
                        }
                        ReferenceFrame::World => (lin_fd - ang_fd.cross(&x.translation), ang_fd),
                    };
                    let fd = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
                    let err = rel_err(jv.as_slice(), &fd);
                    assert!(
                        err < 1e-7,
                        "{name} frame {frame_index} {rf:?}: J·v vs finite difference {err:e}: {jv} vs {fd:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn jdot_qdot_is_the_finite_differenced_jacobian_velocity() {
    let h = 1e-6;
    for (name, model) in models() {
        let mut d = Data::new(&model);
        let mut r = rng(5);
        let n = model.nv();
        let mut j = Matrix6xX::zeros(n);
        let vv = |j: &Matrix6xX<f64>, v: &[f64]| j * DVector::from_column_slice(v);
        for _ in 0..n_cases() {
            let (q, v, _) = random_state(&model, &mut r);
            let frame = model.last_link_frame();
            forward_kinematics(&model, &mut d, &step(&q, &v, h)).unwrap();
            frame_jacobian(&model, &d, frame, ReferenceFrame::LocalWorldAligned, &mut j).unwrap();
            let jp = vv(&j, &v);
            forward_kinematics(&model, &mut d, &step(&q, &v, -h)).unwrap();
            frame_jacobian(&model, &d, frame, ReferenceFrame::LocalWorldAligned, &mut j).unwrap();
            let jm = vv(&j, &v);
            let fd = (jp - jm) / (2.0 * h);
            forward_kinematics_acceleration(&model, &mut d, &q, &v, &zeros(n)).unwrap();
            let acc = frame_classical_acceleration(&model, &d, frame);
            let a6 = [
                acc.linear.x,
                acc.linear.y,
                acc.linear.z,
                acc.angular.x,
                acc.angular.y,
                acc.angular.z,
            ];
            let err = rel_err(&a6, fd.as_slice());
            assert!(err < 1e-7, "{name}: J̇q̇ vs finite difference {err:e}");
            // The fused update gives the same drift.
            compute_all_terms(&model, &mut d, &q, &v).unwrap();
            let acc2 = frame_classical_acceleration(&model, &d, frame);
            assert!(
                (acc2.linear - acc.linear).norm() + (acc2.angular - acc.angular).norm() < 1e-12
            );
        }
    }
}

fn mass(model: &Model, d: &mut Data, q: &[f64]) -> DMatrix<f64> {
    crba(model, d, q).unwrap().clone()
}

#[test]
fn mdot_minus_two_c_is_skew_symmetric() {
    // C from the Christoffel symbols of finite-differenced M: C_ij = ½ Σ_k (∂_k M_ij + ∂_j M_ik − ∂_i M_jk) q̇_k.
    // Then (a) C q̇ = h − g, (b) Ṁ − 2C is skew-symmetric, (c) q̇ᵀ Ṁ q̇ = 2 q̇ᵀ (h − g) (energy balance).
    let h = 1e-5;
    for (name, model) in models() {
        let mut d = Data::new(&model);
        let mut r = rng(6);
        let n = model.nv();
        for _ in 0..n_cases().div_ceil(4) {
            let (q, v, _) = random_state(&model, &mut r);
            let dm: Vec<DMatrix<f64>> = (0..n)
                .map(|k| {
                    let mut e = zeros(n);
                    e[k] = 1.0;
                    (mass(&model, &mut d, &step(&q, &e, h))
                        - mass(&model, &mut d, &step(&q, &e, -h)))
                        / (2.0 * h)
                })
                .collect();
            let mdot = dm
                .iter()
                .zip(&v)
                .fold(DMatrix::zeros(n, n), |acc, (m, vk)| acc + m * *vk);
            let c = DMatrix::from_fn(n, n, |i, j| {
                0.5 * (0..n)
                    .map(|k| (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * v[k])
                    .sum::<f64>()
            });
            let hq = nonlinear_effects(&model, &mut d, &q, &v).unwrap().clone();
            let g = generalized_gravity(&model, &mut d, &q).unwrap().clone();
            let cv = &c * DVector::from_column_slice(&v);
            let hg = &hq - &g;
            let scale = 1.0 + hg.amax();
            assert!(
                (&cv - &hg).amax() / scale < 1e-7,
                "{name}: C q̇ != h − g ({:e})",
                (&cv - &hg).amax()
            );
            let s = &mdot - &c * 2.0;
            let skew = (&s + s.transpose()).amax() / (1.0 + mdot.amax());
            assert!(skew < 1e-7, "{name}: Ṁ − 2C not skew ({skew:e})");
            let vd = DVector::from_column_slice(&v);
            let lhs = vd.dot(&(&mdot * &vd));
            let rhs = 2.0 * vd.dot(&hg);
            assert!(
                (lhs - rhs).abs() / (1.0 + rhs.abs()) < 1e-7,
                "{name}: energy balance {lhs} vs {rhs}"
            );
        }
    }
}

#[test]
fn wrong_lengths_are_errors_not_panics() {
    let (_, model) = models().remove(0);
    let mut d = Data::new(&model);
    let q = zeros(model.nv());
    let short = zeros(model.nv() - 1);
    use otg_servo::model::DynamicsError::DimensionMismatch;
    assert!(matches!(
        rnea(&model, &mut d, &short, &q, &q),
        Err(DimensionMismatch { argument: "q", .. })
    ));
    assert!(matches!(
        aba(&model, &mut d, &q, &q, &short),
        Err(DimensionMismatch {
            argument: "tau",
            ..
        })
    ));
    assert!(matches!(
        compute_all_terms(&model, &mut d, &q, &short),
        Err(DimensionMismatch { argument: "v", .. })
    ));
    let other = Model::from_urdf(model_support::TWO_ARM).unwrap();
    let mut d_other = Data::new(&other);
    assert!(matches!(
        crba(&model, &mut d_other, &q),
        Err(DimensionMismatch {
            argument: "data (nv)",
            ..
        })
    ));
    let mut j = Matrix6xX::zeros(3);
    let frame = model.last_link_frame();
    assert!(frame_jacobian(&model, &d, frame, ReferenceFrame::Local, &mut j).is_err());
}
