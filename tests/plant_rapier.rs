//! The rapier plant against the model's own dynamics (ABA integrated by RK4 at a small step),
//! plus gravity compensation, the initial acceleration of an applied torque, determinism, command
//! handling and set-up errors.
//!
//! Measured deviations are printed (`cargo test --profile test-opt --test plant_rapier -- --nocapture`).

use nalgebra::SVector;
use otg_servo::model::{Data, Model, aba, generalized_gravity};
use otg_servo::plant::{
    CommandStatus, JointStops, Plant, PlantError, RapierConfig, RapierPlant, StepStatus,
};

const LWR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/kuka_lwr4/kuka_lwr4.urdf"
);

type V7 = SVector<f64, 7>;

fn lwr() -> Model {
    match Model::from_urdf(LWR) {
        Ok(m) => m,
        Err(e) => panic!("cannot load {LWR}: {e}"),
    }
}

fn plant(model: &Model, config: RapierConfig<7>, q0: &V7, v0: &V7) -> RapierPlant<7> {
    match RapierPlant::<7>::new(model, config, q0, v0) {
        Ok(p) => p,
        Err(e) => panic!("cannot build the plant: {e}"),
    }
}

/// The reference: q̈ = ABA(q, q̇, τ) integrated by classic RK4 at step `h`.
struct Rk4 {
    data: Data,
    q: V7,
    v: V7,
}

impl Rk4 {
    fn new(model: &Model, q: V7, v: V7) -> Self {
        Self {
            data: Data::new(model),
            q,
            v,
        }
    }

    fn acc(&mut self, model: &Model, q: &V7, v: &V7, tau: &V7) -> V7 {
        match aba(
            model,
            &mut self.data,
            q.as_slice(),
            v.as_slice(),
            tau.as_slice(),
        ) {
            Ok(a) => V7::from_column_slice(a.as_slice()),
            Err(e) => panic!("aba failed: {e}"),
        }
    }

    fn step(&mut self, model: &Model, tau: &V7, h: f64) {
        let (q, v) = (self.q, self.v);
        let a1 = self.acc(model, &q, &v, tau);
        let (q2, v2) = (q + v * (h / 2.0), v + a1 * (h / 2.0));
        let a2 = self.acc(model, &q2, &v2, tau);
        let (q3, v3) = (q + v2 * (h / 2.0), v + a2 * (h / 2.0));
        let a3 = self.acc(model, &q3, &v3, tau);
        let (q4, v4) = (q + v3 * h, v + a3 * h);
        let a4 = self.acc(model, &q4, &v4, tau);
        self.q = q + (v + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0);
        self.v = v + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0);
    }
}

fn max_abs(x: &V7) -> f64 {
    x.amax()
}

/// Deviation of the rapier plant from ABA + RK4 (0.1 ms) in free motion from rest under gravity,
/// zero torque: max |Δq| [rad] up to each of `checkpoints` [steps], and the largest joint travel.
fn free_motion_deviation(
    model: &Model,
    q0: V7,
    substeps: usize,
    checkpoints: &[usize],
) -> (Vec<f64>, f64) {
    let config = RapierConfig::<7> {
        substeps,
        joint_stops: JointStops::None,
        ..RapierConfig::default()
    };
    let mut p = plant(model, config, &q0, &V7::zeros());
    let mut r = Rk4::new(model, q0, V7::zeros());
    let zero = V7::zeros();
    let (mut dq, mut travel) = (0.0f64, 0.0f64);
    let mut out = Vec::new();
    let last = checkpoints.iter().copied().max().unwrap_or(0);
    for k in 1..=last {
        assert_eq!(p.command(&zero), CommandStatus::Applied);
        assert_eq!(p.step(), StepStatus::Ok);
        for _ in 0..10 {
            r.step(model, &zero, 1e-4);
        }
        let m = p.measurement();
        assert!((m.time - k as f64 * 1e-3).abs() < 1e-12);
        dq = dq.max(max_abs(&(m.q - r.q)));
        travel = travel.max(max_abs(&(r.q - q0)));
        if checkpoints.contains(&k) {
            out.push(dq);
        }
    }
    (out, travel)
}

