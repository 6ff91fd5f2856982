//! What `georibbon info FILE` prints for an OGR vector source (the `gdal` feature).

use std::path::Path;

/// Describe every layer of an OGR vector source: geometry type, feature count, CRS and
/// fields (the names `--layer` takes).
#[cfg(feature = "gdal")]
pub fn describe(path: &Path) -> anyhow::Result<String> {
    use anyhow::Context as _;
    use std::fmt::Write as _;
    let (driver, layers) = georibbon::gis::vector_summary(path)
        .with_context(|| format!("reading {}", path.display()))?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: vector source ({driver}), {} layer(s)",
        path.display(),
        layers.len()
    );
    for l in &layers {
        let crs = l.crs.as_ref().map_or_else(|| "none".into(), |c| c.label());
        let _ = writeln!(
            s,
            "  layer {}: {}, {} features",
            l.name, l.geometry, l.features
        );
        let _ = writeln!(s, "    CRS:    {crs}");
        let fields: Vec<String> = l.fields.iter().map(|(n, t)| format!("{n} ({t})")).collect();
        let _ = writeln!(s, "    fields: {}", fields.join(", "));
    }
    Ok(s)
}

/// Without the `gdal` feature: the error saying how to build with it.
#[cfg(not(feature = "gdal"))]
pub fn describe(path: &Path) -> anyhow::Result<String> {
    Err(georibbon::gis::GisError::NeedsGdal {
        path: path.to_path_buf(),
        what: "a vector source other than a Shapefile".into(),
    }
    .into())
}
