//! GeoTIFF reader and writer on top of the `tiff` crate: the GeoTIFF tags (pixel scale,
//! tiepoint, transformation, GeoKey directory) and GDAL's nodata tag.

use std::io::{Read, Seek};
use std::path::{Path, PathBuf};

use tiff::decoder::{Decoder, DecodingResult, Limits};
use tiff::encoder::{colortype, TiffEncoder};
use tiff::tags::Tag;
use tiff::ColorType;

use super::{Dem, DemData, DemLimits, GeoTransform};
use crate::gis::error::GisError;

/// The sample type of a written GeoTIFF.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum TiffSampleType {
    /// 32-bit IEEE float (half the size; values rounded to f32).
    F32,
    /// 64-bit IEEE float (exact).
    #[default]
    F64,
}

/// GeoKey ids used here (GeoTIFF 1.1).
const GT_MODEL_TYPE: u16 = 1024;
const GT_RASTER_TYPE: u16 = 1025;
const GEOGRAPHIC_TYPE: u16 = 2048;
const PROJECTED_CS_TYPE: u16 = 3072;
const RASTER_PIXEL_IS_POINT: u16 = 2;

pub(crate) fn tiff_err(path: &Path) -> impl Fn(tiff::TiffError) -> GisError + '_ {
    move |source| match source {
        // The decoder's "failed to fill whole buffer" in the user's terms.
        tiff::TiffError::IoError(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
            GisError::Damaged {
                path: path.to_path_buf(),
                feature: None,
                message: "the TIFF file is cut short (truncated, or not completely copied)".into(),
            }
        }
        source => GisError::Tiff {
            path: path.to_path_buf(),
            source,
        },
    }
}

fn unsupported(path: &Path, message: String) -> GisError {
    GisError::Unsupported {
        path: path.to_path_buf(),
        message,
    }
}

/// The GeoKeys this reader uses: `(key, value)` of directly stored SHORT keys.
pub(crate) fn geokeys(dir: &[u16]) -> Vec<(u16, u16)> {
    if dir.len() < 4 {
        return Vec::new();
    }
    let n = dir[3] as usize;
    (0..n)
        .filter_map(|k| dir.get(4 + 4 * k..8 + 4 * k))
        .filter(|e| e[1] == 0)
        .map(|e| (e[0], e[3]))
        .collect()
}

/// What a GeoTIFF's tags say about the grid: size, transform, nodata, EPSG code.
pub(crate) struct Header {
    pub(crate) w: usize,
    pub(crate) h: usize,
    pub(crate) t: GeoTransform,
    pub(crate) nodata: Option<f64>,
    pub(crate) epsg: Option<u32>,
    /// Float samples of 16 or 32 bits (held as f32).
    pub(crate) nodata_f32: bool,
}

/// The decoder limits for a DEM: the decoded image is f64-sized at most.
pub(crate) fn decoder_limits(dem_limits: &DemLimits) -> Limits {
    let max_bytes = dem_limits.max_cells.saturating_mul(8);
    let mut limits = Limits::default();
    limits.decoding_buffer_size = max_bytes;
    limits.intermediate_buffer_size = max_bytes;
    limits
}

