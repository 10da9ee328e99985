//! GIF encoding: a fixed palette, and after the first frame only the changed rectangle
//! with unchanged pixels transparent.

use std::borrow::Cow;
use std::fs;
use std::path::Path;
use std::sync::OnceLock;

use super::frame::{LINK, Layout, TRACE, render_frame};
use super::{Animation, GifStats, validate};
use crate::plot::{PlotError, Rgb, ensure_font, write_atomically};

/// Renders the animation and writes it as an endlessly looping GIF to `path`
/// (atomically). Errors, with no file written, on empty or mismatched input, NaN or
/// infinite values, `reach <= 0`, `every == 0`, a size outside
/// [`crate::plot::MIN_SIDE`]..=[`crate::plot::MAX_SIDE`], or an I/O failure.
pub fn write_gif(path: &Path, anim: &Animation<'_>) -> Result<GifStats, PlotError> {
    validate(path, anim)?;
    ensure_font(path)?;
    let size = anim.size;
    let side = size as u16; // size <= MAX_SIDE < u16::MAX, checked above
    static PALETTE: OnceLock<(Vec<u8>, Vec<u8>)> = OnceLock::new();
    let (palette, lut) = PALETTE.get_or_init(palette);
    let delay = anim.delay_centiseconds();
    let layout = Layout::new(size);
    let npx = size as usize * size as usize;
    let mut rgb = vec![255u8; npx * 3];
    let mut prev: Vec<u8> = Vec::new();
    let mut cur = vec![0u8; npx];
    let mut count = 0usize;

    write_atomically(path, |out| {
        let mut enc =
            gif::Encoder::new(out, side, side, palette).map_err(|e| PlotError::encode(path, e))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| PlotError::encode(path, e))?;
        for i in anim.frame_samples() {
            render_frame(path, anim, &layout, i, &mut rgb)?;
            for (k, px) in rgb.chunks_exact(3).enumerate() {
                cur[k] = lut[lut_index(px[0], px[1], px[2])];
            }
            let mut frame = if prev.is_empty() {
                gif::Frame::from_indexed_pixels(side, side, cur.clone(), None)
            } else {
                delta_frame(&prev, &cur, size as usize)
            };
            frame.delay = delay;
            frame.dispose = gif::DisposalMethod::Keep;
            enc.write_frame(&frame)
                .map_err(|e| PlotError::encode(path, e))?;
            std::mem::swap(&mut prev, &mut cur);
            if cur.is_empty() {
                cur = vec![0u8; npx];
            }
            count += 1;
        }
        enc.into_inner().map_err(|e| PlotError::encode(path, e))?;
        Ok(())
    })?;
    let bytes = fs::metadata(path)
        .map_err(|e| PlotError::io(path, e))?
        .len();
    Ok(GifStats {
        frames: count,
        width: size,
        height: size,
        bytes,
    })
}

/// Palette index of the transparent colour used in delta frames.
const TRANSPARENT: u8 = 127;

/// The global palette (128 RGB entries; the last is the transparent slot) and a
/// 15-bit RGB -> palette index lookup table (nearest entry).
fn palette() -> (Vec<u8>, Vec<u8>) {
    let mut colors: Vec<[u8; 3]> = Vec::new();
    // Greys for text antialiasing, grid and axes.
    for g in 0..=32u32 {
        let v = (g * 255 / 32) as u8;
        colors.push([v, v, v]);
    }
    // Drawing colours and their blends with white and with black.
    let named = [
        LINK,
        TRACE,
        Rgb::GREEN.to_plotters(),
        Rgb::ORANGE.to_plotters(),
    ];
    for c in named {
        for step in 0..8u32 {
            let mix = |v: u8, to: u32| ((u32::from(v) * (8 - step) + to * step) / 8) as u8;
            colors.push([mix(c.0, 255), mix(c.1, 255), mix(c.2, 255)]);
            if step > 0 && step < 6 {
                colors.push([mix(c.0, 0), mix(c.1, 0), mix(c.2, 0)]);
            }
        }
    }
    colors.truncate(TRANSPARENT as usize);
    let mut pal = Vec::with_capacity((TRANSPARENT as usize + 1) * 3);
    for c in &colors {
        pal.extend_from_slice(c);
    }
    // Pad up to 128 entries (the transparent slot is the last), white.
    while pal.len() < (TRANSPARENT as usize + 1) * 3 {
        pal.extend_from_slice(&[255, 255, 255]);
    }
    let mut lut = vec![0u8; 1 << 15];
    for (i, slot) in lut.iter_mut().enumerate() {
        let r = ((i >> 10) & 31) as i32 * 255 / 31;
        let g = ((i >> 5) & 31) as i32 * 255 / 31;
        let b = (i & 31) as i32 * 255 / 31;
        let mut best = 0usize;
        let mut best_d = i32::MAX;
        for (k, c) in colors.iter().enumerate() {
            let dr = r - i32::from(c[0]);
            let dg = g - i32::from(c[1]);
            let db = b - i32::from(c[2]);
            let d = 3 * dr * dr + 4 * dg * dg + 2 * db * db;
            if d < best_d {
                best_d = d;
                best = k;
            }
        }
        *slot = best as u8;
    }
    (pal, lut)
}

fn lut_index(r: u8, g: u8, b: u8) -> usize {
    (usize::from(r >> 3) << 10) | (usize::from(g >> 3) << 5) | usize::from(b >> 3)
}

/// A frame holding only the bounding box of the pixels that changed from `prev` to
/// `cur`, unchanged pixels transparent; a 1x1 transparent frame if nothing changed.
fn delta_frame(prev: &[u8], cur: &[u8], side: usize) -> gif::Frame<'static> {
    let (mut x0, mut y0, mut x1, mut y1) = (side, side, 0usize, 0usize);
    for y in 0..side {
        let row = y * side;
        for x in 0..side {
            if prev[row + x] != cur[row + x] {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    if x0 > x1 {
        return gif::Frame {
            width: 1,
            height: 1,
            buffer: Cow::Owned(vec![TRANSPARENT]),
            transparent: Some(TRANSPARENT),
            ..gif::Frame::default()
        };
    }
    let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
    let mut buf = Vec::with_capacity(w * h);
    for y in y0..=y1 {
        let row = y * side;
        for x in x0..=x1 {
            let c = cur[row + x];
            buf.push(if c == prev[row + x] { TRANSPARENT } else { c });
        }
    }
    gif::Frame {
        left: x0 as u16,
        top: y0 as u16,
        width: w as u16,
        height: h as u16,
        buffer: Cow::Owned(buf),
        transparent: Some(TRANSPARENT),
        ..gif::Frame::default()
    }
}
