//! Shape matching (helper writes this).
