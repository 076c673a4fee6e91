//! `cargo xtask merge`: shard files back into panels, written like a one-machine run.

use super::{out_dir, summary_line, Options, Status};
use crate::write::write_panel;
use nasch_panels::checks::evaluate_panel;
use std::path::Path;

/// `merge`: shard files back into panels, written like a one-machine run.
pub(super) fn merge(opts: &Options, root: &Path, status: &mut Status) {
    let merged =
        nasch_panels::shard::merge(&opts.paths).and_then(|r| Ok((r, out_dir(opts, root)?)));
    let (results, dir) = match merged {
        Ok(x) => x,
        Err(e) => return status.fail(e),
    };
    for r in &results {
        match write_panel(r, &dir) {
            Ok(_) => println!("{} (merged)", summary_line(r, &dir)),
            Err(e) => status.fail(e.in_panel(&r.panel.id)),
        }
        if opts.check {
            let outcomes = evaluate_panel(r);
            for (e, o) in &outcomes {
                println!("{}", nasch_panels::checks::report_line(r, e, o));
                if !o.passed {
                    status.failed();
                }
            }
            let holds = outcomes.iter().filter(|(_, o)| o.passed).count();
            println!("{holds} of {} expectations hold", outcomes.len());
        }
    }
}