#[test]
fn free_motion_from_rest_matches_aba_rk4_over_one_second() {
    // With an armature of 0.05 kg·m² per joint (a rotor-like inertia, set in the model and taken
    // over by the plant) the free fall is moderate: the arm swings down through ~3 rad at up to
    // ~6 rad/s within 1 s.
    let mut model = lwr();
    if let Err(e) = model.set_armature(&[0.05; 7]) {
        panic!("armature: {e}");
    }
    let q0 = V7::from_column_slice(&[0.0, 1.57, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let (d4, travel) = free_motion_deviation(&model, q0, 4, &[250, 1000]);
    let (d16, _) = free_motion_deviation(&model, q0, 16, &[250, 1000]);
    println!(
        "free fall, armature 0.05: max |Δq| up to 0.25 s / 1 s = {:.2e} / {:.2e} rad (4 substeps), {:.2e} / {:.2e} rad (16 substeps); travel {travel:.2} rad",
        d4[0], d4[1], d16[0], d16[1]
    );
    assert!(travel > 1.0, "the arm did move");
    assert!(d4[1] < 5e-3, "4 substeps: {:e} rad over 1 s", d4[1]);
    // First-order convergence to the model's dynamics: a modelling error would not shrink.
    assert!(
        d16[1] < d4[1] / 3.0,
        "16 substeps: {:e} vs {:e}",
        d16[1],
        d4[1]
    );
}

#[test]
fn free_fall_without_armature_converges_to_the_model() {
    // The CAD model alone (no armature): diag(M) at A6 is ~1e-4 kg·m², so the falling arm whips
    // the wrist to ~50 rad/s within 1 s and any first-order integrator drifts visibly; the plant
    // still converges to the model as the substep shrinks.
    let model = lwr();
    let q0 = V7::from_column_slice(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]);
    let (d4, travel) = free_motion_deviation(&model, q0, 4, &[100, 250, 1000]);
    let (d16, _) = free_motion_deviation(&model, q0, 16, &[100, 250, 1000]);
    println!(
        "free fall, no armature: max |Δq| up to 0.1 / 0.25 / 1 s = {:.2e} / {:.2e} / {:.2e} rad (4 substeps), {:.2e} / {:.2e} / {:.2e} rad (16 substeps); travel {travel:.2} rad",
        d4[0], d4[1], d4[2], d16[0], d16[1], d16[2]
    );
    assert!(d4[1] < 2e-3, "4 substeps, 0.25 s: {:e} rad", d4[1]);
    for k in 0..3 {
        assert!(
            d16[k] < d4[k] / 3.0,
            "checkpoint {k}: {:e} vs {:e}",
            d16[k],
            d4[k]
        );
    }
}

#[test]
fn gravity_compensation_holds_the_pose() {
    let model = lwr();
    let mut data = Data::new(&model);
    for q0 in [
        V7::from_column_slice(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]),
        V7::from_column_slice(&[0.4, -0.9, 0.7, 1.3, -1.1, -0.5, 2.0]),
    ] {
        let mut p = plant(&model, RapierConfig::default(), &q0, &V7::zeros());
        let mut drift = 0.0f64;
        for _ in 0..1000 {
            let m = p.measurement();
            let g = match generalized_gravity(&model, &mut data, m.q.as_slice()) {
                Ok(g) => V7::from_column_slice(g.as_slice()),
                Err(e) => panic!("gravity: {e}"),
            };
            assert_eq!(p.command(&g), CommandStatus::Applied);
            assert_eq!(p.step(), StepStatus::Ok);
            drift = drift.max(max_abs(&(p.measurement().q - q0)));
        }
        println!("gravity compensation at {q0:?}: max |q − q0| over 1 s = {drift:.3e} rad");
        assert!(drift < 1e-5, "drift {drift:e} rad");
    }
}

