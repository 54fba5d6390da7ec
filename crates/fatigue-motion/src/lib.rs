//! Motion: mocap files to joint animation on the asset's skeleton.
//!
//! Runs beside the biosignal path and meets it at the rig: readers (BVH, C3D) give the
//! captured skeleton's motion, retargeting maps it onto the base asset's [`fatigue_rig::Skeleton`],
//! and the procedural motions give the demo motion the project owns. Output is a
//! [`SkelAnimation`], authored by the usd stage as a UsdSkelAnimation.

pub mod animation;

pub use animation::SkelAnimation;
