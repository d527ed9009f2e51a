//! Tone-mapped 8-bit sRGB PNG output (see [`super::tonemap`]), written atomically.

use std::path::Path;

pub use crate::output::{check_writable, temporary_path, write_atomically};

/// Encodes 8-bit RGB `data` (row-major, 3 bytes per pixel) as a PNG tagged sRGB.
pub fn encode_png(width: u32, height: u32, data: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut w = enc.write_header().map_err(|e| e.to_string())?;
        w.write_image_data(data).map_err(|e| e.to_string())?;
        w.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// Writes 8-bit RGB `data` (row-major, 3 bytes per pixel) to `path` atomically.
pub fn write_png(path: &Path, width: u32, height: u32, data: &[u8]) -> Result<(), String> {
    let bytes = encode_png(width, height, data).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    write_atomically(path, |tmp| std::fs::write(tmp, bytes).map_err(|e| e.to_string()))
}
