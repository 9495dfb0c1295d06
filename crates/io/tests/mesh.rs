//! The 3-D formats (`.vtk`, `.vtp`, `.ply`) read back with independent readers (`vtkio`,
//! `ply-rs`) and compared with the JSON sample of the same shapes: curves as polylines,
//! surfaces as meshes, point lists and grids with their `index` and `shape` attributes.

use std::path::Path;

use ply_rs::ply::Property;
use splinessm_io::{
    parse_population, write_mesh, write_population, Format, MeshOptions, PointShape, Population,
};
use vtkio::model::{Attribute, DataSet, IOBuffer, Piece, VertexNumbers};

/// What a 3-D file holds: the points, their `shape` and `index` attributes, and the cells
/// (vertices, polylines, polygons) as lists of point indices.
#[derive(Debug, Default, PartialEq)]
struct Read {
    points: Vec<[f64; 3]>,
    shape: Vec<i64>,
    index: Vec<i64>,
    verts: Vec<Vec<u64>>,
    lines: Vec<Vec<u64>>,
    polys: Vec<Vec<u64>>,
}

/// Cells as lists of point indices, from either cell encoding.
fn cells(v: Option<VertexNumbers>) -> Vec<Vec<u64>> {
    match v {
        None => Vec::new(),
        Some(VertexNumbers::Legacy { vertices, .. }) => {
            let mut out = Vec::new();
            let mut k = 0;
            while k < vertices.len() {
                let n = vertices[k] as usize;
                out.push(
                    vertices[k + 1..k + 1 + n]
                        .iter()
                        .map(|&i| i as u64)
                        .collect(),
                );
                k += n + 1;
            }
            out
        }
        Some(VertexNumbers::XML {
            connectivity,
            offsets,
        }) => {
            let mut start = 0;
            offsets
                .iter()
                .map(|&end| {
                    let cell = connectivity[start as usize..end as usize].to_vec();
                    start = end;
                    cell
                })
                .collect()
        }
    }
}

fn ints(buffer: IOBuffer) -> Vec<i64> {
    buffer.cast_into::<i64>().expect("integers")
}

/// Reads a `.vtk` or `.vtp` file with vtkio.
fn read_vtk(path: &Path) -> Read {
    let vtk = vtkio::Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("not polydata")
    };
    assert_eq!(pieces.len(), 1);
    let Piece::Inline(piece) = pieces.into_iter().next().unwrap() else {
        panic!("not inline")
    };
    let coords: Vec<f64> = piece.points.cast_into().expect("coordinates");
    let mut out = Read {
        points: coords.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
        verts: cells(piece.verts),
        lines: cells(piece.lines),
        polys: cells(piece.polys),
        ..Read::default()
    };
    for attribute in piece.data.point {
        let Attribute::DataArray(array) = attribute else {
            panic!("a field")
        };
        match array.name.as_str() {
            "shape" => out.shape = ints(array.data),
            "index" => out.index = ints(array.data),
            other => panic!("attribute {other}"),
        }
    }
    out
}

/// Reads a `.ply` file with ply-rs: vertices, edges (as two-point polylines) and faces; and
/// its comments.
fn read_ply(path: &Path) -> (Read, Vec<String>) {
    let mut file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let parser = ply_rs::parser::Parser::<ply_rs::ply::DefaultElement>::new();
    let ply = parser.read_ply(&mut file).unwrap();
    let number = |p: &Property| match p {
        Property::Double(x) => *x,
        other => panic!("{other:?}"),
    };
    let int = |p: &Property| match p {
        Property::Int(x) => i64::from(*x),
        other => panic!("{other:?}"),
    };
    let mut out = Read::default();
    for v in &ply.payload["vertex"] {
        out.points
            .push([number(&v["x"]), number(&v["y"]), number(&v["z"])]);
        out.shape.push(int(&v["shape"]));
        out.index.push(int(&v["index"]));
    }
    if let Some(edges) = ply.payload.get("edge") {
        for e in edges {
            out.lines
                .push(vec![int(&e["vertex1"]) as u64, int(&e["vertex2"]) as u64]);
        }
    }
    if let Some(faces) = ply.payload.get("face") {
        for f in faces {
            let Property::ListInt(ids) = &f["vertex_indices"] else {
                panic!("face")
            };
            out.polys.push(ids.iter().map(|&i| i as u64).collect());
        }
    }
    (out, ply.header.comments.clone())
}

