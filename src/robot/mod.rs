//! URDF robots (helper writes this).
