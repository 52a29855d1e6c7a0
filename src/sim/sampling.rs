//! Boundary sampling (helper writes this).
