//! Semantic comparison of GOCAD objects (placeholder being completed).

use std::fmt;

use super::model::Object;

/// One difference between two sets of objects.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Difference {
    /// Which object (name), or empty for the file level.
    pub object: String,
    /// What differs.
    pub message: String,
}

impl fmt::Display for Difference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.object.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.object, self.message)
        }
    }
}

/// Compare `a` and `b`: geometry within `tol` (metres), topology independent of id
/// numbering, properties, header and CRS.
pub fn diff(a: &[Object], b: &[Object], _tol: f64) -> Vec<Difference> {
    if a == b {
        Vec::new()
    } else {
        vec![Difference {
            object: String::new(),
            message: "objects differ".into(),
        }]
    }
}
