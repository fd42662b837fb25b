use std::path::Path;

use crate::error::Result;
use crate::io::write_atomically;

/// An RGB image, row-major from the top-left corner.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// One RGB triple per pixel.
    pub pixels: Vec<[u8; 3]>,
}

impl Image {
    /// An image filled with `color`.
    pub fn filled(width: usize, height: usize, color: [u8; 3]) -> Self {
        Image {
            width,
            height,
            pixels: vec![color; width * height],
        }
    }

    /// Set a pixel (ignored outside the image).
    pub fn set(&mut self, x: isize, y: isize, color: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.pixels[y as usize * self.width + x as usize] = color;
        }
    }

    /// Copy `other` in with its top-left corner at `(x, y)`.
    pub fn blit(&mut self, other: &Image, x: usize, y: usize) {
        for row in 0..other.height {
            for col in 0..other.width {
                self.set(
                    (x + col) as isize,
                    (y + row) as isize,
                    other.pixels[row * other.width + col],
                );
            }
        }
    }

    /// How many pixels differ from `background`.
    pub fn count_not(&self, background: [u8; 3]) -> usize {
        self.pixels.iter().filter(|&&p| p != background).count()
    }

    /// Write as PNG, atomically.
    pub fn write_png(&self, path: &Path) -> Result<()> {
        let data: Vec<u8> = self.pixels.iter().flatten().copied().collect();
        write_atomically(path, |w| {
            let mut enc = png::Encoder::new(w, self.width as u32, self.height as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut writer = enc.write_header().map_err(std::io::Error::other)?;
            writer
                .write_image_data(&data)
                .map_err(std::io::Error::other)?;
            writer.finish().map_err(std::io::Error::other)
        })
    }
}
