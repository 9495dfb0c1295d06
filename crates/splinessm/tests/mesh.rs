//! The 3-D outputs (`.vtk`, `.vtp`, `.ply`) read back with independent readers (`vtkio`,
//! `ply-rs`) and compared with the JSON sample of the same shapes: `sample -o`, `example
//! -o`, `model --variations` and `optimize --mesh`.

mod common;

use std::path::Path;

use common::{curve, refused, splinessm, surface, write_population};
use ply_rs::ply::Property;
use splinessm_io::{read_population, PointShape, Population};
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
                out.push(vertices[k + 1..k + 1 + n].iter().map(|&i| i as u64).collect());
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
        out.points.push([number(&v["x"]), number(&v["y"]), number(&v["z"])]);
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

/// The point sets of a points population file.
fn sets(path: &Path) -> Vec<PointShape> {
    match read_population(path).unwrap() {
        Population::Points(p) => p,
        other => panic!("not points: {other:?}"),
    }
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

#[test]
fn sampled_curves_read_back_as_the_json_sample_in_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_population(d, "pop.json", &[curve("a"), curve("b")]);
    let run = |out: &str| {
        splinessm(d)
            .args(["sample", "pop.json", "--count", "7", "-o", out])
            .assert()
            .success();
    };
    run("s.json");
    let json = sets(&d.join("s.json"));
    for name in ["s.vtk", "s.vtp"] {
        run(name);
        let read = read_vtk(&d.join(name));
        same_points(&read, &json, name);
        // Every landmark is a vertex; each shape's points are joined by one polyline.
        assert_eq!(read.verts, (0..14).map(|k| vec![k]).collect::<Vec<_>>(), "{name}");
        polylines(&read, &[7, 7], false, name);
        assert!(read.polys.is_empty());
    }
    run("s.ply");
    let (read, comments) = read_ply(&d.join("s.ply"));
    same_points(&read, &json, "s.ply");
    polylines(&read, &[7, 7], true, "s.ply");
    assert!(comments.iter().any(|c| c == "shape 1: b"), "{comments:?}");
}

#[test]
fn curves_are_polylines_and_surfaces_meshes_of_their_samples() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A curve population written as 3-D geometry (by align's -o here) is sampled at 101
    // points, as sample does.
    write_population(d, "curves.json", &[curve("a"), curve("b"), curve("c")]);
    for name in ["c.vtk", "c.vtp", "c.ply", "aligned.json"] {
        splinessm(d)
            .args(["align", "curves.json", "-o", name])
            .assert()
            .success();
    }
    splinessm(d)
        .args(["sample", "aligned.json", "--count", "101", "-o", "as.json"])
        .assert()
        .success();
    let aligned = sets(&d.join("as.json"));
    assert_eq!(aligned.len(), 3);
    for name in ["c.vtk", "c.vtp"] {
        let read = read_vtk(&d.join(name));
        same_points(&read, &aligned, name);
        assert!(read.verts.is_empty(), "curves have no vertex cells");
        polylines(&read, &[101; 3], false, name);
    }
    let (read, _) = read_ply(&d.join("c.ply"));
    same_points(&read, &aligned, "c.ply");
    polylines(&read, &[101; 3], true, "c.ply");

    // Surfaces: 33 x 33 grids, as sample's, with (32 x 32) quadrilaterals each.
    write_population(d, "surfaces.json", &[surface("s"), surface("t")]);
    splinessm(d)
        .args(["sample", "surfaces.json", "--count", "33", "-o", "g.json"])
        .assert()
        .success();
    let grid = sets(&d.join("g.json"));
    for name in ["m.vtk", "m.vtp", "m.ply"] {
        // The surfaces themselves, through the facade's writer (as every -o uses it).
        let pop = splinessm::read(d.join("surfaces.json")).unwrap();
        splinessm::write(&pop, d.join(name)).unwrap();
        let read = if name.ends_with("ply") {
            read_ply(&d.join(name)).0
        } else {
            read_vtk(&d.join(name))
        };
        same_points(&read, &grid, name);
        assert_eq!(read.polys.len(), 2 * 32 * 32, "{name}");
        // The first quadrilateral of the second surface: (0,0), (1,0), (1,1), (0,1).
        let base = 33 * 33;
        assert_eq!(
            read.polys[32 * 32],
            vec![base, base + 33, base + 34, base + 1],
            "{name}"
        );
        assert!(read.lines.is_empty(), "{name}");
    }
}

#[test]
fn model_variations_in_3d_are_the_json_variations_sampled() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    splinessm(d)
        .args(["example", "line-bump", "-o", "lb.json"])
        .assert()
        .success();
    let model = |var: &str, model: &str| {
        splinessm(d)
            .args(["model", "lb.json", "--variations", var, "-o", model])
            .assert()
            .success();
    };
    model("var.json", "m1.json");
    splinessm(d)
        .args(["sample", "var.json", "--count", "101", "-o", "var-s.json"])
        .assert()
        .success();
    let json = sets(&d.join("var-s.json"));
    // mean, then mean - k sd and mean + k sd of each of the first modes.
    assert_eq!(json.len() % 2, 1);
    for (name, model_file) in [("var.vtk", "m2.json"), ("var.vtp", "m3.json"), ("var.ply", "m4.json")] {
        model(name, model_file);
        let read = if name.ends_with("ply") {
            read_ply(&d.join(name)).0
        } else {
            read_vtk(&d.join(name))
        };
        same_points(&read, &json, name);
        polylines(&read, &vec![101; json.len()], name.ends_with("ply"), name);
    }
    // A model of curves has no point-data variations.
    refused(
        d,
        &["model", "lb.json", "--variations", "var.npy", "-o", "m5.json"],
        "written as .json, .vtk, .vtp or .ply",
    );
}

#[test]
fn optimize_writes_its_landmarks_and_shapes_in_3d() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    splinessm(d)
        .args(["example", "line-bump", "-o", "lb.json"])
        .assert()
        .success();
    splinessm(d)
        .args([
            "optimize",
            "lb.json",
            "--landmarks",
            "16",
            "--reparam-coefficients",
            "6",
            "--max-iterations",
            "3",
            "--mesh",
            "vtp",
            "--quiet",
            "-o",
            "opt",
        ])
        .assert()
        .success();
    let landmarks = sets(&d.join("opt/landmarks.json"));
    let read = read_vtk(&d.join("opt/landmarks.vtp"));
    same_points(&read, &landmarks, "landmarks.vtp");
    polylines(&read, &[16; 4], false, "landmarks.vtp");
    splinessm(d)
        .args(["sample", "opt/optimized.json", "--count", "101", "-o", "os.json"])
        .assert()
        .success();
    let shapes = read_vtk(&d.join("opt/optimized.vtp"));
    same_points(&shapes, &sets(&d.join("os.json")), "optimized.vtp");
}

#[test]
fn points_of_more_than_three_dimensions_are_refused_in_3d() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    common::write_text(d, "p.csv", "shape,x,y,z,c4\na,0,0,0,0\na,1,1,1,1\n");
    refused(
        d,
        &["align", "p.csv", "-o", "p.vtk"],
        "the shapes have 4 dimensions: .vtk, .vtp and .ply hold points of 1 to 3 dimensions",
    );
    assert!(!d.join("p.vtk").exists());
}
