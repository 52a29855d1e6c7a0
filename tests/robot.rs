//! Robot loader tests (helper writes this).
