//! From pixels to files: image size limits, the box filter that turns a supersampled
//! canvas into an antialiased image, PNG encoding and atomic writes.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use super::PlotError;

/// Smallest accepted image side in pixels.
pub const MIN_SIDE: u32 = 64;
/// Largest accepted image side in pixels.
pub const MAX_SIDE: u32 = 8192;

pub(crate) fn check_size(path: &Path, w: u32, h: u32) -> Result<(), PlotError> {
    let ok = |v: u32| (MIN_SIDE..=MAX_SIDE).contains(&v);
    if ok(w) && ok(h) {
        Ok(())
    } else {
        Err(PlotError::invalid(
            path,
            format!("image size {w}x{h} outside {MIN_SIDE}..={MAX_SIDE} pixels"),
        ))
    }
}

/// Box-filters an RGB image of `(w * f) x (h * f)` pixels down to `w x h`.
pub(crate) fn downsample(src: &[u8], w: u32, h: u32, f: u32) -> Vec<u8> {
    let (w, h, f) = (w as usize, h as usize, f as usize);
    let src_row = w * f * 3;
    let n = (f * f) as u32;
    let mut out = vec![0u8; w * h * 3];
    if f == 2 {
        // The common case, with fewer loop levels (this matters in debug builds).
        let rows = src.chunks_exact(src_row);
        for ((out_row, r0), r1) in out
            .chunks_exact_mut(w * 3)
            .zip(rows.clone().step_by(2))
            .zip(rows.skip(1).step_by(2))
        {
            for ((o, a), b) in out_row
                .chunks_exact_mut(3)
                .zip(r0.chunks_exact(6))
                .zip(r1.chunks_exact(6))
            {
                let avg = |i: usize| {
                    let sum = u16::from(a[i])
                        + u16::from(a[i + 3])
                        + u16::from(b[i])
                        + u16::from(b[i + 3]);
                    ((sum + 2) / 4) as u8
                };
                o[0] = avg(0);
                o[1] = avg(1);
                o[2] = avg(2);
            }
        }
        return out;
    }
    let mut acc = vec![0u32; w * 3];
    for (y, out_row) in out.chunks_exact_mut(w * 3).enumerate() {
        acc.iter_mut().for_each(|a| *a = 0);
        for row in src[y * f * src_row..(y + 1) * f * src_row].chunks_exact(src_row) {
            for (a, px) in acc.chunks_exact_mut(3).zip(row.chunks_exact(3 * f)) {
                for p in px.chunks_exact(3) {
                    a[0] += u32::from(p[0]);
                    a[1] += u32::from(p[1]);
                    a[2] += u32::from(p[2]);
                }
            }
        }
        for (o, a) in out_row.iter_mut().zip(&acc) {
            *o = ((a + n / 2) / n) as u8;
        }
    }
    out
}

/// Encodes an RGB buffer as PNG and writes it atomically.
pub(crate) fn write_png(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<(), PlotError> {
    write_atomically(path, |out| {
        let mut enc = png::Encoder::new(out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Balanced);
        let mut writer = enc.write_header().map_err(|e| PlotError::encode(path, e))?;
        writer
            .write_image_data(rgb)
            .map_err(|e| PlotError::encode(path, e))?;
        writer.finish().map_err(|e| PlotError::encode(path, e))
    })
}

/// [`crate::atomic::write_atomically`] with I/O errors naming `path`.
pub(crate) fn write_atomically<F>(path: &Path, write: F) -> Result<(), PlotError>
where
    F: FnOnce(&mut BufWriter<&File>) -> Result<(), PlotError>,
{
    crate::atomic::write_atomically(path, write, |e| PlotError::io(path, e))
}
