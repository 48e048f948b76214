//! The rsruckig oracle behind the checker's traits.

use rsruckig::prelude::*;

use super::case::{Case, Interface, Sync};
use super::checker::{Cycle, Generator, Sampled, Status};

/// The rsruckig input of `case`.
pub fn to_input<const N: usize>(case: &Case<N>) -> InputParameter<N> {
    let mut input = InputParameter::<N>::new(None);
    input.current_position = DataArrayOrVec::Stack(case.p0);
    input.current_velocity = DataArrayOrVec::Stack(case.v0);
    input.current_acceleration = DataArrayOrVec::Stack(case.a0);
    input.target_position = DataArrayOrVec::Stack(case.pf);
    input.target_velocity = DataArrayOrVec::Stack(case.vf);
    input.target_acceleration = DataArrayOrVec::Stack(case.af);
    input.max_velocity = DataArrayOrVec::Stack(case.vmax);
    input.max_acceleration = DataArrayOrVec::Stack(case.amax);
    input.max_jerk = DataArrayOrVec::Stack(case.jmax);
    input.min_velocity = case.vmin.map(DataArrayOrVec::Stack);
    input.min_acceleration = case.amin.map(DataArrayOrVec::Stack);
    input.enabled = DataArrayOrVec::Stack(case.enabled);
    input.synchronization = match case.sync {
        Sync::Time => Synchronization::Time,
        Sync::Phase => Synchronization::Phase,
        Sync::TimeIfNecessary => Synchronization::TimeIfNecessary,
        Sync::None => Synchronization::None,
    };
    input.control_interface = match case.interface {
        Interface::Position => ControlInterface::Position,
        Interface::Velocity => ControlInterface::Velocity,
    };
    input.minimum_duration = case.minimum_duration;
    input
}

/// rsruckig's trajectory as the checker samples it.
pub struct RuckigTrajectory<const N: usize>(pub Trajectory<N>);

impl<const N: usize> Sampled<N> for RuckigTrajectory<N> {
    fn duration(&self) -> f64 {
        self.0.get_duration()
    }

    fn state(&self, t: f64) -> ([f64; N], [f64; N], [f64; N]) {
        let mut p = DataArrayOrVec::Stack([0.0; N]);
        let mut v = DataArrayOrVec::Stack([0.0; N]);
        let mut a = DataArrayOrVec::Stack([0.0; N]);
        self.0.at_time(
            t,
            &mut Some(&mut p),
            &mut Some(&mut v),
            &mut Some(&mut a),
            &mut None,
            &mut None,
        );
        (
            std::array::from_fn(|i| p[i]),
            std::array::from_fn(|i| v[i]),
            std::array::from_fn(|i| a[i]),
        )
    }

    fn switching_times(&self, dof: usize, out: &mut Vec<f64>) {
        let profile = &self.0.get_profiles()[0][dof];
        let b = profile.brake.duration;
        if b > 0.0 {
            out.push(profile.brake.t[0]);
            out.push(b);
        }
        out.extend(profile.t_sum.iter().map(|t| b + t));
    }

    fn independent_min_durations(&self) -> [f64; N] {
        let d = self.0.get_independent_min_durations();
        std::array::from_fn(|i| d[i])
    }

    /// rsruckig 3.0.1's `get_position_extrema` is not used: on this harness's families it
    /// misses sampled positions (by up to ~1e-3) in several % of cases, see
    /// `rsruckig_position_extrema_miss_sampled_positions` in `tests/otg_harness.rs`.
    fn position_extrema(&self) -> Option<[(f64, f64, f64, f64); N]> {
        None
    }
}

/// rsruckig with its input and output buffers.
pub struct RuckigGenerator<const N: usize> {
    pub otg: Ruckig<N, ThrowErrorHandler>,
    pub input: InputParameter<N>,
    pub output: OutputParameter<N>,
}

impl<const N: usize> RuckigGenerator<N> {
    pub fn new(cycle: f64) -> Self {
        Self {
            otg: Ruckig::new(None, cycle),
            input: InputParameter::new(None),
            output: OutputParameter::new(None),
        }
    }
}

impl<const N: usize> Generator<N> for RuckigGenerator<N> {
    type Traj = RuckigTrajectory<N>;

    fn calculate(&mut self, case: &Case<N>) -> Result<Self::Traj, String> {
        let mut traj = Trajectory::new(None);
        match self.otg.calculate(&to_input(case), &mut traj) {
            Ok(RuckigResult::Working) => Ok(RuckigTrajectory(traj)),
            Ok(r) => Err(format!("{r:?}")),
            Err(e) => Err(e.to_string()),
        }
    }

    fn set_input(&mut self, case: &Case<N>) {
        self.input = to_input(case);
    }

    fn set_target(&mut self, pf: &[f64; N], vf: &[f64; N], af: &[f64; N]) {
        self.input.target_position = DataArrayOrVec::Stack(*pf);
        self.input.target_velocity = DataArrayOrVec::Stack(*vf);
        self.input.target_acceleration = DataArrayOrVec::Stack(*af);
    }

    fn update(&mut self) -> Cycle<N> {
        let status = match self.otg.update(&self.input, &mut self.output) {
            Ok(RuckigResult::Working) => Status::Working,
            Ok(RuckigResult::Finished) => Status::Finished,
            Ok(r) => Status::Error(format!("{r:?}")),
            Err(e) => Status::Error(e.to_string()),
        };
        Cycle {
            status,
            p: std::array::from_fn(|i| self.output.new_position[i]),
            v: std::array::from_fn(|i| self.output.new_velocity[i]),
            a: std::array::from_fn(|i| self.output.new_acceleration[i]),
            time: self.output.time,
            new_calculation: self.output.new_calculation,
            duration: self.output.trajectory.get_duration(),
        }
    }

    fn pass_to_input(&mut self) {
        self.output.pass_to_input(&mut self.input);
    }

    fn output_trajectory(&self) -> Self::Traj {
        RuckigTrajectory(self.output.trajectory.clone())
    }
}

impl<const N: usize> RuckigTrajectory<N> {
    /// rsruckig's own position extrema (min, t_min, max, t_max).
    pub fn reported_extrema(&self) -> [(f64, f64, f64, f64); N] {
        let mut t = self.0.clone();
        let e = t.get_position_extrema();
        std::array::from_fn(|i| (e[i].min, e[i].t_min, e[i].max, e[i].t_max))
    }
}

/// An independent confirmation that a trajectory rejected by the checker is rsruckig's fault:
/// a segment of its profile (brake included) whose jerk exceeds the DOF's limit.
pub fn profile_defect<const N: usize>(
    case: &Case<N>,
    traj: &RuckigTrajectory<N>,
) -> Option<String> {
    for dof in 0..N {
        let p = &traj.0.get_profiles()[0][dof];
        let lim = case.jmax[dof] * (1.0 + 1e-9);
        let segments = p.t.iter().zip(&p.j).chain(p.brake.t.iter().zip(&p.brake.j));
        for (i, (&t, &j)) in segments.enumerate() {
            if t > 0.0 && j.abs() > lim {
                return Some(format!(
                    "rsruckig profile segment {i} of DOF {dof} has jerk {j} beyond j_max {}",
                    case.jmax[dof]
                ));
            }
        }
    }
    None
}
