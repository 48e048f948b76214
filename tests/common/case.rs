//! A neutral OTG test case (plain arrays), convertible to our `OtgInput` and to rsruckig's
//! `InputParameter`, and printable as a CLI input line (the reproducer format).

use serde_json::json;

/// Synchronization mode of a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sync {
    Time,
    Phase,
    TimeIfNecessary,
    None,
}

impl Sync {
    pub fn name(self) -> &'static str {
        match self {
            Sync::Time => "time",
            Sync::Phase => "phase",
            Sync::TimeIfNecessary => "time_if_necessary",
            Sync::None => "none",
        }
    }
}

/// Control interface of a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    Position,
    Velocity,
}

/// One OTG problem: current state, target state, limits and options, per DOF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Case<const N: usize> {
    pub p0: [f64; N],
    pub v0: [f64; N],
    pub a0: [f64; N],
    pub pf: [f64; N],
    pub vf: [f64; N],
    pub af: [f64; N],
    pub vmax: [f64; N],
    pub amax: [f64; N],
    pub jmax: [f64; N],
    pub vmin: Option<[f64; N]>,
    pub amin: Option<[f64; N]>,
    pub enabled: [bool; N],
    pub sync: Sync,
    pub interface: Interface,
    pub minimum_duration: Option<f64>,
}

impl<const N: usize> Default for Case<N> {
    fn default() -> Self {
        Self {
            p0: [0.0; N],
            v0: [0.0; N],
            a0: [0.0; N],
            pf: [0.0; N],
            vf: [0.0; N],
            af: [0.0; N],
            vmax: [1.0; N],
            amax: [1.0; N],
            jmax: [1.0; N],
            vmin: None,
            amin: None,
            enabled: [true; N],
            sync: Sync::Time,
            interface: Interface::Position,
            minimum_duration: None,
        }
    }
}

impl<const N: usize> Case<N> {
    /// Lower velocity limit of `dof` (negative).
    pub fn vmin_of(&self, dof: usize) -> f64 {
        self.vmin.map_or(-self.vmax[dof], |v| v[dof])
    }

    /// Lower acceleration limit of `dof` (negative).
    pub fn amin_of(&self, dof: usize) -> f64 {
        self.amin.map_or(-self.amax[dof], |a| a[dof])
    }

    /// The case as one line of `otg-servo otg` input (the reproducer format of every report).
    pub fn json_line(&self) -> String {
        let mut v = json!({
            "current_position": &self.p0[..],
            "current_velocity": &self.v0[..],
            "current_acceleration": &self.a0[..],
            "target_position": &self.pf[..],
            "target_velocity": &self.vf[..],
            "target_acceleration": &self.af[..],
            "max_velocity": &self.vmax[..],
            "max_acceleration": &self.amax[..],
            "max_jerk": &self.jmax[..],
            "synchronization": self.sync.name(),
            "control_interface": match self.interface {
                Interface::Position => "position",
                Interface::Velocity => "velocity",
            },
        });
        if let Some(vmin) = self.vmin {
            v["min_velocity"] = json!(&vmin[..]);
        }
        if let Some(amin) = self.amin {
            v["min_acceleration"] = json!(&amin[..]);
        }
        if let Some(d) = self.minimum_duration {
            v["minimum_duration"] = json!(d);
        }
        if self.enabled.iter().any(|e| !e) {
            v["enabled"] = json!(&self.enabled[..]);
        }
        v.to_string()
    }

    /// The inverse of [`Case::json_line`]: a case from a CLI input line's JSON object (missing
    /// arrays and entries are zeros, missing options their defaults).
    pub fn from_json(v: &serde_json::Value) -> Self {
        let optional = |key: &str| -> Option<[f64; N]> {
            let a = v.get(key)?.as_array()?;
            Some(std::array::from_fn(|i| {
                a.get(i).and_then(serde_json::Value::as_f64).unwrap_or(0.0)
            }))
        };
        let array = |key: &str| optional(key).unwrap_or([0.0; N]);
        let text = |key: &str| v.get(key).and_then(serde_json::Value::as_str);
        let mut enabled = [true; N];
        if let Some(e) = v.get("enabled").and_then(serde_json::Value::as_array) {
            for (i, x) in e.iter().take(N).enumerate() {
                enabled[i] = x.as_bool().unwrap_or(true);
            }
        }
        Self {
            p0: array("current_position"),
            v0: array("current_velocity"),
            a0: array("current_acceleration"),
            pf: array("target_position"),
            vf: array("target_velocity"),
            af: array("target_acceleration"),
            vmax: array("max_velocity"),
            amax: array("max_acceleration"),
            jmax: array("max_jerk"),
            vmin: optional("min_velocity"),
            amin: optional("min_acceleration"),
            enabled,
            sync: match text("synchronization") {
                Some("phase") => Sync::Phase,
                Some("none") => Sync::None,
                Some("time_if_necessary") => Sync::TimeIfNecessary,
                _ => Sync::Time,
            },
            interface: match text("control_interface") {
                Some("velocity") => Interface::Velocity,
                _ => Interface::Position,
            },
            minimum_duration: v
                .get("minimum_duration")
                .and_then(serde_json::Value::as_f64),
        }
    }
}