#[test]
fn a_joint_torque_gives_the_model_acceleration() {
    let model = lwr();
    let mut data = Data::new(&model);
    let q0 = V7::from_column_slice(&[0.3, 0.6, -0.2, -1.2, 0.4, 0.8, -0.3]);
    let g = match generalized_gravity(&model, &mut data, q0.as_slice()) {
        Ok(g) => V7::from_column_slice(g.as_slice()),
        Err(e) => panic!("gravity: {e}"),
    };
    let mut worst = 0.0f64;
    for j in 0..7 {
        let extra = 0.5 * model.bodies()[j].joint.limits.effort.min(10.0);
        let mut tau = g;
        tau[j] += extra;
        let expected = match aba(&model, &mut data, q0.as_slice(), &[0.0; 7], tau.as_slice()) {
            Ok(a) => V7::from_column_slice(a.as_slice()),
            Err(e) => panic!("aba: {e}"),
        };
        let mut p = plant(&model, RapierConfig::default(), &q0, &V7::zeros());
        assert_eq!(p.command(&tau), CommandStatus::Applied);
        assert_eq!(p.step(), StepStatus::Ok);
        let measured = p.measurement().v / p.period();
        let rel = max_abs(&(measured - expected)) / max_abs(&expected);
        println!(
            "τ_{j} += {extra} N·m: max |q̈_rapier − M⁻¹τ| / max |M⁻¹τ| = {rel:.3e} (|q̈| up to {:.3e} rad/s²)",
            max_abs(&expected)
        );
        worst = worst.max(rel);
    }
    assert!(worst < 1e-2, "worst relative acceleration error {worst:e}");
}

fn run_profile(model: &Model) -> Vec<(f64, V7, V7)> {
    let q0 = V7::from_column_slice(&[0.1, 0.5, -0.1, -1.0, 0.2, 0.7, 0.0]);
    let mut p = plant(model, RapierConfig::default(), &q0, &V7::zeros());
    let mut log = Vec::with_capacity(500);
    for k in 0..500 {
        let t = k as f64 * 1e-3;
        let tau = V7::from_fn(|j, _| (3.0 + j as f64) * (7.0 * t + j as f64).sin());
        p.command(&tau);
        assert_eq!(p.step(), StepStatus::Ok);
        let m = p.measurement();
        log.push((m.time, m.q, m.v));
    }
    log
}

#[test]
fn two_runs_are_bit_identical() {
    let model = lwr();
    let a = run_profile(&model);
    let b = run_profile(&model);
    assert_eq!(a.len(), b.len());
    for ((ta, qa, va), (tb, qb, vb)) in a.iter().zip(&b) {
        assert_eq!(ta.to_bits(), tb.to_bits());
        for j in 0..7 {
            assert_eq!(qa[j].to_bits(), qb[j].to_bits(), "q[{j}] at t = {ta}");
            assert_eq!(va[j].to_bits(), vb[j].to_bits(), "v[{j}] at t = {ta}");
        }
    }
    // The run did move (a determinism test of a robot at rest would prove nothing).
    let last = a.last().map(|x| x.1).unwrap_or_else(V7::zeros);
    assert!(max_abs(&(last - a[0].1)) > 1e-2);
}

#[test]
fn commands_are_clamped_or_refused() {
    let model = lwr();
    let q0 = V7::from_column_slice(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]);
    let mut p = plant(&model, RapierConfig::default(), &q0, &V7::zeros());
    let mut tau = V7::zeros();
    tau[1] = 500.0;
    tau[5] = -100.0;
    assert_eq!(
        p.command(&tau),
        CommandStatus::Saturated {
            joints: (1 << 1) | (1 << 5)
        }
    );
    assert_eq!(p.step(), StepStatus::Ok);
    let m = p.measurement();
    assert_eq!(m.tau[1], 176.0);
    assert_eq!(m.tau[5], -38.0);
    let mut bad = V7::zeros();
    bad[3] = f64::NAN;
    assert_eq!(p.command(&bad), CommandStatus::NonFinite { joint: 3 });
    assert_eq!(p.step(), StepStatus::Ok);
    assert_eq!(
        p.measurement().tau,
        m.tau,
        "the last accepted torque is kept"
    );
    assert!((p.measurement().time - 2e-3).abs() < 1e-15);
}

