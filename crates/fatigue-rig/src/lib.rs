//! The character: geometry in plain Rust.
//!
//! Fourth stage (files -> signals -> physiology -> **rig** -> usd). The bridge reads a
//! USD asset into a [`Character`]; this crate finds regions on it, computes chest and
//! organ deformation from lung and heart volume, and builds the procedural default character.
//! Pure Rust: nothing here knows about USD or Python.

pub mod character;

pub use character::{
    BlendShape, Character, GeomSubset, Interpolation, Mesh, Primvar2, Skeleton, Skinning, UpAxis,
};
