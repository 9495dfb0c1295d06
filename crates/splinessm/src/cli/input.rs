//! Reading the population a command is given, through the library's reader (any format, by
//! extension); its errors name the file, the shape and the field.

use std::path::Path;

use anyhow::{bail, Result};
use clap::ValueEnum;
use splinessm::{Layout, Order, Population, ReadOptions};

/// `--layout`: how a table (`.csv`, `.txt`) makes shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LayoutArg {
    /// One row per landmark: shape,x,y[,z] (columns by the header's names, in any order).
    Long,
    /// One row per shape (a name first, optionally), --dim coordinates per point.
    Wide,
    /// One column per shape (a header row of names, optionally), --dim coordinates per
    /// point down the column.
    Columns,
}

/// `--order`: how a wide table's coordinates follow each other.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum OrderArg {
    /// x1 .. xn, then y1 .. yn (then z1 .. zn).
    Blocks,
    /// x1, y1, x2, y2, ...
    Interleaved,
}

/// The options of every command that reads point data from a table.
#[derive(clap::Args, Debug, Clone)]
pub struct LayoutArgs {
    /// How a .csv or .txt table makes shapes: long (one row per landmark), wide (one row
    /// per shape) or columns (one column per shape; the hands' shapes.txt).
    #[arg(long, value_enum, default_value = "long")]
    pub layout: LayoutArg,
    /// D: the points' dimension in a wide or columns table.
    #[arg(long, value_name = "D")]
    pub dim: Option<usize>,
    /// The order of a shape's coordinates in a wide or columns table: blocks (all x, then
    /// all y) or interleaved (x1, y1, x2, y2, ...).
    #[arg(long, value_enum, default_value = "blocks")]
    pub order: OrderArg,
    /// The header name of a long table's shape column (default: the column named shape,
    /// specimen, id, subject or name). A landmark, point or index column orders each
    /// shape's points; other columns are ignored, with a note.
    #[arg(long, value_name = "NAME")]
    pub shape_column: Option<String>,
}

impl LayoutArgs {
    /// The library's read options.
    pub fn options(&self) -> Result<ReadOptions> {
        let order = match self.order {
            OrderArg::Blocks => Order::Blocks,
            OrderArg::Interleaved => Order::Interleaved,
        };
        let layout = match (self.layout, self.dim) {
            (LayoutArg::Long, None) => Layout::Long,
            (LayoutArg::Long, Some(_)) => {
                bail!("--dim is for --layout wide or columns (a long table's header names the coordinates)")
            }
            (_, None) => bail!(
                "--layout {} needs --dim D, the points' dimension",
                self.layout
                    .to_possible_value()
                    .map_or("wide".into(), |v| v.get_name().to_owned())
            ),
            (_, Some(0)) => bail!("--dim must be at least 1"),
            (LayoutArg::Wide, Some(dim)) => Layout::Wide { dim, order },
            (LayoutArg::Columns, Some(dim)) => Layout::Columns { dim, order },
        };
        if layout == Layout::Long && self.order != OrderArg::Blocks {
            bail!("--order is for --layout wide or columns");
        }
        if self.shape_column.is_some() && layout != Layout::Long {
            bail!(
                "--shape-column is for --layout long (a wide or columns table has no shape column)"
            );
        }
        Ok(ReadOptions {
            layout,
            shape_column: self.shape_column.clone(),
        })
    }
}

/// Reads and checks the population at `path`.
pub fn load(path: &Path) -> Result<Population> {
    Ok(splinessm::read(path)?)
}

/// Reads and checks the population at `path`, a table in the layout of `layout`.
pub fn load_with(path: &Path, layout: &LayoutArgs) -> Result<Population> {
    let (population, notes) = splinessm::read_noted(path, &layout.options()?)?;
    for note in notes {
        eprintln!("note: {}: {note}", path.display());
    }
    Ok(population)
}

/// Reads the population at `path` (a table in the layout of `layout`) for a computation on
/// the whole population (covariance, model, alignment, quality, optimization): checked as
/// well for point sets that do not correspond ([`splinessm::check_population`]), with the
/// file named in the message.
pub fn load_population(path: &Path, layout: &LayoutArgs) -> Result<Population> {
    let population = load_with(path, layout)?;
    if let Err(e) = splinessm::check_population(&population) {
        bail!("{}: {e}", path.display());
    }
    Ok(population)
}

/// Reads the curves or surfaces at `path` for a computation on the whole population, checked
/// as [`load_population`] checks.
pub fn load_shapes(path: &Path) -> Result<Population> {
    let population = load(path)?;
    if let Err(e) = splinessm::check_population(&population) {
        bail!("{}: {e}", path.display());
    }
    Ok(population)
}

/// Reads point data, refusing curves and surfaces.
pub fn load_points(path: &Path, layout: &LayoutArgs) -> Result<Population> {
    let population = load_with(path, layout)?;
    if !matches!(population, Population::Points(_)) {
        bail!(
            "{}: the population holds {}s, not point sets: this needs \"type\": \"points\"",
            path.display(),
            population.kind().as_str()
        );
    }
    Ok(population)
}
