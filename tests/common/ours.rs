//! Our `Otg` behind the checker's traits.

use otg_servo::otg::{
    ControlInterface, Otg, OtgInput, OtgOutput, OtgStatus, Synchronization, Trajectory,
};

use super::case::{Case, Interface, Sync};
use super::checker::{Cycle, Generator, Sampled, Status};

/// Our input of `case`.
pub fn to_input<const N: usize>(case: &Case<N>) -> OtgInput<N> {
    OtgInput {
        current_position: case.p0,
        current_velocity: case.v0,
        current_acceleration: case.a0,
        target_position: case.pf,
        target_velocity: case.vf,
        target_acceleration: case.af,
        max_velocity: case.vmax,
        max_acceleration: case.amax,
        max_jerk: case.jmax,
        min_velocity: case.vmin,
        min_acceleration: case.amin,
        enabled: case.enabled,
        synchronization: match case.sync {
            Sync::Time => Synchronization::Time,
            Sync::Phase => Synchronization::Phase,
            Sync::TimeIfNecessary => Synchronization::TimeIfNecessary,
            Sync::None => Synchronization::None,
        },
        control_interface: match case.interface {
            Interface::Position => ControlInterface::Position,
            Interface::Velocity => ControlInterface::Velocity,
        },
        minimum_duration: case.minimum_duration,
    }
}

impl<const N: usize> Sampled<N> for Trajectory<N> {
    fn duration(&self) -> f64 {
        Trajectory::duration(self)
    }

    fn state(&self, t: f64) -> ([f64; N], [f64; N], [f64; N]) {
        self.at_time(t)
    }

    fn switching_times(&self, dof: usize, out: &mut Vec<f64>) {
        out.extend(Trajectory::switching_times(self, dof));
    }

    fn independent_min_durations(&self) -> [f64; N] {
        Trajectory::independent_min_durations(self)
    }

    fn position_extrema(&self) -> Option<[(f64, f64, f64, f64); N]> {
        let e = Trajectory::position_extrema(self);
        Some(std::array::from_fn(|i| {
            (e[i].min, e[i].t_min, e[i].max, e[i].t_max)
        }))
    }
}

fn status(s: OtgStatus) -> Status {
    match s {
        OtgStatus::Working => Status::Working,
        OtgStatus::Finished => Status::Finished,
        OtgStatus::Fallback(k) => Status::Fallback(format!("Fallback({k:?})")),
        OtgStatus::InvalidInput(e) => Status::Error(e.to_string()),
    }
}

/// Our OTG with its input and output buffers.
pub struct OurGenerator<const N: usize> {
    pub otg: Otg<N>,
    pub input: OtgInput<N>,
    pub output: OtgOutput<N>,
}

impl<const N: usize> OurGenerator<N> {
    pub fn new(cycle: f64) -> Self {
        Self {
            otg: Otg::new(cycle),
            input: OtgInput::default(),
            output: OtgOutput::default(),
        }
    }
}

impl<const N: usize> Generator<N> for OurGenerator<N> {
    type Traj = Trajectory<N>;

    fn calculate(&mut self, case: &Case<N>) -> Result<Self::Traj, String> {
        let mut traj = Trajectory::default();
        match self.otg.calculate(&to_input(case), &mut traj) {
            OtgStatus::Working => Ok(traj),
            s => Err(format!("{s:?}")),
        }
    }

    fn set_input(&mut self, case: &Case<N>) {
        self.input = to_input(case);
    }

    fn set_target(&mut self, pf: &[f64; N], vf: &[f64; N], af: &[f64; N]) {
        self.input.target_position = *pf;
        self.input.target_velocity = *vf;
        self.input.target_acceleration = *af;
    }

    fn update(&mut self) -> Cycle<N> {
        let s = self.otg.update(&self.input, &mut self.output);
        Cycle {
            status: status(s),
            p: self.output.new_position,
            v: self.output.new_velocity,
            a: self.output.new_acceleration,
            time: self.output.time,
            new_calculation: self.output.new_calculation,
            duration: self.output.duration(),
        }
    }

    fn pass_to_input(&mut self) {
        self.output.pass_to_input(&mut self.input);
    }

    fn output_trajectory(&self) -> Self::Traj {
        self.output.trajectory
    }
}
