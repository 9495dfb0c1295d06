//! Rendering into memory and writing atomically.

use std::io::Write;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, IntoDrawingArea, SVGBackend, WHITE};

use crate::error::PlotError;

/// The SVG drawing area of one figure.
pub(crate) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Renders a figure of `size` pixels with `draw` and writes it to `path` atomically.
pub(crate) fn write_svg(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<(), String>,
) -> Result<(), PlotError> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        let drawn = draw(&root).and_then(|()| root.present().map_err(|e| e.to_string()));
        drawn.map_err(|message| PlotError::Draw {
            path: path.to_path_buf(),
            message,
        })?;
    }
    write_atomic(path, buf.as_bytes()).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// A figure of `rows x cols` panels of `cell` pixels each under `title`, written to `path`
/// like [`write_svg`]: `draw(k, area)` draws panel `k` (row by row).
pub(crate) fn panel_figure(
    path: &Path,
    title: &str,
    (rows, cols): (usize, usize),
    cell: (u32, u32),
    mut draw: impl FnMut(usize, &Area<'_>) -> Result<(), String>,
) -> Result<(), PlotError> {
    const TITLE: u32 = 44;
    let (r, c) = (rows.max(1) as u32, cols.max(1) as u32);
    write_svg(path, (cell.0 * c, cell.1 * r + TITLE), |root| {
        let e = |err: DrawingAreaErrorKind<_>| err.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (head, body) = root.split_vertically(TITLE);
        head.titled(title, ("sans-serif", 24)).map_err(e)?;
        for (k, area) in body
            .split_evenly((r as usize, c as usize))
            .iter()
            .enumerate()
        {
            draw(k, area)?;
        }
        Ok(())
    })
}

/// Writes to a temporary file beside `path` (`.splinessm-PID-plot-XXXX.tmp`, the process id
/// telling a later run whether its writer was killed), then renames it onto `path`.
fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    let mut temp = tempfile::Builder::new()
        .prefix(&format!(".splinessm-{}-plot-", std::process::id()))
        .suffix(".tmp")
        .tempfile_in(dir)?;
    temp.write_all(bytes)?;
    temp.as_file().sync_all()?;
    #[cfg(unix)]
    {
        // As an ordinary new file, not tempfile's owner-only 0600.
        use std::os::unix::fs::PermissionsExt;
        temp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    temp.persist(path).map(drop).map_err(|e| e.error)
}