#[test]
fn set_up_errors_name_the_problem() {
    let model = lwr();
    let q0 = V7::zeros();
    match RapierPlant::<6>::new(
        &model,
        RapierConfig::default(),
        &SVector::zeros(),
        &SVector::zeros(),
    ) {
        Err(PlantError::DofMismatch {
            expected: 6,
            found: 7,
            ..
        }) => {}
        other => panic!("expected DofMismatch, got {:?}", other.err()),
    }
    let mut config = RapierConfig::<7>::default();
    config.damping[2] = -1.0;
    match RapierPlant::new(&model, config, &q0, &q0) {
        Err(PlantError::InvalidConfig { field, .. }) => assert_eq!(field, "damping[2]"),
        other => panic!("expected InvalidConfig, got {:?}", other.err()),
    }
    let config = RapierConfig::<7> {
        substeps: 0,
        ..RapierConfig::default()
    };
    assert!(matches!(
        RapierPlant::new(&model, config, &q0, &q0),
        Err(PlantError::InvalidConfig { .. })
    ));
    let mut q = V7::zeros();
    q[1] = 2.5;
    match RapierPlant::new(&model, RapierConfig::default(), &q, &V7::zeros()) {
        Err(PlantError::InvalidInitialState { joint, field, .. }) => {
            assert_eq!(joint, "lwr_a2");
            assert_eq!(field, "q");
        }
        other => panic!("expected InvalidInitialState, got {:?}", other.err()),
    }
    let mut v = V7::zeros();
    v[0] = f64::INFINITY;
    assert!(matches!(
        RapierPlant::new(&model, RapierConfig::default(), &V7::zeros(), &v),
        Err(PlantError::InvalidInitialState { field: "v", .. })
    ));
}

const TWO_ARM: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/test/two_arm_torso.urdf"
);

#[test]
fn a_branched_robot_with_prismatic_joints_has_the_model_dynamics() {
    // Two arms on a prismatic lift, a prismatic slide at one hand, fixed joints merged: the same
    // construction must give the model's accelerations for every joint kind and the branching.
    type V6 = SVector<f64, 6>;
    let model = match Model::from_urdf(TWO_ARM) {
        Ok(m) => m,
        Err(e) => panic!("cannot load {TWO_ARM}: {e}"),
    };
    let mut data = Data::new(&model);
    let q0 = V6::from_column_slice(&[0.1, 0.4, -0.7, -0.3, 0.9, 0.02]);
    let g = match generalized_gravity(&model, &mut data, q0.as_slice()) {
        Ok(g) => V6::from_column_slice(g.as_slice()),
        Err(e) => panic!("gravity: {e}"),
    };
    let mut worst = 0.0f64;
    for j in 0..6 {
        let mut tau = g;
        tau[j] += 2.0;
        let expected = match aba(&model, &mut data, q0.as_slice(), &[0.0; 6], tau.as_slice()) {
            Ok(a) => V6::from_column_slice(a.as_slice()),
            Err(e) => panic!("aba: {e}"),
        };
        let mut p = match RapierPlant::<6>::new(&model, RapierConfig::default(), &q0, &V6::zeros())
        {
            Ok(p) => p,
            Err(e) => panic!("plant: {e}"),
        };
        assert_eq!(p.command(&tau), CommandStatus::Applied);
        assert_eq!(p.step(), StepStatus::Ok);
        let measured = p.measurement().v / p.period();
        let rel = (measured - expected).amax() / expected.amax();
        worst = worst.max(rel);
    }
    println!("two-arm torso: worst relative error of q̈ vs M⁻¹τ = {worst:.3e}");
    assert!(worst < 1e-2, "worst {worst:e}");
    // Gravity compensation holds it too (prismatic lift against gravity included).
    let mut p = match RapierPlant::<6>::new(&model, RapierConfig::default(), &q0, &V6::zeros()) {
        Ok(p) => p,
        Err(e) => panic!("plant: {e}"),
    };
    let mut drift = 0.0f64;
    for _ in 0..500 {
        let m = p.measurement();
        let g = match generalized_gravity(&model, &mut data, m.q.as_slice()) {
            Ok(g) => V6::from_column_slice(g.as_slice()),
            Err(e) => panic!("gravity: {e}"),
        };
        p.command(&g);
        assert_eq!(p.step(), StepStatus::Ok);
        drift = drift.max((p.measurement().q - q0).amax());
    }
    println!("two-arm torso gravity compensation: max |q − q0| over 0.5 s = {drift:.3e}");
    assert!(drift < 1e-5, "drift {drift:e}");
}

