//! # symdyn
//!
//! Symbolic multibody dynamics: describe reference frames, points, particles, rigid bodies, forces and
//! torques; derive equations of motion by Kane's and Lagrange's methods; check them against Newton-Euler.
//!
//! The crate is built in layers, each knowing only the ones before it:
//! [`symbolic`] (scalar expressions) -> `kinematics` -> `dynamics` -> numeric evaluation.
#![deny(missing_docs)]

pub mod dynamics;
pub mod error;
pub mod kinematics;
pub mod models;
pub mod symbolic;

pub use error::Error;