/// Checks that `read` holds the points of `expected` in order (padded to 3-D), with the
/// `shape` and `index` attributes.
fn same_points(read: &Read, expected: &[PointShape], what: &str) {
    let mut k = 0;
    for (s, shape) in expected.iter().enumerate() {
        for (j, p) in shape.points.iter().enumerate() {
            let mut q = [0.0; 3];
            q[..p.len()].copy_from_slice(p);
            assert_eq!(read.points[k], q, "{what}: shape {s} point {j}");
            assert_eq!(read.shape[k], s as i64, "{what}");
            assert_eq!(read.index[k], j as i64, "{what}");
            k += 1;
        }
    }
    assert_eq!(read.points.len(), k, "{what}");
}

/// Polylines through each shape's points in order (one per shape), in any reader's cells:
/// whole polylines (VTK), or their edges (PLY).
fn polylines(read: &Read, lengths: &[usize], edges: bool, what: &str) {
    let mut expected = Vec::new();
    let mut base = 0u64;
    for &n in lengths {
        let ids: Vec<u64> = (base..base + n as u64).collect();
        if edges {
            expected.extend(ids.windows(2).map(<[u64]>::to_vec));
        } else {
            expected.push(ids);
        }
        base += n as u64;
    }
    assert_eq!(read.lines, expected, "{what}");
}

/// Writes `pop` in `format` into `dir` and reads it back.
fn written(
    dir: &Path,
    pop: &Population,
    format: Format,
    options: &MeshOptions,
) -> (Read, Vec<String>) {
    let path = dir.join(format!("out.{}", format.extension()));
    let mut bytes = Vec::new();
    write_mesh(&mut bytes, pop, format, options).unwrap();
    std::fs::write(&path, bytes).unwrap();
    match format {
        Format::Ply => read_ply(&path),
        _ => (read_vtk(&path), Vec::new()),
    }
}

/// The JSON sample of a population: `n` points per curve at `j / (n - 1)`, an `n x n`
/// grid per surface, written as a population file and read back.
fn json_sample(pop: &Population, n: usize) -> Vec<PointShape> {
    let u: Vec<f64> = (0..n).map(|j| j as f64 / (n - 1) as f64).collect();
    let shapes: Vec<PointShape> = match pop {
        Population::Curves(c) => c
            .iter()
            .map(|c| PointShape {
                name: c.name.clone(),
                points: u.iter().map(|&t| c.point(t)).collect(),
                grid: None,
            })
            .collect(),
        Population::Closed(c) => c
            .iter()
            .map(|c| PointShape {
                name: c.name.clone(),
                points: u.iter().map(|&t| c.point(t)).collect(),
                grid: None,
            })
            .collect(),
        Population::Surfaces(s) => s
            .iter()
            .map(|s| PointShape {
                name: s.name.clone(),
                points: u
                    .iter()
                    .flat_map(|&a| u.iter().map(move |&b| (a, b)))
                    .map(|(a, b)| s.point(a, b))
                    .collect(),
                grid: Some((n, n)),
            })
            .collect(),
        Population::Points(p) => p.clone(),
    };
    let text = write_population(&Population::Points(shapes)).unwrap();
    match parse_population(&text).unwrap() {
        Population::Points(p) => p,
        _ => unreachable!(),
    }
}

const CURVES: &str = r#"{"shapes": [
  {"type": "curve", "name": "a", "degree": 2, "knots": [0, 0, 0, 0.5, 1, 1, 1],
   "control_points": [[0, 0], [1, 2], [2, 2], [3, 0]]},
  {"type": "curve", "name": "b", "degree": 2, "knots": [0, 0, 0, 0.5, 1, 1, 1],
   "control_points": [[0, 0], [1, 2.5], [2, 2], [3, 0.25]],
   "reparam": {"degree": 2, "knots": [0, 0, 0, 1, 1, 1], "coefficients": [0, 0.3, 1]}}
]}"#;

const SURFACES: &str = r#"{"shapes": [
  {"type": "surface", "name": "s", "degree": [1, 2], "knots": [[0, 0, 1, 1], [0, 0, 0, 1, 1, 1]],
   "control_points": [[[0, 0, 0], [0, 1, 1], [0, 2, 0]], [[1, 0, 0], [1, 1, 2], [1, 2, 0.5]]]},
  {"type": "surface", "name": "t", "degree": [1, 2], "knots": [[0, 0, 1, 1], [0, 0, 0, 1, 1, 1]],
   "control_points": [[[0, 0, 0], [0, 1, 1.5], [0, 2, 0]], [[1, 0, 0], [1, 1, 2], [1, 2, 0.7]]]}
]}"#;

