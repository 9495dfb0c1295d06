//! `.npy` point data: every element type, byte order and memory order numpy writes, curves
//! and grids, and every refusal with the shape, point and coordinate it names.

use splinessm_io::{parse_npy_points, read_npy_points, NpyError, PointShape, Population};

/// A version 1.0 `.npy` file: magic, header length, the header dict padded to 64 bytes.
fn npy(descr: &str, fortran: bool, shape: &[usize], data: &[u8]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    let shape_text = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let order = if fortran { "True" } else { "False" };
    let header =
        format!("{{'descr': '{descr}', 'fortran_order': {order}, 'shape': {shape_text}, }}");
    let pad = 64 - (10 + header.len() + 1) % 64;
    let text = format!("{header}{}\n", " ".repeat(pad % 64));
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((text.len() as u16).to_le_bytes());
    bytes.extend(text.as_bytes());
    bytes.extend(data);
    bytes
}

fn f64_le(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn shapes(p: Population) -> Vec<PointShape> {
    match p {
        Population::Points(s) => s,
        other => panic!("not points: {other:?}"),
    }
}

/// Element `(s, i, c)` of a `(2, 3, 2)` array: `100 s + 10 i + c`.
fn value(s: usize, i: usize, c: usize) -> f64 {
    (100 * s + 10 * i + c) as f64
}

fn c_order() -> Vec<f64> {
    let mut v = Vec::new();
    for s in 0..2 {
        for i in 0..3 {
            for c in 0..2 {
                v.push(value(s, i, c));
            }
        }
    }
    v
}

fn check_curves(shapes: &[PointShape]) {
    assert_eq!(shapes.len(), 2);
    for (s, shape) in shapes.iter().enumerate() {
        assert_eq!(shape.name, None);
        assert_eq!(shape.grid, None);
        let expected: Vec<Vec<f64>> = (0..3)
            .map(|i| vec![value(s, i, 0), value(s, i, 1)])
            .collect();
        assert_eq!(shape.points, expected);
    }
}

#[test]
fn float64_c_order_curves() {
    let bytes = npy("<f8", false, &[2, 3, 2], &f64_le(&c_order()));
    check_curves(&shapes(parse_npy_points(&bytes).unwrap()));
}

#[test]
fn float32_and_big_endian() {
    let f32_le: Vec<u8> = c_order()
        .iter()
        .flat_map(|&v| (v as f32).to_le_bytes())
        .collect();
    check_curves(&shapes(
        parse_npy_points(&npy("<f4", false, &[2, 3, 2], &f32_le)).unwrap(),
    ));
    let f64_be: Vec<u8> = c_order().iter().flat_map(|v| v.to_be_bytes()).collect();
    check_curves(&shapes(
        parse_npy_points(&npy(">f8", false, &[2, 3, 2], &f64_be)).unwrap(),
    ));
    let f32_be: Vec<u8> = c_order()
        .iter()
        .flat_map(|&v| (v as f32).to_be_bytes())
        .collect();
    check_curves(&shapes(
        parse_npy_points(&npy(">f4", false, &[2, 3, 2], &f32_be)).unwrap(),
    ));
}

#[test]
fn fortran_order() {
    // Fortran order: the first index runs fastest.
    let mut v = Vec::new();
    for c in 0..2 {
        for i in 0..3 {
            for s in 0..2 {
                v.push(value(s, i, c));
            }
        }
    }
    let bytes = npy("<f8", true, &[2, 3, 2], &f64_le(&v));
    check_curves(&shapes(parse_npy_points(&bytes).unwrap()));
}

#[test]
fn grids_of_points() {
    // (2, 3, 4, 3): point (i, j) of shape s is (s, i, j).
    let mut v = Vec::new();
    for s in 0..2 {
        for i in 0..3 {
            for j in 0..4 {
                v.extend([s as f64, i as f64, j as f64]);
            }
        }
    }
    let bytes = npy("<f8", false, &[2, 3, 4, 3], &f64_le(&v));
    let shapes = shapes(parse_npy_points(&bytes).unwrap());
    assert_eq!(shapes.len(), 2);
    for (s, shape) in shapes.iter().enumerate() {
        assert_eq!(shape.grid, Some((3, 4)));
        assert_eq!(shape.points.len(), 12);
        // u-major: point i * nv + j.
        assert_eq!(shape.points[2 * 4 + 1], vec![s as f64, 2.0, 1.0]);
    }
    // The same grid in Fortran order.
    let mut f = Vec::new();
    for c in 0..3 {
        for j in 0..4 {
            for i in 0..3 {
                for s in 0..2 {
                    f.push([s, i, j][c] as f64);
                }
            }
        }
    }
    let fortran = npy("<f8", true, &[2, 3, 4, 3], &f64_le(&f));
    assert_eq!(
        parse_npy_points(&fortran).unwrap(),
        Population::Points(shapes)
    );
}

#[test]
fn read_from_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pop.npy");
    std::fs::write(&path, npy("<f8", false, &[2, 3, 2], &f64_le(&c_order()))).unwrap();
    check_curves(&shapes(read_npy_points(&path).unwrap()));
    let missing = dir.path().join("missing.npy");
    let err = read_npy_points(&missing).unwrap_err();
    assert!(matches!(err, NpyError::Read { .. }));
    assert!(err
        .to_string()
        .starts_with(&format!("cannot read {}", missing.display())));
}

