//! Measurements against published or analytic references. Pure functions of a world's state or of
//! recorded time series; the tests and `fluid_bench` share them so both report the same figure.

pub mod bodies;
pub mod cylinder;
pub mod dambreak;
pub mod hydrostatic;
pub mod lobovsky;
pub mod reference;
pub mod turbulence;
pub mod wrench;
