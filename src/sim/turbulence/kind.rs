//! What a fluid particle is to the turbulence stages: plain fluid, boundary-layer or vortex.

/// What a fluid particle is, for the point cloud.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// Neither of the others.
    Fluid = 0,
    /// Boundary-layer fluid particle: within d_T = h of a solid (body) particle.
    BoundaryLayer = 1,
    /// Vortex particle: |ω| > vp_threshold and no solid neighbour.
    Vortex = 2,
}
