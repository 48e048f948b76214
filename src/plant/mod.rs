//! The plant: rapier-simulated robot, exact model plant, or a robot interface (stage: osc → **plant**).

mod exact;

pub use exact::ExactPlant;
