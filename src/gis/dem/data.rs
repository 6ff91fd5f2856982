//! The cells of a DEM in their own sample type: a float32 raster (and the integer
//! rasters f32 holds exactly) stays f32, half the memory of f64.

/// The cell values of a [`super::Dem`], row-major, row 0 = north.
///
/// Rasters whose samples f32 represents exactly (float32, float16, 8- and 16-bit
/// integers) are held as [`DemData::F32`]; everything else (float64, 32- and 64-bit
/// integers, values computed in f64) as [`DemData::F64`]. Every accessor reads a cell
/// as f64 (an f32 widens exactly), so sampling gives the same f64 result whichever the
/// storage.
#[derive(Debug, Clone)]
pub enum DemData {
    /// 32-bit float cells.
    F32(Vec<f32>),
    /// 64-bit float cells.
    F64(Vec<f64>),
}

impl DemData {
    /// The number of cells.
    pub fn len(&self) -> usize {
        match self {
            DemData::F32(v) => v.len(),
            DemData::F64(v) => v.len(),
        }
    }

    /// Whether there are no cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value of cell `i` (row-major) as f64, `None` past the end.
    #[inline]
    pub fn get(&self, i: usize) -> Option<f64> {
        match self {
            DemData::F32(v) => v.get(i).map(|&x| f64::from(x)),
            DemData::F64(v) => v.get(i).copied(),
        }
    }

    /// The value of cell `i` (row-major) as f64.
    ///
    /// # Panics
    /// When `i >= len()`, as slice indexing does.
    #[inline]
    pub fn at(&self, i: usize) -> f64 {
        match self {
            DemData::F32(v) => f64::from(v[i]),
            DemData::F64(v) => v[i],
        }
    }

    /// Set cell `i` (an f32 raster stores `v` rounded to f32).
    ///
    /// # Panics
    /// When `i >= len()`, as slice indexing does.
    pub fn set(&mut self, i: usize, v: f64) {
        match self {
            DemData::F32(d) => d[i] = v as f32,
            DemData::F64(d) => d[i] = v,
        }
    }

    /// The cells as f64, in order.
    pub fn iter(&self) -> Box<dyn Iterator<Item = f64> + '_> {
        match self {
            DemData::F32(v) => Box::new(v.iter().map(|&x| f64::from(x))),
            DemData::F64(v) => Box::new(v.iter().copied()),
        }
    }

    /// A copy of the cells as f64.
    pub fn to_f64_vec(&self) -> Vec<f64> {
        match self {
            DemData::F32(v) => v.iter().map(|&x| f64::from(x)).collect(),
            DemData::F64(v) => v.clone(),
        }
    }

    /// The cells when held as f64.
    pub fn as_f64(&self) -> Option<&[f64]> {
        match self {
            DemData::F64(v) => Some(v),
            DemData::F32(_) => None,
        }
    }

    /// The cells when held as f32.
    pub fn as_f32(&self) -> Option<&[f32]> {
        match self {
            DemData::F32(v) => Some(v),
            DemData::F64(_) => None,
        }
    }

    /// Bytes per cell in memory (4 or 8).
    pub fn bytes_per_cell(&self) -> usize {
        match self {
            DemData::F32(_) => 4,
            DemData::F64(_) => 8,
        }
    }

    /// Whether the cells are held as f32.
    pub fn is_f32(&self) -> bool {
        matches!(self, DemData::F32(_))
    }
}

impl From<Vec<f64>> for DemData {
    fn from(v: Vec<f64>) -> Self {
        DemData::F64(v)
    }
}

impl From<Vec<f32>> for DemData {
    fn from(v: Vec<f32>) -> Self {
        DemData::F32(v)
    }
}

/// Equal when the cells have the same f64 values in the same order, whatever the
/// storage (NaN is unequal to itself, as for `Vec<f64>`).
impl PartialEq for DemData {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (DemData::F32(a), DemData::F32(b)) => a == b,
            (DemData::F64(a), DemData::F64(b)) => a == b,
            _ => self.len() == other.len() && self.iter().zip(other.iter()).all(|(a, b)| a == b),
        }
    }
}

impl PartialEq<Vec<f64>> for DemData {
    fn eq(&self, other: &Vec<f64>) -> bool {
        self.len() == other.len() && self.iter().zip(other.iter()).all(|(a, &b)| a == b)
    }
}

impl PartialEq<[f64]> for DemData {
    fn eq(&self, other: &[f64]) -> bool {
        self.len() == other.len() && self.iter().zip(other.iter()).all(|(a, &b)| a == b)
    }
}
