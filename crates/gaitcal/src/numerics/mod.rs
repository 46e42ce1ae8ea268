//! The numerics both wings share: filter, segmentation, the sagittal and the 3-D strapdown,
//! the scipy-ported optimisers and the statistics. Re-exported at the crate root
//! (`gaitcal::filter`, …).

pub mod filter;
mod impact;
pub mod optimize;
pub mod segment;
pub mod sensitivity;
pub mod stats;
pub mod strapdown;
pub mod strapdown3d;
pub mod zupt;
