//! Validates the test harness itself: the checker of `tests/common` must pass rsruckig's own
//! trajectories and closed-loop runs on every family (wherever rsruckig succeeds), and must
//! reject trajectories that break each rule. A later failure of our OTG in
//! `tests/otg_families.rs` then points at the algorithm, not at the checker.
//!
//! Cases per family: `OTG_SERVO_OTG_HARNESS_CASES` (default 1000).

mod common;

use common::case::{Case, Sync};
use common::checker::{Generator, Sampled, check_closed_loop, check_trajectory};
use common::families::Family;
use common::ruckig::{RuckigGenerator, RuckigTrajectory, profile_defect};
use common::{CYCLE, case_rng};

#[derive(Default)]
struct Tally {
    cases: usize,
    ruckig_failures: usize,
    check_failures: usize,
    confirmed_defects: usize,
    closed_loops: usize,
    straight: usize,
    first_failure: Option<String>,
}

fn one<const N: usize>(family: Family, index: u64, tally: &mut Tally) {
    let mut rng = case_rng(family.seed(), index);
    let _ = family.dofs(&mut rng);
    let case: Case<N> = family.draw(&mut rng);
    let mut g = RuckigGenerator::<N>::new(CYCLE);
    tally.cases += 1;
    let traj = match g.calculate(&case) {
        Ok(t) => t,
        Err(_) => {
            tally.ruckig_failures += 1;
            return;
        }
    };
    let defect = profile_defect(&case, &traj);
    let mut fail = |msg: String| {
        if defect.is_some() {
            tally.confirmed_defects += 1;
            return;
        }
        tally.check_failures += 1;
        if tally.first_failure.is_none() {
            tally.first_failure = Some(format!(
                "{} case {index} ({N} DOF): {msg}\n  input: {}",
                family.name(),
                case.json_line()
            ));
        }
    };
    match check_trajectory(&case, &traj, CYCLE) {
        Ok(stats) => {
            if case.sync == Sync::Phase && stats.line_deviation <= 1e-9 {
                tally.straight += 1;
            }
        }
        Err(e) => fail(e),
    }
    if index.is_multiple_of(8) && traj.duration() <= 5.0 {
        tally.closed_loops += 1;
        if let Err(e) = check_closed_loop(&case, &mut g, CYCLE) {
            fail(format!("closed loop: {e}"));
        }
    }
}

