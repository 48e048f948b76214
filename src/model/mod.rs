//! Robot model from URDF and allocation-free rigid-body dynamics (support module).
