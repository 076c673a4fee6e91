//! Drawing a space-time panel: one raster per series, side by side, one pixel per site and
//! step (space to the right, time downwards, vehicles coloured by speed, white empty), so that
//! jams show as stripes moving backwards. The PNG is the raster with its labels; the SVG embeds
//! the same raster (as a PNG) with the labels as text.

use crate::register_font;
use nasch_core::SpaceTime;
use nasch_panels::runner::PanelResult;
use nasch_panels::Error;
use plotters::prelude::*;

const LEFT: u32 = 80;
const RIGHT: u32 = 30;
const TOP: u32 = 80;
const BOTTOM: u32 = 110;
const GAP: u32 = 50;

/// Speed colours from jammed (red) to free (blue).
const PALETTE: [(u8, u8, u8); 6] = [
    (200, 20, 20),
    (240, 130, 0),
    (205, 175, 0),
    (40, 160, 60),
    (0, 150, 170),
    (30, 70, 200),
];

/// The colour of speed `v` of `vmax`: the palette stretched over `0..=vmax`.
pub fn speed_color(v: u8, vmax: u32) -> (u8, u8, u8) {
    let f = if vmax == 0 {
        0.0
    } else {
        v as f64 / vmax as f64 * (PALETTE.len() - 1) as f64
    };
    let (i, t) = (f.floor() as usize, f - f.floor());
    let a = PALETTE[i.min(PALETTE.len() - 1)];
    let b = PALETTE[(i + 1).min(PALETTE.len() - 1)];
    let mix = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * t).round() as u8;
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A text to draw: position, size, string.
struct Label {
    x: i32,
    y: i32,
    size: u32,
    text: String,
}

/// Renders the panel to PNG bytes and an SVG document.
pub fn render(r: &PanelResult) -> Result<(Vec<u8>, String), Error> {
    register_font()?;
    let d = r.diagrams();
    let Some(first) = d.first() else {
        return Err(Error::Plot("a space-time panel with no diagram".into()));
    };
    let (w, t) = (first.sites as u32, first.steps as u32);
    let n = d.len() as u32;
    let width = LEFT + RIGHT + n * w + (n - 1) * GAP;
    let height = TOP + BOTTOM + t;
    let mut rgb = vec![255u8; (width * height * 3) as usize];
    let vmax = r
        .series
        .iter()
        .map(|s| s.series.model_columns().vmax)
        .max()
        .unwrap_or(1);
    for (k, st) in d.iter().enumerate() {
        let x0 = LEFT + k as u32 * (w + GAP);
        blit(&mut rgb, width, (x0, TOP), st, vmax);
    }
    let labels = labels(r, (w, t), vmax, width);
    // The SVG embeds the raster without text; the PNG gets the text drawn in.
    let raster = encode(&rgb, width, height)?;
    let svg = svg(
        &raster,
        (width, height),
        &labels,
        vmax,
        (TOP + t) as i32 + 52,
    );
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        for l in &labels {
            root.draw(&Text::new(
                l.text.as_str(),
                (l.x, l.y),
                ("sans-serif", l.size).into_font().color(&BLACK),
            ))
            .map_err(|e| Error::Plot(format!("labels: {e}")))?;
        }
        legend_boxes(&root, vmax, (TOP + t) as i32 + 52)?;
        root.present()
            .map_err(|e| Error::Plot(format!("drawing the PNG: {e}")))?;
    }
    Ok((encode(&rgb, width, height)?, svg))
}

fn blit(rgb: &mut [u8], width: u32, (x0, y0): (u32, u32), st: &SpaceTime, vmax: u32) {
    for t in 0..st.steps {
        let row = st.row(t);
        let base = (((y0 + t as u32) * width + x0) * 3) as usize;
        for (x, &v) in row.iter().enumerate() {
            if v != SpaceTime::EMPTY {
                let (r, g, b) = speed_color(v, vmax);
                rgb[base + 3 * x..base + 3 * x + 3].copy_from_slice(&[r, g, b]);
            }
        }
    }
    // A thin frame around the window.
    let mut px = |x: u32, y: u32| {
        let i = ((y * width + x) * 3) as usize;
        rgb[i..i + 3].copy_from_slice(&[0, 0, 0]);
    };
    let (w, h) = (st.sites as u32, st.steps as u32);
    for x in x0 - 1..=x0 + w {
        px(x, y0 - 1);
        px(x, y0 + h);
    }
    for y in y0 - 1..=y0 + h {
        px(x0 - 1, y);
        px(x0 + w, y);
    }
    // Tick marks outside the frame: sites below, steps to the left.
    for x in ticks(w) {
        for d in 1..=6 {
            px(x0 + x, y0 + h + d);
        }
    }
    for y in ticks(h) {
        for d in 1..=6 {
            px(x0 - 1 - d, y0 + y);
        }
    }
}

/// Tick positions `0, step, 2 step, … < n` with a round step giving at most 6 intervals.
fn ticks(n: u32) -> Vec<u32> {
    let step = [10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 5000, 10_000]
        .into_iter()
        .find(|&s| n / s <= 6)
        .unwrap_or(n.max(1));
    (0..n).step_by(step as usize).collect()
}

