//! Body tests.
