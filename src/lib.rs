//! # georibbon
//!
//! Turn a field geologist's 2D map — Shapefile map traces, strike/dip stations and a
//! DEM — into 3D structural objects written as GOCAD ASCII.
//!
//! (Crate docs with a runnable example are completed as the stages land.)
#![deny(rustdoc::broken_intra_doc_links)]

pub mod curve;
pub mod demo;
mod error;
pub mod export;
pub mod fsutil;
pub mod gis;
pub mod gocad;
pub mod orient;
pub mod pipeline;
pub mod ribbon;
pub mod surface;

pub use crate::error::{Error, Result};