#[test]
fn curves_are_polylines_of_their_json_sample_in_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let pop = parse_population(CURVES).unwrap();
    let options = MeshOptions::default();
    let n = options.curve_samples;
    let json = json_sample(&pop, n);
    for format in Format::MESH.iter().copied() {
        let (read, comments) = written(dir.path(), &pop, format, &options);
        let what = format.to_string();
        same_points(&read, &json, &what);
        assert!(read.verts.is_empty(), "{what}: curves have no vertex cells");
        assert!(read.polys.is_empty(), "{what}");
        polylines(&read, &[n, n], format == Format::Ply, &what);
        if format == Format::Ply {
            assert!(comments.iter().any(|c| c == "shape 1: b"), "{comments:?}");
        }
    }
}

#[test]
fn surfaces_are_quadrilateral_meshes_of_their_json_sample() {
    let dir = tempfile::tempdir().unwrap();
    let pop = parse_population(SURFACES).unwrap();
    let options = MeshOptions {
        curve_samples: 2,
        surface_samples: 9,
    };
    let json = json_sample(&pop, 9);
    for format in Format::MESH.iter().copied() {
        let (read, _) = written(dir.path(), &pop, format, &options);
        let what = format.to_string();
        same_points(&read, &json, &what);
        assert!(read.lines.is_empty() && read.verts.is_empty(), "{what}");
        assert_eq!(read.polys.len(), 2 * 8 * 8, "{what}");
        // The first quadrilateral of the second surface: (0,0), (1,0), (1,1), (0,1).
        let base = 81;
        assert_eq!(
            read.polys[64],
            vec![base, base + 9, base + 10, base + 1],
            "{what}"
        );
        // Every quadrilateral lies in one shape.
        for q in &read.polys {
            let s: Vec<i64> = q.iter().map(|&i| read.shape[i as usize]).collect();
            assert!(s.iter().all(|&x| x == s[0]), "{what}");
        }
    }
}

#[test]
fn landmarks_carry_their_index_and_shape_as_vertices_on_a_polyline() {
    let dir = tempfile::tempdir().unwrap();
    let pop = parse_population(
        r#"{"shapes": [
          {"type": "points", "name": "hand-01", "points": [[0, 0], [1, 0], [1, 1]]},
          {"type": "points", "name": "hand-02", "points": [[0, 0.5], [1.5, 0], [1, 1e-7]]}
        ]}"#,
    )
    .unwrap();
    let Population::Points(json) = pop.clone() else {
        unreachable!()
    };
    for format in Format::MESH.iter().copied() {
        let (read, _) = written(dir.path(), &pop, format, &MeshOptions::default());
        let what = format.to_string();
        same_points(&read, &json, &what);
        if format != Format::Ply {
            assert_eq!(
                read.verts,
                (0..6).map(|k| vec![k]).collect::<Vec<_>>(),
                "{what}"
            );
        }
        polylines(&read, &[3, 3], format == Format::Ply, &what);
    }
    // A grid of points is a mesh.
    let grid = parse_population(
        r#"{"shapes": [{"type": "points", "points": [[0,0,0],[0,1,0],[1,0,0],[1,1,1]], "grid": [2, 2]}]}"#,
    )
    .unwrap();
    let (read, _) = written(dir.path(), &grid, Format::Vtp, &MeshOptions::default());
    assert_eq!(read.polys, vec![vec![0, 2, 3, 1]]);
    assert_eq!(read.index, vec![0, 1, 2, 3]);
}

#[test]
fn too_many_dimensions_and_too_few_samples_are_refused() {
    let pop =
        parse_population(r#"{"shapes": [{"type": "points", "points": [[0, 0, 0, 0]]}]}"#).unwrap();
    let err = write_mesh(Vec::new(), &pop, Format::Vtk, &MeshOptions::default()).unwrap_err();
    assert!(
        err.to_string().starts_with("the shapes have 4 dimensions"),
        "{err}"
    );
    let curves = parse_population(CURVES).unwrap();
    let few = MeshOptions {
        curve_samples: 1,
        surface_samples: 2,
    };
    let err = write_mesh(Vec::new(), &curves, Format::Ply, &few).unwrap_err();
    assert_eq!(
        err.to_string(),
        "samples per curve must be at least 2, got 1"
    );
    let err = write_mesh(Vec::new(), &curves, Format::Json, &MeshOptions::default()).unwrap_err();
    assert!(err.to_string().contains("not a 3-D format"), "{err}");
}
