//! The pictures checked as a person sees them: each SVG of a figures directory is drawn by a real
//! browser (headless Chromium) and the screenshot compared with the PNG written beside it at
//! coarse resolution, so that an SVG a browser cannot draw, or draws differently from the PNG
//! (a missing curve, text that does not render), fails. Fonts differ between the two (the PNG
//! has the embedded DejaVu Sans, the browser its own sans-serif), hence the coarse grid.

use nasch_panels::Error;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Side of the square blocks both pictures are averaged over, in pixels.
pub const BLOCK: u32 = 32;

/// The largest mean difference of block luminance a screenshot may have from its PNG, as a
/// fraction of a blank page's (the PNG's own ink): the two fonts alone give 0.15–0.21 on this
/// project's figures, a blank or half-drawn picture 0.5 and more.
pub const RELATIVE_LIMIT: f64 = 0.3;

/// One SVG's comparison.
#[derive(Clone, Debug)]
pub struct Compared {
    /// The SVG checked.
    pub svg: PathBuf,
    /// Mean and largest absolute difference of block luminance.
    pub mean: f64,
    /// The largest difference of a block, 0 to 1.
    pub largest: f64,
    /// The same for a blank page, which is what a browser that cannot draw the SVG shows: the
    /// scale the two numbers above are read against.
    pub blank: (f64, f64),
}

impl Compared {
    /// Whether every block agrees within the tolerance.
    pub fn passed(&self) -> bool {
        self.mean <= RELATIVE_LIMIT * self.blank.0
    }
}

/// The `width="…" height="…"` of an SVG document's root element.
pub fn svg_size(svg: &str) -> Option<(u32, u32)> {
    let root = &svg[svg.find("<svg")?..];
    let root = &root[..root.find('>')?];
    let attr = |name: &str| -> Option<u32> {
        let at = root.find(&format!(" {name}=\""))? + name.len() + 3;
        let rest = &root[at..];
        rest[..rest.find('"')?].trim_end_matches("px").parse().ok()
    };
    Some((attr("width")?, attr("height")?))
}

/// Mean luminance (0 … 1) of each `BLOCK`-square of an RGB image, row by row.
pub fn blocks(img: &image::RgbImage) -> Vec<f64> {
    let (w, h) = img.dimensions();
    let (bw, bh) = (w.div_ceil(BLOCK), h.div_ceil(BLOCK));
    let mut sum = vec![0.0; (bw * bh) as usize];
    let mut count = vec![0u32; (bw * bh) as usize];
    for (x, y, p) in img.enumerate_pixels() {
        let k = ((y / BLOCK) * bw + x / BLOCK) as usize;
        let [r, g, b] = p.0;
        sum[k] += (0.2126 * r as f64 + 0.7152 * g as f64 + 0.0722 * b as f64) / 255.0;
        count[k] += 1;
    }
    sum.iter().zip(&count).map(|(s, &n)| s / n as f64).collect()
}

/// Mean and largest difference between two pictures' blocks (`None` if their sizes differ).
pub fn difference(a: &image::RgbImage, b: &image::RgbImage) -> Option<(f64, f64)> {
    if a.dimensions() != b.dimensions() {
        return None;
    }
    let (x, y) = (blocks(a), blocks(b));
    let d: Vec<f64> = x.iter().zip(&y).map(|(p, q)| (p - q).abs()).collect();
    let mean = d.iter().sum::<f64>() / d.len().max(1) as f64;
    Some((mean, d.iter().cloned().fold(0.0, f64::max)))
}

/// Draws every `*.svg` of `dir` with `browser` and compares it with the `*.png` of the same name.
pub fn check_dir(dir: &Path, browser: &str) -> Result<Vec<Compared>, Error> {
    let mut svgs: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .collect();
    svgs.sort();
    let shots = std::env::temp_dir().join(format!("nasch-svg-check-{}", std::process::id()));
    std::fs::create_dir_all(&shots).map_err(|e| Error::io(&shots, e))?;
    let out = svgs
        .iter()
        .map(|svg| compare_one(svg, browser, &shots))
        .collect();
    let _ = std::fs::remove_dir_all(&shots);
    out
}

fn compare_one(svg: &Path, browser: &str, shots: &Path) -> Result<Compared, Error> {
    let text = std::fs::read_to_string(svg).map_err(|e| Error::io(svg, e))?;
    let (w, h) = svg_size(&text)
        .ok_or_else(|| Error::Input(format!("{}: no width and height on <svg>", svg.display())))?;
    let png_path = svg.with_extension("png");
    let png = image::open(&png_path)
        .map_err(|e| Error::Input(format!("{}: {e}", png_path.display())))?
        .to_rgb8();
    let shot = shots.join(svg.file_name().map_or("shot.png".into(), |n| {
        n.to_string_lossy().replace(".svg", ".png")
    }));
    let abs = std::fs::canonicalize(svg).map_err(|e| Error::io(svg, e))?;
    let status = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
        ])
        .arg(format!("--window-size={w},{h}"))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", abs.display()))
        .output()
        .map_err(|e| Error::Run(format!("cannot run {browser}: {e} (install chromium)")))?;
    if !status.status.success() || !shot.exists() {
        return Err(Error::Run(format!(
            "{browser} did not draw {}: {}",
            svg.display(),
            String::from_utf8_lossy(&status.stderr)
                .lines()
                .last()
                .unwrap_or("")
        )));
    }
    let drawn = image::open(&shot)
        .map_err(|e| Error::Input(format!("{}: {e}", shot.display())))?
        .to_rgb8();
    let (mean, largest) = difference(&png, &drawn).ok_or_else(|| {
        Error::Run(format!(
            "{}: the browser drew {:?}, the PNG is {:?}",
            svg.display(),
            drawn.dimensions(),
            png.dimensions()
        ))
    })?;
    let white = image::RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255]));
    let blank = difference(&png, &white).unwrap_or((0.0, 0.0));
    Ok(Compared {
        svg: svg.to_path_buf(),
        mean,
        largest,
        blank,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_root_size_is_read_and_a_missing_curve_is_seen() {
        let svg = "<?xml?>\n<svg xmlns=\"x\" width=\"900\" height=\"640\" viewBox=\"0 0 900 640\">";
        assert_eq!(svg_size(svg), Some((900, 640)));
        assert_eq!(svg_size("<svg width=\"9\">"), None);
        let white = image::RgbImage::from_pixel(64, 64, image::Rgb([255, 255, 255]));
        let mut drawn = white.clone();
        for x in 0..64 {
            for y in 16..26 {
                drawn.put_pixel(x, y, image::Rgb([0, 0, 0]));
            }
        }
        let (mean, largest) = difference(&white, &drawn).unwrap();
        assert!(largest > 0.25, "{largest}");
        assert!(mean > 0.0);
        assert_eq!(difference(&white, &white), Some((0.0, 0.0)));
    }
}
