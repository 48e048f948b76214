//! Target supervisor: validity, watchdog, safe state, workspace limits, eqn (9)
//! (stage: vision → **target** → otg).