fn labels(r: &PanelResult, (w, t): (u32, u32), vmax: u32, width: u32) -> Vec<Label> {
    let mut out = vec![Label {
        x: (width / 2) as i32 - 8 * r.panel.title.chars().count() as i32 / 2,
        y: 18,
        size: 22,
        text: r.panel.title.clone(),
    }];
    let win = r.diagrams()[0].first_site;
    for (k, s) in r.series.iter().enumerate() {
        let x0 = (LEFT + k as u32 * (w + GAP)) as i32;
        out.push(Label {
            x: x0,
            y: TOP as i32 - 28,
            size: 17,
            text: s.series.label.clone(),
        });
        let bottom = (TOP + t) as i32 + 9;
        for x in ticks(w) {
            let text = (win + x as u64).to_string();
            out.push(Label {
                x: x0 + x as i32 - 4 * text.len() as i32,
                y: bottom,
                size: 13,
                text,
            });
        }
        out.push(Label {
            x: x0 + w as i32 / 2 - 110,
            y: bottom + 18,
            size: 14,
            text: "site (vehicles move to the right) →".into(),
        });
    }
    for y in ticks(t) {
        let text = (y + 1).to_string();
        out.push(Label {
            x: LEFT as i32 - 12 - 8 * text.len() as i32,
            y: (TOP + y) as i32 - 7,
            size: 13,
            text,
        });
    }
    out.push(Label {
        x: 4,
        y: TOP as i32 - 28,
        size: 14,
        text: "time step ↓".into(),
    });
    // The colour key: one swatch per speed with the speed written under it.
    let key_y = (TOP + t) as i32 + 52;
    out.push(Label {
        x: LEFT as i32,
        y: key_y + 2,
        size: 15,
        text: "speed of the last move:".into(),
    });
    for v in 0..=vmax.min(KEY_MAX) {
        out.push(Label {
            x: key_x(v) + KEY_W as i32 / 2 - 4 * v.to_string().len() as i32,
            y: key_y + KEY_H as i32 + 3,
            size: 13,
            text: v.to_string(),
        });
    }
    out.push(Label {
        x: key_x(vmax.min(KEY_MAX) + 1) + 6,
        y: key_y + 2,
        size: 15,
        text: legend_text(vmax),
    });
    out
}

/// Swatches of the colour key, their size and where speed `v`'s starts.
const KEY_W: u32 = 30;
const KEY_H: u32 = 18;
const KEY_MAX: u32 = 20;
fn key_x(v: u32) -> i32 {
    LEFT as i32 + 190 + v as i32 * (KEY_W as i32 + 6)
}

fn legend_text(vmax: u32) -> String {
    format!("(0 jammed … {vmax} free); white: empty site")
}

/// Colour swatches of the key, one per speed (their numbers are labels).
fn legend_boxes<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    vmax: u32,
    key_y: i32,
) -> Result<(), Error> {
    for v in 0..=vmax.min(KEY_MAX) {
        let (r, g, b) = speed_color(v as u8, vmax);
        let x = key_x(v);
        root.draw(&Rectangle::new(
            [(x, key_y), (x + KEY_W as i32, key_y + KEY_H as i32)],
            RGBColor(r, g, b).filled(),
        ))
        .map_err(|e| Error::Plot(format!("legend: {e}")))?;
    }
    Ok(())
}

fn encode(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, Error> {
    let img = image::RgbImage::from_raw(width, height, rgb.to_vec())
        .ok_or_else(|| Error::Plot("bitmap buffer has the wrong size".into()))?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| Error::Plot(format!("encoding the PNG: {e}")))?;
    Ok(png)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn svg(
    raster: &[u8],
    (width, height): (u32, u32),
    labels: &[Label],
    vmax: u32,
    key_y: i32,
) -> String {
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" \
         viewBox=\"0 0 {width} {height}\">\n<image x=\"0\" y=\"0\" width=\"{width}\" \
         height=\"{height}\" style=\"image-rendering:pixelated\" href=\"data:image/png;base64,{}\"/>\n",
        base64(raster)
    );
    for l in labels {
        // plotters places text by its top-left corner; SVG by the baseline.
        s += &format!(
            "<text x=\"{}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"{}\">{}</text>\n",
            l.x,
            l.y + l.size as i32 * 4 / 5,
            l.size,
            escape(&l.text)
        );
    }
    for v in 0..=vmax.min(KEY_MAX) {
        let (r, g, b) = speed_color(v as u8, vmax);
        s += &format!(
            "<rect x=\"{}\" y=\"{key_y}\" width=\"{KEY_W}\" height=\"{KEY_H}\" fill=\"rgb({r},{g},{b})\"/>\n",
            key_x(v)
        );
    }
    s + "</svg>\n"
}

/// Standard base64 (RFC 4648, with padding), for the raster embedded in the SVG.
fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(A[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648() {
        for (input, want) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), want);
        }
    }

    #[test]
    fn speeds_run_from_red_to_blue() {
        assert_eq!(speed_color(0, 5), PALETTE[0]);
        assert_eq!(speed_color(5, 5), PALETTE[5]);
        assert_eq!(speed_color(1, 1), PALETTE[5]);
    }
}
