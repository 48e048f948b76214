//! Operational-space QP controller (stage: otg → **osc** → plant).
