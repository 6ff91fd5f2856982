//! Triangle meshes with vertex properties.