#[test]
fn viscous_damping_is_the_documented_joint_torque() {
    // Without gravity, joint A1 spinning at 1 rad/s with damping d: the plant follows the model
    // with τ = −d·q̇ (integrated by RK4), and an undamped plant keeps its kinetic energy.
    let mut model = lwr();
    model.set_gravity(nalgebra::Vector3::zeros());
    let q0 = V7::from_column_slice(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]);
    let mut v0 = V7::zeros();
    v0[0] = 1.0;
    let d = 2.0;
    let mut config = RapierConfig::<7>::default();
    config.damping[0] = d;
    let mut p = plant(&model, config, &q0, &v0);
    let mut r = Rk4::new(&model, q0, v0);
    let mut dev = 0.0f64;
    for _ in 0..500 {
        p.step();
        for _ in 0..10 {
            let mut tau = V7::zeros();
            tau[0] = -d * r.v[0];
            r.step(&model, &tau, 1e-4);
        }
        dev = dev.max((p.measurement().v - r.v).amax());
    }
    let v_end = p.measurement().v[0];
    println!(
        "damping {d} N·m·s/rad on A1: q̇_A1 1 → {v_end:.4} rad/s in 0.5 s (model {:.4}), max |Δq̇| = {dev:.2e} rad/s",
        r.v[0]
    );
    assert!(v_end < 0.9, "damping acted");
    assert!(dev < 2e-3, "max |Δq̇| {dev:e}");
}

#[test]
fn closed_loop_motion_matches_the_model_plant() {
    // The motion the plant sees in the servo loop: a joint PD + gravity compensation (zero-order
    // hold at 1 ms) tracking 0.5 Hz sinusoids of 0.3 rad on every joint, applied to both the rapier
    // plant and the ABA + RK4 reference from their own states. Their deviation is the plant's
    // integration error under moderate motion.
    let model = lwr();
    let mut data = Data::new(&model);
    let q_mid = V7::from_column_slice(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]);
    let kp = V7::from_column_slice(&[400.0, 400.0, 200.0, 200.0, 50.0, 20.0, 5.0]);
    let kd = V7::from_column_slice(&[20.0, 20.0, 10.0, 10.0, 2.0, 0.5, 0.05]);
    let mut p = plant(&model, RapierConfig::default(), &q_mid, &V7::zeros());
    let mut r = Rk4::new(&model, q_mid, V7::zeros());
    let law = |data: &mut Data, q: &V7, v: &V7, t: f64| -> V7 {
        let w = 2.0 * std::f64::consts::PI * 0.5;
        let qd = q_mid + V7::repeat(0.3 * (w * t).sin());
        let g = match generalized_gravity(&model, data, q.as_slice()) {
            Ok(g) => V7::from_column_slice(g.as_slice()),
            Err(e) => panic!("gravity: {e}"),
        };
        g + kp.component_mul(&(qd - q)) - kd.component_mul(v)
    };
    let (mut dq, mut vmax) = (0.0f64, 0.0f64);
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        let m = p.measurement();
        let tau_p = law(&mut data, &m.q, &m.v, t);
        let tau_r = law(&mut data, &r.q.clone(), &r.v.clone(), t);
        p.command(&tau_p);
        assert_eq!(p.step(), StepStatus::Ok);
        for _ in 0..10 {
            r.step(&model, &tau_r, 1e-4);
        }
        dq = dq.max(max_abs(&(p.measurement().q - r.q)));
        vmax = vmax.max(max_abs(&r.v));
    }
    println!(
        "closed loop (PD + g, 2 s, |q̇| up to {vmax:.2} rad/s): max |q_rapier − q_model| = {dq:.3e} rad"
    );
    assert!(vmax > 0.5, "the arm moved");
    assert!(dq < 2e-4, "max |Δq| = {dq:e} rad");
}