/// Read the georeferencing tags of the current image; errors carry no path.
pub(crate) fn read_header<R: Read + Seek>(
    dec: &mut Decoder<R>,
    dem_limits: &DemLimits,
) -> Result<Header, GisError> {
    let path = PathBuf::new();
    let path = path.as_path();
    let te = tiff_err(path);
    let (w, h) = dec.dimensions().map_err(&te)?;
    dem_limits.check(w as usize, h as usize)?;
    let bits = match dec.colortype().map_err(&te)? {
        ColorType::Gray(b) => b,
        other => {
            return Err(unsupported(
                path,
                format!("colour type {other:?}; a DEM needs a single band"),
            ))
        }
    };
    // SampleFormat 3 = IEEE float; a float of 16 or 32 bits compares nodata in f32.
    let is_f32 = bits <= 32
        && dec
            .find_tag_unsigned::<u16>(Tag::SampleFormat)
            .map_err(&te)?
            == Some(3);
    let f64v = |tag: Tag, dec: &mut Decoder<R>| -> Result<Option<Vec<f64>>, GisError> {
        match dec.find_tag(tag).map_err(&te)? {
            Some(v) => Ok(Some(v.into_f64_vec().map_err(&te)?)),
            None => Ok(None),
        }
    };
    let scale = f64v(Tag::ModelPixelScaleTag, dec)?;
    let tie = f64v(Tag::ModelTiepointTag, dec)?;
    let mtx = f64v(Tag::ModelTransformationTag, dec)?;
    let keys = match dec.find_tag(Tag::GeoKeyDirectoryTag).map_err(&te)? {
        Some(v) => geokeys(&v.into_u16_vec().map_err(&te)?),
        None => Vec::new(),
    };
    let nodata_text = match dec.find_tag(Tag::GdalNodata).map_err(&te)? {
        Some(v) => Some(v.into_string().map_err(&te)?),
        None => None,
    };
    let (w, h) = (w as usize, h as usize);
    let mut t = if let Some(m) = mtx {
        if m.len() < 16 {
            return Err(GisError::Dem {
                path: path.to_path_buf(),
                line: None,
                message: "ModelTransformation needs 16 values".into(),
            });
        }
        if m[1] != 0.0 || m[4] != 0.0 {
            return Err(unsupported(
                path,
                "a rotated or sheared raster (ModelTransformation with rotation terms)".into(),
            ));
        }
        GeoTransform {
            x0: m[3],
            y0: m[7],
            dx: m[0],
            dy: m[5],
        }
    } else {
        let (Some(s), Some(tp)) = (scale, tie) else {
            return Err(GisError::Dem {
                path: path.to_path_buf(),
                line: None,
                message: "no georeferencing (needs ModelPixelScale + ModelTiepoint, or ModelTransformation)".into(),
            });
        };
        if s.len() < 2 || tp.len() < 6 {
            return Err(GisError::Dem {
                path: path.to_path_buf(),
                line: None,
                message: "short ModelPixelScale or ModelTiepoint".into(),
            });
        }
        if tp.len() > 6 {
            return Err(unsupported(
                path,
                "several tiepoints (ground control points) instead of a pixel scale".into(),
            ));
        }
        GeoTransform {
            x0: tp[3] - tp[0] * s[0],
            y0: tp[4] + tp[1] * s[1],
            dx: s[0],
            dy: -s[1],
        }
    };
    if !(t.dx > 0.0 && t.dy < 0.0) {
        return Err(unsupported(
            path,
            format!(
                "cell size {} x {}: only north-up rasters (dx > 0, dy < 0)",
                t.dx, t.dy
            ),
        ));
    }
    if keys
        .iter()
        .any(|&(k, v)| k == GT_RASTER_TYPE && v == RASTER_PIXEL_IS_POINT)
    {
        // The tiepoint names the centre of pixel (0, 0): move to its corner.
        t.x0 -= 0.5 * t.dx;
        t.y0 -= 0.5 * t.dy;
    }
    let epsg = keys
        .iter()
        .find(|&&(k, v)| k == PROJECTED_CS_TYPE && v != 0 && v != 32767)
        .or_else(|| {
            keys.iter()
                .find(|&&(k, v)| k == GEOGRAPHIC_TYPE && v != 0 && v != 32767)
        })
        .map(|&(_, v)| u32::from(v));
    let nodata = match nodata_text {
        Some(s) => {
            let s = s.trim_matches(|c: char| c == '\0' || c.is_whitespace());
            let v: f64 = s.parse().map_err(|_| GisError::Dem {
                path: path.to_path_buf(),
                line: None,
                message: format!("GDAL_NODATA {s:?} is not a number"),
            })?;
            // Compare in the sample type: an f32 raster's nodata is the nearest f32.
            Some(if is_f32 { f64::from(v as f32) } else { v })
        }
        None => None,
    };
    Ok(Header {
        w,
        h,
        t,
        nodata,
        epsg,
        nodata_f32: is_f32,
    })
}

/// Read a GeoTIFF DEM from a seekable stream; errors carry no path (the caller adds it).
/// Samples that f32 holds exactly (floats of up to 32 bits, integers of up to 16) stay
/// f32; the others are widened to f64.
pub(super) fn read<R: Read + Seek>(r: R, dem_limits: &DemLimits) -> Result<Dem, GisError> {
    let path = PathBuf::new();
    let path = path.as_path();
    let te = tiff_err(path);
    let mut dec = Decoder::new(r)
        .map_err(&te)?
        .with_limits(decoder_limits(dem_limits));
    let hd = read_header(&mut dec, dem_limits)?;
    let img = dec.read_image().map_err(&te)?;
    let data = to_dem_data(img);
    let (w, h) = (hd.w, hd.h);
    if data.len() != w * h {
        return Err(unsupported(
            path,
            format!(
                "{} samples for {w} x {h} pixels (several bands?)",
                data.len()
            ),
        ));
    }
    Ok(super::from_file_parts(w, h, hd.t, data)?
        .with_nodata(hd.nodata)
        .with_epsg(hd.epsg))
}

/// Decoded samples in the DEM's storage: f32 when f32 holds them exactly, else f64.
pub(crate) fn to_dem_data(img: DecodingResult) -> DemData {
    let f32s = |v: Vec<f32>| DemData::F32(v);
    match img {
        DecodingResult::U8(v) => f32s(v.into_iter().map(f32::from).collect()),
        DecodingResult::U16(v) => f32s(v.into_iter().map(f32::from).collect()),
        DecodingResult::I8(v) => f32s(v.into_iter().map(f32::from).collect()),
        DecodingResult::I16(v) => f32s(v.into_iter().map(f32::from).collect()),
        DecodingResult::F16(v) => f32s(v.into_iter().map(|x| x.to_f32()).collect()),
        DecodingResult::F32(v) => DemData::F32(v),
        DecodingResult::U32(v) => DemData::F64(v.into_iter().map(f64::from).collect()),
        DecodingResult::U64(v) => DemData::F64(v.into_iter().map(|x| x as f64).collect()),
        DecodingResult::I32(v) => DemData::F64(v.into_iter().map(f64::from).collect()),
        DecodingResult::I64(v) => DemData::F64(v.into_iter().map(|x| x as f64).collect()),
        DecodingResult::F64(v) => DemData::F64(v),
    }
}