#[test]
fn element_types_other_than_floats_are_refused() {
    let ints: Vec<u8> = (0..12i64).flat_map(|v| v.to_le_bytes()).collect();
    let err = parse_npy_points(&npy("<i8", false, &[2, 3, 2], &ints)).unwrap_err();
    assert!(
        matches!(&err, NpyError::DType { found } if found.contains("i8")),
        "{err}"
    );
    assert!(
        err.to_string().contains("must be float64 or float32"),
        "{err}"
    );
    let halves = vec![0u8; 24];
    let err = parse_npy_points(&npy("<f2", false, &[2, 3, 2], &halves)).unwrap_err();
    assert!(matches!(err, NpyError::DType { .. }), "{err}");
}

#[test]
fn shapes_of_another_rank_or_with_an_empty_axis_are_refused() {
    let err = parse_npy_points(&npy("<f8", false, &[6, 2], &f64_le(&[0.0; 12]))).unwrap_err();
    assert!(
        matches!(&err, NpyError::Shape { shape } if shape == &[6, 2]),
        "{err}"
    );
    assert!(
        err.to_string().contains("(shapes, points, dimension)"),
        "{err}"
    );
    let err = parse_npy_points(&npy("<f8", false, &[12], &f64_le(&[0.0; 12]))).unwrap_err();
    assert!(matches!(err, NpyError::Shape { .. }), "{err}");
    let err = parse_npy_points(&npy("<f8", false, &[2, 0, 2], &[])).unwrap_err();
    assert!(
        matches!(
            err,
            NpyError::EmptyAxis {
                axis: 1,
                what: "points",
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        "the array has shape [2, 0, 2]: axis 1 (points) is empty"
    );
    let err = parse_npy_points(&npy("<f8", false, &[2, 3, 4, 0], &[])).unwrap_err();
    assert!(
        matches!(
            err,
            NpyError::EmptyAxis {
                axis: 3,
                what: "dimension",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn truncated_data_and_bad_headers_are_refused() {
    let data = f64_le(&c_order());
    let err = parse_npy_points(&npy("<f8", false, &[2, 3, 2], &data[..90])).unwrap_err();
    assert!(
        matches!(
            err,
            NpyError::Truncated {
                expected: 96,
                found: 90,
                ..
            }
        ),
        "{err}"
    );
    // A header that claims far more data than there is does not allocate it.
    let err = parse_npy_points(&npy("<f8", false, &[1 << 20, 1 << 20, 3], &data)).unwrap_err();
    assert!(matches!(err, NpyError::Truncated { .. }), "{err}");
    let err = parse_npy_points(b"shape,x,y\na,0,0\n").unwrap_err();
    assert!(matches!(err, NpyError::Header(_)), "{err}");
    assert!(
        err.to_string().starts_with("not a valid .npy file"),
        "{err}"
    );
    let err = parse_npy_points(&[]).unwrap_err();
    assert!(matches!(err, NpyError::Header(_)), "{err}");
}

#[test]
fn non_finite_coordinates_name_the_shape_point_and_coordinate() {
    let mut v = c_order();
    v[6 + 2 + 1] = f64::NAN; // shape 1, point 1, coordinate 1
    let err = parse_npy_points(&npy("<f8", false, &[2, 3, 2], &f64_le(&v))).unwrap_err();
    assert_eq!(
        err.to_string(),
        "shape 1: point 1 coordinate 1 is not a finite number (NaN)"
    );
    let mut g = vec![0.0; 2 * 3 * 4 * 2];
    g[((3 + 2) * 4 + 3) * 2] = f64::INFINITY; // shape 1, (2, 3), coordinate 0
    let err = parse_npy_points(&npy("<f8", false, &[2, 3, 4, 2], &f64_le(&g))).unwrap_err();
    assert_eq!(
        err.to_string(),
        "shape 1: point (2, 3) coordinate 0 is not a finite number (inf)"
    );
    let mut v = c_order();
    v[6 + 2 + 1] = 1e200;
    let err = parse_npy_points(&npy("<f8", false, &[2, 3, 2], &f64_le(&v))).unwrap_err();
    assert_eq!(
        err.to_string(),
        "shape 1: point 1 coordinate 1 is 1e200: coordinates must be at most 1e100 in magnitude"
    );
}
