//! `cargo xtask svg-check`: every committed SVG drawn by a real browser against its PNG.

use super::{Options, Status};
use nasch_panels::Error;
use std::path::Path;

/// `svg-check`: every SVG of the figures directory (`--out`, default `figures/`) drawn by
/// headless Chromium (`NASCH_BROWSER` names another) and compared with its PNG.
pub(super) fn svg_check(opts: &Options, root: &Path, status: &mut Status) {
    let dir = opts.out.clone().unwrap_or_else(|| root.join("figures"));
    let browser = std::env::var("NASCH_BROWSER").unwrap_or_else(|_| "chromium".into());
    match nasch_plot::svgcheck::check_dir(&dir, &browser) {
        Ok(all) => {
            for c in &all {
                println!(
                    "{} {}: block luminance off by {:.4} on average, {:.3} at most \
                     (a blank page: {:.4}, {:.3})",
                    if c.passed() { "PASS" } else { "FAIL" },
                    c.svg.display(),
                    c.mean,
                    c.largest,
                    c.blank.0,
                    c.blank.1
                );
            }
            let failed = all.iter().filter(|c| !c.passed()).count();
            println!(
                "{} of {} SVGs drawn by {browser} as their PNGs (limit: {} of a blank page's \
                 difference, on blocks of {} pixels)",
                all.len() - failed,
                all.len(),
                nasch_plot::svgcheck::RELATIVE_LIMIT,
                nasch_plot::svgcheck::BLOCK
            );
            if failed > 0 {
                status.fail(Error::Run(format!(
                    "{failed} SVG(s) differ from their PNGs"
                )));
            }
        }
        Err(e) => status.fail(e),
    }
}