/// The georeferencing tags of a written GeoTIFF: pixel scale, tiepoint, GeoKeys,
/// GDAL_NODATA.
pub(crate) struct GeoTags {
    scale: [f64; 3],
    tie: [f64; 6],
    dir: Vec<u16>,
    nodata_text: Option<String>,
}

impl GeoTags {
    /// The tags of a grid with transform `t`, EPSG code and nodata value (already in
    /// the sample type). Errors carry no path.
    pub(crate) fn new(
        t: &GeoTransform,
        epsg: Option<u32>,
        nodata: Option<f64>,
    ) -> Result<GeoTags, GisError> {
        let path = Path::new("");
        let scale = [t.dx, -t.dy, 0.0];
        let tie = [0.0, 0.0, 0.0, t.x0, t.y0, 0.0];
        let mut keys: Vec<[u16; 4]> = Vec::new();
        let epsg =
            match epsg {
                Some(e) => Some(u16::try_from(e).map_err(|_| {
                    unsupported(path, format!("EPSG code {e} does not fit a GeoKey"))
                })?),
                None => None,
            };
        if let Some(e) = epsg {
            // EPSG geographic 2D CRSs are numbered 4000-4999; everything else is taken as projected.
            let geographic = (4000..5000).contains(&e);
            keys.push([GT_MODEL_TYPE, 0, 1, if geographic { 2 } else { 1 }]);
            keys.push([GT_RASTER_TYPE, 0, 1, 1]);
            keys.push([
                if geographic {
                    GEOGRAPHIC_TYPE
                } else {
                    PROJECTED_CS_TYPE
                },
                0,
                1,
                e,
            ]);
        } else {
            keys.push([GT_RASTER_TYPE, 0, 1, 1]);
        }
        let mut dir: Vec<u16> = vec![1, 1, 0, keys.len() as u16];
        dir.extend(keys.iter().flatten());
        let nodata_text = nodata.map(|v| {
            if v.is_nan() {
                "nan".to_string()
            } else {
                format!("{v}")
            }
        });
        Ok(GeoTags {
            scale,
            tie,
            dir,
            nodata_text,
        })
    }

    /// Write the tags into an image directory.
    pub(crate) fn write<W: std::io::Write + Seek, K: tiff::encoder::TiffKind>(
        &self,
        e: &mut tiff::encoder::DirectoryEncoder<'_, W, K>,
    ) -> tiff::TiffResult<()> {
        e.write_tag(Tag::ModelPixelScaleTag, &self.scale[..])?;
        e.write_tag(Tag::ModelTiepointTag, &self.tie[..])?;
        e.write_tag(Tag::GeoKeyDirectoryTag, &self.dir[..])?;
        if let Some(s) = &self.nodata_text {
            e.write_tag(Tag::GdalNodata, s.as_str())?;
        }
        Ok(())
    }
}

pub(super) fn write(dem: &Dem, path: &Path, sample: TiffSampleType) -> Result<(), GisError> {
    let (w, h) = (
        u32::try_from(dem.ncols).map_err(|_| unsupported(path, "more than 2^32 columns".into()))?,
        u32::try_from(dem.nrows).map_err(|_| unsupported(path, "more than 2^32 rows".into()))?,
    );
    let nodata = dem.nodata.map(|nd| match sample {
        TiffSampleType::F32 => f64::from(nd as f32),
        TiffSampleType::F64 => nd,
    });
    let tags = GeoTags::new(&dem.transform, dem.epsg, nodata).map_err(|e| e.in_file(path))?;
    crate::fsutil::write_atomic::<GisError, _>(path, |out| {
        let te = tiff_err(path);
        let mut enc = TiffEncoder::new(out).map_err(&te)?;
        macro_rules! body {
            ($ct:ty, $data:expr) => {{
                let mut img = enc.new_image::<$ct>(w, h).map_err(&te)?;
                tags.write(img.encoder()).map_err(&te)?;
                img.write_data($data).map_err(&te)?;
            }};
        }
        match sample {
            TiffSampleType::F64 => match dem.data.as_f64() {
                Some(d) => body!(colortype::Gray64Float, d),
                None => body!(colortype::Gray64Float, &dem.data.to_f64_vec()),
            },
            TiffSampleType::F32 => match &dem.data {
                DemData::F32(d) => body!(colortype::Gray32Float, d),
                DemData::F64(d) => {
                    let v: Vec<f32> = d.iter().map(|&x| x as f32).collect();
                    body!(colortype::Gray32Float, &v)
                }
            },
        }
        Ok(())
    })
    .map_err(|e| e.in_file(path))
}