#[test]
fn checker_passes_rsruckig_on_every_family() {
    let n = common::case_count("harness", 1000);
    println!(
        "\n| family | cases | rsruckig errors | rsruckig jerk-limit violations (confirmed) | \
         other rejections (must be 0) | closed loops | straight (phase) |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut first = None;
    for family in Family::ALL {
        let mut tally = Tally::default();
        for index in 0..n as u64 {
            let mut rng = case_rng(family.seed(), index);
            let dofs = family.dofs(&mut rng);
            with_dofs!(dofs, one(family, index, &mut tally));
        }
        println!(
            "| {} | {} | {} | {} | {} | {} | {} |",
            family.name(),
            tally.cases,
            tally.ruckig_failures,
            tally.confirmed_defects,
            tally.check_failures,
            tally.closed_loops,
            tally.straight
        );
        if first.is_none() {
            first = tally.first_failure;
        }
    }
    if let Some(f) = first {
        panic!("the checker rejects an rsruckig trajectory: {f}");
    }
}

/// A trajectory with a defect injected after `from`.
struct Defect<S> {
    inner: S,
    from: f64,
    dp: f64,
    dv: f64,
    da: f64,
}

impl<const N: usize, S: Sampled<N>> Sampled<N> for Defect<S> {
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    fn state(&self, t: f64) -> ([f64; N], [f64; N], [f64; N]) {
        let (mut p, mut v, mut a) = self.inner.state(t);
        if t > self.from {
            p[0] += self.dp;
            v[0] += self.dv;
            a[0] += self.da;
        }
        (p, v, a)
    }
    fn switching_times(&self, dof: usize, out: &mut Vec<f64>) {
        self.inner.switching_times(dof, out)
    }
    fn independent_min_durations(&self) -> [f64; N] {
        self.inner.independent_min_durations()
    }
    fn position_extrema(&self) -> Option<[(f64, f64, f64, f64); N]> {
        self.inner.position_extrema()
    }
}

fn reference_case() -> Case<2> {
    Case {
        // DOF 0 reaches all three limits.
        pf: [3.0, -0.5],
        vf: [0.0, 0.1],
        ..Case::default()
    }
}

fn reference_trajectory(case: &Case<2>) -> RuckigTrajectory<2> {
    let mut g = RuckigGenerator::<2>::new(CYCLE);
    match g.calculate(case) {
        Ok(t) => t,
        Err(e) => panic!("rsruckig failed on the reference case: {e}"),
    }
}

#[test]
fn checker_accepts_the_reference_and_rejects_each_defect() {
    let case = reference_case();
    let traj = reference_trajectory(&case);
    let d = traj.duration();
    assert!(check_trajectory(&case, &traj, CYCLE).is_ok());

    let defects = [
        ("position jump", 1e-6, 0.0, 0.0),
        ("velocity jump", 0.0, 1e-6, 0.0),
        ("acceleration jump", 0.0, 0.0, 1e-3),
    ];
    for (name, dp, dv, da) in defects {
        let bad = Defect {
            inner: reference_trajectory(&case),
            from: d / 3.0,
            dp,
            dv,
            da,
        };
        let r = check_trajectory(&case, &bad, CYCLE);
        assert!(r.is_err(), "the checker missed a {name}");
    }

    // Limits tightened below what the trajectory uses.
    let mut tight = case;
    tight.vmax = [0.9, 1.0];
    assert!(
        check_trajectory(&tight, &traj, CYCLE).is_err(),
        "missed a velocity excess"
    );
    let mut tight = case;
    tight.amax = [0.9, 1.0];
    assert!(
        check_trajectory(&tight, &traj, CYCLE).is_err(),
        "missed an acceleration excess"
    );
    let mut tight = case;
    tight.jmax = [0.9, 1.0];
    assert!(
        check_trajectory(&tight, &traj, CYCLE).is_err(),
        "missed a jerk excess"
    );
    // A different target.
    let mut other = case;
    other.pf[1] += 1e-7;
    assert!(
        check_trajectory(&other, &traj, CYCLE).is_err(),
        "missed a final position error"
    );
    let mut other = case;
    other.vf[1] += 1e-7;
    assert!(
        check_trajectory(&other, &traj, CYCLE).is_err(),
        "missed a final velocity error"
    );
    // A different start.
    let mut other = case;
    other.p0[0] += 1e-9;
    assert!(
        check_trajectory(&other, &traj, CYCLE).is_err(),
        "missed a wrong start"
    );
    // A minimum duration longer than the trajectory.
    let mut other = case;
    other.minimum_duration = Some(d + 0.1);
    assert!(
        check_trajectory(&other, &traj, CYCLE).is_err(),
        "missed the minimum duration"
    );
}

#[test]
fn checker_rejects_a_closed_loop_that_recalculates_or_stalls() {
    // rsruckig recalculates when the input is not passed back: the closed-loop check must see it.
    struct NoPassBack(RuckigGenerator<1>);
    impl Generator<1> for NoPassBack {
        type Traj = RuckigTrajectory<1>;
        fn calculate(&mut self, case: &Case<1>) -> Result<Self::Traj, String> {
            self.0.calculate(case)
        }
        fn set_input(&mut self, case: &Case<1>) {
            self.0.set_input(case)
        }
        fn set_target(&mut self, pf: &[f64; 1], vf: &[f64; 1], af: &[f64; 1]) {
            self.0.set_target(pf, vf, af)
        }
        fn update(&mut self) -> common::checker::Cycle<1> {
            self.0.update()
        }
        fn pass_to_input(&mut self) {}
        fn output_trajectory(&self) -> Self::Traj {
            self.0.output_trajectory()
        }
    }
    let case = Case::<1> {
        pf: [1.0],
        ..Case::default()
    };
    let mut good = RuckigGenerator::<1>::new(CYCLE);
    assert_eq!(check_closed_loop(&case, &mut good, CYCLE), Ok(3175));
    let mut bad = NoPassBack(RuckigGenerator::new(CYCLE));
    assert!(check_closed_loop(&case, &mut bad, CYCLE).is_err());
}
