//! Tone-mapped 8-bit sRGB PNG output (see [`super::tonemap`]), written atomically.

use std::path::{Path, PathBuf};

/// `dir/.name.tmp`: a temporary name beside the final one, so the rename stays on one file system.
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes `path` atomically: `write` fills a temporary file beside it, which is then renamed
/// over `path`; on any failure the temporary file is removed and the error names `path`.
pub fn write_atomically(path: &Path, write: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), String> {
    let tmp = temporary_path(path);
    let result = write(&tmp).and_then(|()| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| format!("cannot write {}: {e}", path.display()))
}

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

/// Checks before rendering that files can be created beside `path` (creates and removes a
/// temporary file), so an unwritable output is reported before any work is done.
pub fn check_writable(path: &Path) -> Result<(), String> {
    let tmp = temporary_path(path);
    match std::fs::File::create(&tmp) {
        Ok(_) => {
            let _ = std::fs::remove_file(&tmp);
            Ok(())
        }
        Err(e) => Err(format!("cannot write the output {}: {e}", path.display())),
    }
}
