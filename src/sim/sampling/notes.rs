//! What a part's sampler reports besides its points.

/// What one part's sampler reports besides its points.
#[derive(Default)]
pub(super) struct PartNotes {
    /// Thickness (m) of a part sampled as a single layer because it is thinner than r0.
    pub(super) thin: Option<f64>,
    /// Surface samples of a mesh that had no particle near them and were added.
    pub(super) thin_region_added: usize,
    pub(super) open: bool,
}
