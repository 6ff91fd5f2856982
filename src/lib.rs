//! # georibbon
//!
//! Turn a field geologist's 2D map — Shapefile map traces, strike/dip stations and a
//! DEM — into 3D structural objects written as GOCAD ASCII.
//!
//! The flow, each stage a plain function with an options struct:
//!
//! ```text
//!  Shapefile/CSV ─┐                                          ┌─> GOCAD PLine (draped traces)
//!  DEM (asc/tif) ─┴─> gis::drape ─> gis::tie ─> orient ─> ribbon ─┼─> GOCAD TSurf (ribbons)
//!                                                            └─> GOCAD VSet (stations)
//! ```
//!
//! - [`gis`]: Shapefile traces and stations, CSV stations, DEMs (ESRI ASCII grid,
//!   GeoTIFF), draping (elevation correction) and tying (spatial buffering).
//! - [`orient`]: strike/dip as way-up unit normals, the notations geologists write,
//!   shape-preserving interpolation along a line on the unit sphere (no overshoot
//!   between stations), and planes fitted to a draped trace's own 3D shape.
//! - [`ribbon`]: structural ribbons with consistent polarity (widths along dip or in
//!   depth), fold trimming, neighbour polarity checks, solid slabs.
//! - [`skeleton`]: the draped traces of one horizon sliced along the structure's axis,
//!   rib curves through a depth line, lofted into a surface facing the ribbons' way-up.
//! - [`curve`]: Bézier, rational Bézier, C1/C2/rational C2/G2 interpolating splines, NURBS.
//! - [`surface`]: triangle meshes and their smoothing by Discrete Smooth Interpolation
//!   (Mallet), with point constraints and fixed vertices.
//! - [`gocad`]: GOCAD ASCII model, reader, writer and semantic diff; [`export`]: other formats.
//! - [`pipeline`]: the whole flow from one TOML file; [`demo`]: the analytic demo model.
//!
//! Conventions: f64 everywhere; x = east, y = north, z = up; azimuths clockwise from
//! north; strike by the right-hand rule; an orientation's normal points to the way-up
//! (younger) side, downward for overturned beds.
//!
//! ## Example: a ribbon from a trace and one station, written as GOCAD
//!
//! ```
//! use georibbon::gocad::{self, Object, TSurf};
//! use georibbon::orient::{interpolate_along, AlongOptions, Orientation, OrientedSample};
//! use georibbon::curve::polyline_arc_lengths;
//! use georibbon::ribbon::{build_ribbon, Extent, RibbonOptions};
//! use glam::DVec3;
//!
//! // A draped trace running north-east across a slope, and a station on it:
//! // bedding striking 045 and dipping 30 degrees to the south-east.
//! let trace: Vec<DVec3> = (0..20)
//!     .map(|i| DVec3::new(500_000.0 + 10.0 * i as f64, 4_100_000.0 + 10.0 * i as f64, 900.0))
//!     .collect();
//! let station = OrientedSample { s: 50.0, orientation: Orientation::from_strike_dip_deg(45.0, 30.0)? };
//! let orientations = interpolate_along(&polyline_arc_lengths(&trace), &[station], &AlongOptions::default())?;
//! let opts = RibbonOptions::default().with_extent(Extent::DownDip(200.0)).with_row_spacing(50.0);
//! let ribbon = build_ribbon(&trace, &orientations, &opts)?;
//! // 200 m down a 30-degree dip is 100 m deeper.
//! let deepest = ribbon.points[ribbon.index(0, ribbon.rows - 1)];
//! assert!((deepest.z - 800.0).abs() < 1e-9);
//!
//! let ts = TSurf::from_triangles("ribbon", ribbon.points.clone(), ribbon.triangles.clone());
//! let mut text = Vec::new();
//! gocad::write(&mut text, &[Object::TSurf(ts)])?;
//! assert!(text.starts_with(b"GOCAD TSurf 1"));
//! # Ok::<_, georibbon::Error>(())
//! ```
//!
//! ## Features
//!
//! - `cli` (default): the `georibbon` command-line tool (clap, anyhow, indicatif). The
//!   library itself builds without it: `default-features = false`.
#![deny(rustdoc::broken_intra_doc_links)]

pub mod curve;
pub mod demo;
mod error;
pub mod export;
pub mod fsutil;
pub mod gis;
pub mod gocad;
pub mod orient;
pub mod patch;
pub mod pipeline;
pub mod ribbon;
pub mod skeleton;
pub mod surface;
pub mod synthetic;

pub use crate::error::{message_of, message_of_error, plain_io_text, Error, Result};

/// The README's code blocks, compiled and run as doctests so the README stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
