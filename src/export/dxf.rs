//! placeholder
use super::ExportError;
use crate::gocad::Object;
use std::io::Write;
/// placeholder
pub fn write_dxf<W: Write>(_w: &mut W, _objects: &[Object]) -> Result<(), ExportError> {
    Err(ExportError::Io(std::io::Error::other("not yet")))
}
