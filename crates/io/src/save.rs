//! Writing a population in the format its file name asks for:
//!
//! | extension | what is written |
//! |---|---|
//! | `.json` | the population file ([`crate::write_population_to`]) |
//! | `.npy` | point data only: a float64 array `(nS, nP, d)`, or `(nS, nu, nv, d)` for grids, C order |
//! | `.csv` | point data only (no grids): a header `shape,x,y[,z]` and one row per landmark |
//! | `.vtk`, `.vtp`, `.ply` | 3-D geometry: curves as polylines, surfaces as meshes, points with their index ([`crate::write_mesh`]) |
//! | `.npz` | curves or surfaces on their common basis, no reparameterization ([`crate::write_npz`]) |
//!
//! Any other extension is refused with that list ([`crate::FormatError`]). Every writer
//! validates the population first, so what is written in `.json`, `.npy` and `.csv` reads
//! back to the same population (names are lost in `.npy`, which has none).

use std::io::Write;
use std::path::Path;

use npyz::WriterBuilder;

use crate::error::PopulationError;
use crate::format::Format;
use crate::mesh::{write_mesh, MeshOptions};
use crate::population::Population;
use crate::write::write_population_to;

/// Writes `population` to `out` in `format`.
///
/// # Errors
/// [`PopulationError`] when the population is not valid, when `.npy`/`.csv` is asked for
/// curves or surfaces (or `.csv` for grids), when the point lists differ in length for
/// `.npy`, when a format is asked for that is read only (`.txt`), or when writing fails;
/// the errors of [`write_mesh`] (with [`MeshOptions::default`]) for the 3-D formats.
pub fn write_population_as<W: Write>(
    mut out: W,
    population: &Population,
    format: Format,
) -> Result<(), PopulationError> {
    population.validate()?;
    match format {
        Format::Json => return write_population_to(out, population),
        Format::Vtk | Format::Vtp | Format::Ply => {
            return write_mesh(out, population, format, &MeshOptions::default())
        }
        Format::Txt => {
            return Err(PopulationError::Format(format!(
                ".txt tables are read, not written: write one of {}",
                crate::format::list(Format::OUTPUT)
            )))
        }
        Format::Npz => {
            // The archive needs a seekable writer: it is built in memory, then copied out.
            let bytes = crate::npz::write_npz(std::io::Cursor::new(Vec::new()), population)?;
            out.write_all(bytes.get_ref())
                .map_err(PopulationError::Write)?;
            return out.flush().map_err(PopulationError::Write);
        }
        Format::Npy | Format::Csv => {}
    }
    let Population::Points(shapes) = population else {
        return Err(PopulationError::Format(format!(
            "{}s are written as a population file (.json); .npy and .csv hold point data: \
             sample the shapes first",
            population.kind().as_str()
        )));
    };
    let dim = population.dim();
    let io = PopulationError::Write;
    match format {
        Format::Npy => {
            let n = shapes[0].points.len();
            if let Some(i) = shapes.iter().position(|s| s.points.len() != n) {
                return Err(PopulationError::Format(format!(
                    "shape {i} has {} points but shape 0 has {n}: a .npy array needs the same \
                     number of points in every shape (use .json or .csv)",
                    shapes[i].points.len()
                )));
            }
            if let Some(i) = shapes.iter().position(|s| s.grid != shapes[0].grid) {
                let layout = |g: Option<(usize, usize)>| match g {
                    Some((nu, nv)) => format!("a {nu} x {nv} grid"),
                    None => "a point list".to_string(),
                };
                return Err(PopulationError::Format(format!(
                    "shape {i} is {} but shape 0 is {}: a .npy array needs one layout for every \
                     shape (use .json)",
                    layout(shapes[i].grid),
                    layout(shapes[0].grid)
                )));
            }
            let mut shape = vec![shapes.len() as u64];
            match shapes[0].grid {
                Some((nu, nv)) => shape.extend([nu as u64, nv as u64]),
                None => shape.push(n as u64),
            }
            shape.push(dim as u64);
            let mut npy = npyz::WriteOptions::<f64>::new()
                .default_dtype()
                .shape(&shape)
                .writer(&mut out)
                .begin_nd()
                .map_err(io)?;
            for s in shapes {
                for p in &s.points {
                    npy.extend(p.iter().copied()).map_err(io)?;
                }
            }
            npy.finish().map_err(io)?;
        }
        Format::Csv => {
            if shapes.iter().any(|s| s.grid.is_some()) {
                return Err(PopulationError::Format(
                    "point grids (surface samples) cannot be written as .csv: use .npy or .json"
                        .into(),
                ));
            }
            // The shape column is the only record of which rows make a shape: a name that
            // would not read back as itself (or as one shape) is refused.
            let names: Vec<String> = shapes
                .iter()
                .enumerate()
                .map(|(i, s)| s.name.clone().unwrap_or_else(|| i.to_string()))
                .collect();
            let mut seen = std::collections::HashMap::new();
            for (i, name) in names.iter().enumerate() {
                if name.is_empty() || name.trim() != name || name.starts_with('#') {
                    return Err(PopulationError::Format(format!(
                        "shape {i} is named {name:?}: the shape column of a .csv cannot hold a \
                         name that is empty, starts with '#' or has spaces at its ends (use \
                         .json)"
                    )));
                }
                if let Some(j) = seen.insert(name.as_str(), i) {
                    return Err(PopulationError::Format(format!(
                        "shapes {j} and {i} are both named {name:?} in the shape column of a \
                         .csv: their rows would read back as one shape (use .json)"
                    )));
                }
            }
            let mut w = csv::Writer::from_writer(&mut out);
            let csv_err = |e: csv::Error| PopulationError::Write(std::io::Error::other(e));
            let mut header = vec!["shape".to_string()];
            header.extend((0..dim).map(crate::csv::coordinate_name));
            w.write_record(&header).map_err(csv_err)?;
            for (s, name) in shapes.iter().zip(&names) {
                for p in &s.points {
                    let mut row = vec![name.clone()];
                    row.extend(p.iter().map(|x| format!("{x:?}")));
                    w.write_record(&row).map_err(csv_err)?;
                }
            }
            w.flush().map_err(io)?;
        }
        Format::Json | Format::Txt | Format::Vtk | Format::Vtp | Format::Ply | Format::Npz => {
            unreachable!("handled above")
        }
    }
    out.flush().map_err(io)
}

/// Writes `population` to `path` in the format of its extension (see the module docs),
/// atomically: into a temporary file beside it (`.splinessm-PID-XXXX.tmp`), renamed over
/// `path` when complete. An existing file at `path` is replaced.
///
/// # Errors
/// [`PopulationError::UnknownFormat`] for an extension that names no output format; as
/// [`write_population_as`]; and [`PopulationError::Write`] when the file cannot be created
/// or renamed.
pub fn save_population(population: &Population, path: &Path) -> Result<(), PopulationError> {
    let format = Format::for_output(path)?;
    // Validate and encode before touching the file system.
    let mut bytes = Vec::new();
    write_population_as(&mut bytes, population, format)?;
    write_atomic(path, &bytes).map_err(PopulationError::Write)
}

/// Writes `bytes` to `path` through a temporary file beside it (`.splinessm-*.tmp`),
/// renamed over `path` when complete: a reader sees the old file or the new one, never a
/// part.
///
/// # Errors
/// The operating system's error when the file cannot be created, written or renamed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".splinessm-{}-", std::process::id()))
        .suffix(".tmp")
        .tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}
