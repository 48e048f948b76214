//! Shared set-up of the `servo_*` suites: the shipped scenarios, runs, helpers.
#![allow(dead_code)]

use otg_servo::servo::{CycleReport, Scenario, Simulation, Summary};

/// A shipped scenario file by name (`paper`, `smoke`).
pub fn scenario(name: &str) -> Scenario {
    let path = format!(
        "{}/examples/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    Scenario::load(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Runs `scenario` in simulated time.
pub fn run(scenario: &Scenario) -> (Vec<CycleReport>, Summary) {
    let mut sim = Simulation::new(scenario).expect("simulation");
    let reports = sim.run(|_| {}).expect("run");
    let summary = Summary::new(scenario, &reports);
    (reports, summary)
}
