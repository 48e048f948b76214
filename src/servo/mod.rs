//! The loop wiring all stages (stage: the closed loop).
