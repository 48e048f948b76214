//! On-line trajectory generation (stage: target → **otg** → osc).

mod reference;

pub use reference::CartesianReference;
