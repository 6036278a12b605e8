//! `mrimp report OUT_DIR`: `OUT_DIR/report.html`, one self-contained page (`mrimp::report`).

use std::io::Write;

use crate::cli::ReportArgs;
use crate::commands::sweep::write_atomic;
use crate::error::Error;

/// Writes `dir/report.html` and says where.
pub fn write_report(dir: &std::path::Path, quiet: bool) -> Result<(), Error> {
    write_report_titled(dir, None, quiet)
}

/// [`write_report`] with the page titled `title` instead of the directory's name (`run` writes
/// its report in the staging directory, whose name is not the one the results end up in).
pub fn write_report_titled(
    dir: &std::path::Path,
    title: Option<&str>,
    quiet: bool,
) -> Result<(), Error> {
    let mut input = mrimp::report::collect(dir).map_err(Error::Usage)?;
    if let Some(title) = title {
        input.title = title.to_string();
    }
    let page = mrimp::report::render(&input);
    let path = dir.join("report.html");
    write_atomic(&path, |w| w.write_all(page.as_bytes()))?;
    if !quiet {
        say!(
            "report: {} ({} figures, {} tables)",
            path.display(),
            input.figures.len(),
            input.tables.len()
        );
    }
    Ok(())
}

/// Runs the command.
pub fn run(args: &ReportArgs) -> Result<(), Error> {
    write_report(&args.dir, false)
}
