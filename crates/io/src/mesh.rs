//! A population as 3-D geometry for ParaView and other viewers: legacy VTK (`.vtk`), VTK
//! XML polydata (`.vtp`) and PLY (`.ply`), all ASCII.
//!
//! | shapes | written as |
//! |---|---|
//! | curves | polylines through `N` samples `S_i(R_i(u_j))`, `u_j = j / (N - 1)` ([`MeshOptions::curve_samples`]) |
//! | surfaces | quadrilateral meshes of the `N x N` grid of samples `S_i(R_i(u_j, v_k))` ([`MeshOptions::surface_samples`]) |
//! | point lists (landmarks) | the points, each also a vertex cell, joined in order by a polyline |
//! | point grids | the points and the quadrilaterals of their grid |
//!
//! Every point carries two integer attributes: `shape`, the index of its shape (from 0),
//! and `index`, its index within the shape (the landmark's number, or `i * nv + j` in a
//! grid), so that a viewer can colour corresponding landmarks alike. Points of dimension 1
//! or 2 get zero coordinates up to three. The shapes' names go into comments (XML
//! comments in `.vtp`, `comment` lines in `.ply`; the legacy format has its title line
//! only). In `.ply` the polylines are `edge` elements (`vertex1`, `vertex2`), the
//! quadrilaterals `face` elements (`vertex_indices`).

use std::fmt::Write as _;
use std::io::Write;

use splinessm_geometry::limits::{samples_fit, MAX_COORDINATES};

use crate::error::PopulationError;
use crate::format::Format;
use crate::population::Population;

/// How curves and surfaces are sampled for the 3-D formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MeshOptions {
    /// Samples per curve (at least 2).
    pub curve_samples: usize,
    /// Samples per direction of a surface (at least 2).
    pub surface_samples: usize,
}

impl Default for MeshOptions {
    /// 101 samples per curve, a 33 x 33 grid per surface.
    fn default() -> Self {
        Self {
            curve_samples: 101,
            surface_samples: 33,
        }
    }
}

/// The geometry to write: points with their attributes, and cells.
#[derive(Debug, Default)]
struct Mesh {
    /// Every point, in three coordinates.
    points: Vec<[f64; 3]>,
    /// The `shape` attribute of every point.
    shape: Vec<usize>,
    /// The `index` attribute of every point.
    index: Vec<usize>,
    /// Vertex cells (a point each).
    verts: Vec<usize>,
    /// Polylines, as lists of point indices.
    lines: Vec<Vec<usize>>,
    /// Quadrilaterals.
    quads: Vec<[usize; 4]>,
    /// `name` of every shape, where it has one.
    names: Vec<Option<String>>,
    /// What the file holds, for its title.
    title: String,
}