#[test]
fn joint_stops_hold_at_the_urdf_limits() {
    // A1 driven by +30 N·m (gravity compensated) for 2 s: with stops it rests at +170°
    // (up to the stop's softness), without it runs past.
    let model = lwr();
    let mut data = Data::new(&model);
    let q0 = V7::from_column_slice(&[2.5, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]);
    let upper = model.bodies()[0].joint.limits.upper;
    let run = |stops: JointStops, data: &mut Data| -> f64 {
        let config = RapierConfig::<7> {
            joint_stops: stops,
            ..RapierConfig::default()
        };
        let mut p = plant(&model, config, &q0, &V7::zeros());
        let mut highest = f64::NEG_INFINITY;
        for _ in 0..2000 {
            let m = p.measurement();
            let mut tau = match generalized_gravity(&model, data, m.q.as_slice()) {
                Ok(g) => V7::from_column_slice(g.as_slice()),
                Err(e) => panic!("gravity: {e}"),
            };
            tau[0] += 30.0;
            p.command(&tau);
            assert_eq!(p.step(), StepStatus::Ok);
            highest = highest.max(p.measurement().q[0]);
        }
        highest
    };
    let with = run(JointStops::Urdf, &mut data);
    let without = run(JointStops::None, &mut data);
    println!(
        "stops: A1 highest {with:.4} rad with stops (limit {upper:.4}), {without:.2} rad without"
    );
    assert!(
        without > upper + 0.5,
        "without stops A1 runs past the limit"
    );
    assert!(with < upper + 0.02, "A1 overshot its stop: {with}");
    assert!(with > upper - 0.02, "A1 did not reach its stop: {with}");
}

#[test]
fn the_plant_can_move_to_a_real_time_thread() {
    // The servo loop's real-time mode runs the plant on a dedicated thread.
    fn assert_send<T: Send>() {}
    assert_send::<RapierPlant<7>>();
    let model = lwr();
    let q0 = V7::from_column_slice(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]);
    let mut p = plant(&model, RapierConfig::default(), &q0, &V7::zeros());
    let handle = std::thread::spawn(move || {
        p.step();
        p.measurement().time
    });
    match handle.join() {
        Ok(t) => assert!((t - 1e-3).abs() < 1e-15),
        Err(_) => panic!("the plant thread panicked"),
    }
}

#[test]
fn random_states_give_the_model_acceleration() {
    // Seeded random states (q inside the limits, |q̇| ≤ 1 rad/s, |τ| ≤ 20 % of the effort limit):
    // the plant's mean acceleration over one step vs that of ABA + RK4. With q̇ ≠ 0 this includes the
    // Coriolis and centrifugal terms. Cases: OTG_SERVO_PLANT_CASES (default 200).
    use rand::{Rng, SeedableRng};
    let cases = std::env::var("OTG_SERVO_PLANT_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200usize);
    let model = lwr();
    let mut data = Data::new(&model);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let limits = model.joint_limits();
    let (mut worst, mut worst_inst) = (0.0f64, 0.0f64);
    for _ in 0..cases {
        let q0 = V7::from_fn(|j, _| rng.random_range(0.9 * limits[j].lower..0.9 * limits[j].upper));
        let v0 = V7::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let tau = V7::from_fn(|j, _| 0.2 * limits[j].effort * rng.random_range(-1.0..1.0));
        let instantaneous = match aba(
            &model,
            &mut data,
            q0.as_slice(),
            v0.as_slice(),
            tau.as_slice(),
        ) {
            Ok(a) => V7::from_column_slice(a.as_slice()),
            Err(e) => panic!("aba: {e}"),
        };
        // The reference mean acceleration over the same 1 ms: ABA + RK4 at 0.1 ms.
        let mut r = Rk4::new(&model, q0, v0);
        for _ in 0..10 {
            r.step(&model, &tau, 1e-4);
        }
        let expected = (r.v - v0) / 1e-3;
        let mut p = plant(&model, RapierConfig::default(), &q0, &v0);
        p.command(&tau);
        assert_eq!(p.step(), StepStatus::Ok);
        let measured = (p.measurement().v - v0) / p.period();
        worst = worst.max(max_abs(&(measured - expected)) / max_abs(&expected));
        worst_inst = worst_inst.max(max_abs(&(measured - instantaneous)) / max_abs(&instantaneous));
    }
    println!(
        "{cases} random states: worst relative error of the one-step mean q̈ vs ABA + RK4 = {worst:.3e} (vs the instantaneous ABA q̈ at the start: {worst_inst:.3e})"
    );
    assert!(worst < 2e-3, "worst {worst:e}");
}
