//! The synthetic demo model (placeholder).