impl Mesh {
    /// Adds a shape's points (`nu x nv` grid, u-major, or a list); `vertices` adds a vertex
    /// cell per point.
    fn add(
        &mut self,
        shape: usize,
        points: Vec<[f64; 3]>,
        grid: Option<(usize, usize)>,
        vertices: bool,
    ) {
        let base = self.points.len();
        let n = points.len();
        self.points.extend(points);
        self.shape.extend(std::iter::repeat_n(shape, n));
        self.index.extend(0..n);
        if vertices {
            self.verts.extend(base..base + n);
        }
        match grid {
            Some((nu, nv)) => {
                for i in 0..nu.saturating_sub(1) {
                    for j in 0..nv.saturating_sub(1) {
                        let at = |a: usize, b: usize| base + a * nv + b;
                        self.quads
                            .push([at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
                    }
                }
            }
            None => self.lines.push((base..base + n).collect()),
        }
    }
}

/// A point in three coordinates.
fn in_3d(p: &[f64]) -> [f64; 3] {
    let mut out = [0.0; 3];
    out[..p.len()].copy_from_slice(p);
    out
}

/// The parameters `j / (n - 1)`.
fn uniform(n: usize) -> Vec<f64> {
    let last = (n - 1) as f64;
    (0..n).map(|j| j as f64 / last).collect()
}

/// The mesh of `population`.
fn mesh(population: &Population, options: &MeshOptions) -> Result<Mesh, PopulationError> {
    let format = |m: String| PopulationError::Format(m);
    let dim = population.dim();
    if dim > 3 {
        return Err(format(format!(
            "the shapes have {dim} dimensions: .vtk, .vtp and .ply hold points of 1 to 3 \
             dimensions (use .json, .npy or .csv)"
        )));
    }
    let kind = population.kind().as_str();
    let mut mesh = Mesh {
        names: (0..population.len())
            .map(|i| population.name(i).map(str::to_owned))
            .collect(),
        ..Mesh::default()
    };
    let check = |n: usize, grid: bool, what: &str| -> Result<(), PopulationError> {
        if n < 2 {
            return Err(format(format!("{what} must be at least 2, got {n}")));
        }
        if !samples_fit(n, grid, population.len(), 3) {
            return Err(format(format!(
                "the samples of {} {kind}s would have more than {MAX_COORDINATES} coordinates: \
                 choose fewer {what}",
                population.len()
            )));
        }
        Ok(())
    };
    match population {
        Population::Curves(curves) => {
            let n = options.curve_samples;
            check(n, false, "samples per curve")?;
            let u = uniform(n);
            for (i, c) in curves.iter().enumerate() {
                let points = u.iter().map(|&t| in_3d(&c.point(t))).collect();
                mesh.add(i, points, None, false);
            }
            mesh.title = format!("{} curves sampled at {n} points", curves.len());
        }
        Population::Closed(curves) => {
            // u = j / (n - 1) from 0 to 1: the last sample is the first again, so the
            // polyline closes.
            let n = options.curve_samples;
            check(n, false, "samples per curve")?;
            let u = uniform(n);
            for (i, c) in curves.iter().enumerate() {
                let points = u.iter().map(|&t| in_3d(&c.point(t))).collect();
                mesh.add(i, points, None, false);
            }
            mesh.title = format!(
                "{} closed curves sampled at {n} points (the last is the first)",
                curves.len()
            );
        }
        Population::Surfaces(surfaces) => {
            let n = options.surface_samples;
            check(n, true, "samples per direction of a surface")?;
            let u = uniform(n);
            for (i, s) in surfaces.iter().enumerate() {
                let points = u
                    .iter()
                    .flat_map(|&a| u.iter().map(move |&b| (a, b)))
                    .map(|(a, b)| in_3d(&s.point(a, b)))
                    .collect();
                mesh.add(i, points, Some((n, n)), false);
            }
            mesh.title = format!("{} surfaces sampled on {n} x {n} grids", surfaces.len());
        }
        Population::Points(sets) => {
            for (i, s) in sets.iter().enumerate() {
                let points = s.points.iter().map(|p| in_3d(p)).collect();
                mesh.add(i, points, s.grid, true);
            }
            mesh.title = format!("{} point sets", sets.len());
        }
    }
    Ok(mesh)
}

/// Writes `population` to `out` in the 3-D `format` (`.vtk`, `.vtp` or `.ply`; see the
/// module docs), curves and surfaces sampled as `options` says.
///
/// ```
/// use splinessm_io::{parse_population, write_mesh, Format, MeshOptions};
/// let pop = parse_population(r#"{"shapes": [{"type": "points", "name": "a",
///     "points": [[0, 0], [1, 0], [1, 1]]}]}"#).unwrap();
/// let mut out = Vec::new();
/// write_mesh(&mut out, &pop, Format::Ply, &MeshOptions::default()).unwrap();
/// let text = String::from_utf8(out).unwrap();
/// assert!(text.contains("element vertex 3\n"));
/// assert!(text.contains("comment shape 0: a\n"));
/// assert!(text.ends_with("end_header\n0 0 0 0 0\n1.0 0 0 0 1\n1.0 1.0 0 0 2\n0 1\n1 2\n"));
/// ```
///
/// # Errors
/// [`PopulationError::Format`] for points of more than three dimensions, a format that is
/// not a 3-D one, or samples that are too few or too many; the validation error; and
/// [`PopulationError::Write`] when writing fails.
pub fn write_mesh<W: Write>(
    mut out: W,
    population: &Population,
    format: Format,
    options: &MeshOptions,
) -> Result<(), PopulationError> {
    population.validate()?;
    let mesh = mesh(population, options)?;
    let text = match format {
        Format::Vtk => legacy(&mesh),
        Format::Vtp => xml(&mesh),
        Format::Ply => ply(&mesh),
        other => {
            return Err(PopulationError::Format(format!(
                "{other} is not a 3-D format (.vtk, .vtp, .ply)"
            )))
        }
    };
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(PopulationError::Write)
}

/// A number as text that reads back to the same `f64`.
fn num(x: f64) -> String {
    // Debug is the shortest representation that round-trips; `-0.0` is written as 0.
    if x == 0.0 {
        "0".into()
    } else {
        format!("{x:?}")
    }
}

/// The point list, one point per line.
fn point_lines(mesh: &Mesh, out: &mut String) {
    for p in &mesh.points {
        let _ = writeln!(out, "{} {} {}", num(p[0]), num(p[1]), num(p[2]));
    }
}

/// A one-line title without line breaks, at most 255 characters (the legacy limit).
fn title(mesh: &Mesh) -> String {
    let mut t = format!("splinessm: {}", mesh.title);
    t.retain(|c| c != '\n' && c != '\r');
    t.chars().take(255).collect()
}

/// Legacy VTK, version 3.0, ASCII polydata.
fn legacy(mesh: &Mesh) -> String {
    let mut out = String::new();
    let n = mesh.points.len();
    let _ = writeln!(
        out,
        "# vtk DataFile Version 3.0\n{}\nASCII\nDATASET POLYDATA",
        title(mesh)
    );
    let _ = writeln!(out, "POINTS {n} double");
    point_lines(mesh, &mut out);
    if !mesh.verts.is_empty() {
        let _ = writeln!(
            out,
            "VERTICES {} {}",
            mesh.verts.len(),
            2 * mesh.verts.len()
        );
        for v in &mesh.verts {
            let _ = writeln!(out, "1 {v}");
        }
    }
    if !mesh.lines.is_empty() {
        let size: usize = mesh.lines.iter().map(|l| l.len() + 1).sum();
        let _ = writeln!(out, "LINES {} {size}", mesh.lines.len());
        for line in &mesh.lines {
            let ids: Vec<String> = line.iter().map(usize::to_string).collect();
            let _ = writeln!(out, "{} {}", line.len(), ids.join(" "));
        }
    }
    if !mesh.quads.is_empty() {
        let _ = writeln!(
            out,
            "POLYGONS {} {}",
            mesh.quads.len(),
            5 * mesh.quads.len()
        );
        for [a, b, c, d] in &mesh.quads {
            let _ = writeln!(out, "4 {a} {b} {c} {d}");
        }
    }
    let _ = writeln!(out, "POINT_DATA {n}");
    for (name, values) in [("shape", &mesh.shape), ("index", &mesh.index)] {
        let _ = writeln!(out, "SCALARS {name} int 1\nLOOKUP_TABLE default");
        for v in values {
            let _ = writeln!(out, "{v}");
        }
    }
    out
}

/// `text` with the characters XML gives a meaning escaped, and `--` broken up (it may not
/// appear in a comment).
fn xml_comment(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace("--", "- -")
        .replace(['\n', '\r'], " ")
}

/// Space-separated numbers.
fn joined<T: ToString>(values: impl IntoIterator<Item = T>) -> String {
    values
        .into_iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

/// The connectivity and offsets arrays of a cell block; nothing for no cells (the piece's
/// count says 0, and some readers refuse an empty data array).
fn cells(out: &mut String, tag: &str, cells: &[Vec<usize>]) {
    if cells.is_empty() {
        return;
    }
    let mut offsets = Vec::with_capacity(cells.len());
    let mut end = 0;
    for c in cells {
        end += c.len();
        offsets.push(end);
    }
    let _ = writeln!(out, "      <{tag}>");
    let _ = writeln!(
        out,
        "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">{}</DataArray>",
        joined(cells.iter().flatten())
    );
    let _ = writeln!(
        out,
        "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">{}</DataArray>",
        joined(offsets)
    );
    let _ = writeln!(out, "      </{tag}>");
}

/// VTK XML polydata, ASCII.
fn xml(mesh: &Mesh) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    let _ = writeln!(out, "<!-- {} -->", xml_comment(&title(mesh)));
    for (i, name) in mesh.names.iter().enumerate() {
        if let Some(name) = name {
            let _ = writeln!(out, "<!-- shape {i}: {} -->", xml_comment(name));
        }
    }
    let _ = writeln!(
        out,
        "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    );
    let _ = writeln!(out, "  <PolyData>");
    let _ = writeln!(
        out,
        "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\">",
        mesh.points.len(),
        mesh.verts.len(),
        mesh.lines.len(),
        mesh.quads.len()
    );
    let _ = writeln!(out, "      <PointData Scalars=\"index\">");
    for (name, values) in [("shape", &mesh.shape), ("index", &mesh.index)] {
        let _ = writeln!(
            out,
            "        <DataArray type=\"Int32\" Name=\"{name}\" format=\"ascii\">{}</DataArray>",
            joined(values.iter())
        );
    }
    let _ = writeln!(out, "      </PointData>");
    let _ = writeln!(out, "      <Points>");
    let coordinates = mesh.points.iter().flatten().map(|&x| num(x));
    let _ = writeln!(
        out,
        "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">{}</DataArray>",
        joined(coordinates)
    );
    let _ = writeln!(out, "      </Points>");
    let verts: Vec<Vec<usize>> = mesh.verts.iter().map(|&v| vec![v]).collect();
    let quads: Vec<Vec<usize>> = mesh.quads.iter().map(|q| q.to_vec()).collect();
    cells(&mut out, "Verts", &verts);
    cells(&mut out, "Lines", &mesh.lines);
    cells(&mut out, "Polys", &quads);
    let _ = writeln!(out, "    </Piece>\n  </PolyData>\n</VTKFile>");
    out
}

/// PLY, ASCII.
fn ply(mesh: &Mesh) -> String {
    let mut out = String::new();
    let comment = |t: &str| t.replace(['\n', '\r'], " ");
    let _ = writeln!(
        out,
        "ply\nformat ascii 1.0\ncomment {}",
        comment(&title(mesh))
    );
    for (i, name) in mesh.names.iter().enumerate() {
        if let Some(name) = name {
            let _ = writeln!(out, "comment shape {i}: {}", comment(name));
        }
    }
    let edges: Vec<[usize; 2]> = mesh
        .lines
        .iter()
        .flat_map(|l| l.windows(2).map(|w| [w[0], w[1]]))
        .collect();
    let _ = writeln!(out, "element vertex {}", mesh.points.len());
    for p in ["x", "y", "z"] {
        let _ = writeln!(out, "property double {p}");
    }
    let _ = writeln!(out, "property int shape\nproperty int index");
    if !edges.is_empty() {
        let _ = writeln!(
            out,
            "element edge {}\nproperty int vertex1\nproperty int vertex2",
            edges.len()
        );
    }
    if !mesh.quads.is_empty() {
        let _ = writeln!(
            out,
            "element face {}\nproperty list uchar int vertex_indices",
            mesh.quads.len()
        );
    }
    let _ = writeln!(out, "end_header");
    for (k, p) in mesh.points.iter().enumerate() {
        let _ = writeln!(
            out,
            "{} {} {} {} {}",
            num(p[0]),
            num(p[1]),
            num(p[2]),
            mesh.shape[k],
            mesh.index[k]
        );
    }
    for [a, b] in &edges {
        let _ = writeln!(out, "{a} {b}");
    }
    for [a, b, c, d] in &mesh.quads {
        let _ = writeln!(out, "4 {a} {b} {c} {d}");
    }
    out
}
