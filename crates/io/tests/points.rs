//! `read_points` and `read_input`: the format by extension, the same population from every
//! format, and refusals of what is not point data.

use std::path::Path;

use splinessm_io::{
    read_input, read_points, save_population, write_population, Format, PointShape, PointsError,
    Population, PopulationError,
};

fn npy_f64(shape: &[usize], values: &[f64]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    let header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}), }}",
        dims.join(", ")
    );
    let pad = 64 - (10 + header.len() + 1) % 64;
    let text = format!("{header}{}\n", " ".repeat(pad % 64));
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((text.len() as u16).to_le_bytes());
    bytes.extend(text.as_bytes());
    bytes.extend(values.iter().flat_map(|v| v.to_le_bytes()));
    bytes
}

fn points(p: Population) -> Vec<Vec<Vec<f64>>> {
    match p {
        Population::Points(s) => s.into_iter().map(|s| s.points).collect(),
        other => panic!("not points: {other:?}"),
    }
}

#[test]
fn the_format_follows_the_extension() {
    let input = |p: &str| Format::for_input(Path::new(p));
    assert_eq!(input("a.npy"), Ok(Format::Npy));
    assert_eq!(input("a.NPY"), Ok(Format::Npy));
    assert_eq!(input("dir.csv/a.Csv"), Ok(Format::Csv));
    assert_eq!(input("a.json"), Ok(Format::Json));
    assert_eq!(input("shapes.txt"), Ok(Format::Txt));
    // No guessing: an unknown extension, or none, is refused with the list.
    for bad in ["a", "a.points", "a.vtk", "dir.json/a"] {
        let err = input(bad).unwrap_err();
        assert!(
            err.to_string().ends_with(
                "the format is chosen by the extension, one of .json, .npy, .csv, .txt or .npz"
            ),
            "{bad}: {err}"
        );
    }
    assert_eq!(
        input("a.points").unwrap_err().to_string(),
        "a.points: unknown extension .points: the format is chosen by the extension, one of \
         .json, .npy, .csv, .txt or .npz"
    );
    assert_eq!(
        input("a.ply").unwrap_err().to_string(),
        "a.ply: .ply files cannot be read here: the format is chosen by the extension, one of \
         .json, .npy, .csv, .txt or .npz"
    );
    let output = |p: &str| Format::for_output(Path::new(p));
    for (name, format) in [
        ("a.json", Format::Json),
        ("a.npy", Format::Npy),
        ("a.csv", Format::Csv),
        ("a.VTK", Format::Vtk),
        ("a.vtp", Format::Vtp),
        ("a.ply", Format::Ply),
    ] {
        assert_eq!(output(name), Ok(format), "{name}");
    }
    assert_eq!(
        output("a.txt").unwrap_err().to_string(),
        "a.txt: .txt files cannot be written here: the format is chosen by the extension, one \
         of .json, .npy, .csv, .vtk, .vtp, .ply or .npz"
    );
}

#[test]
fn an_unknown_extension_is_refused_not_read_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pop.dat");
    std::fs::write(
        &path,
        r#"{"shapes": [{"type": "points", "points": [[0, 0]]}]}"#,
    )
    .unwrap();
    let err = read_input(&path).unwrap_err();
    assert!(matches!(err, PointsError::Format(_)), "{err}");
    assert!(err.is_read(), "the message names the file: {err}");
    assert!(
        err.to_string().contains("pop.dat: unknown extension .dat"),
        "{err}"
    );
    // Writing refuses the same way, before it writes anything.
    let points = Population::Points(vec![PointShape {
        name: None,
        points: vec![vec![0.0, 0.0]],
        grid: None,
    }]);
    let out = dir.path().join("out.xyz");
    let err = save_population(&points, &out).unwrap_err();
    assert!(matches!(err, PopulationError::UnknownFormat(_)), "{err}");
    assert!(!out.exists());
}

#[test]
fn one_population_from_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let data = [
        [[0.0, 0.5], [1.0, 1.5], [2.0, 2.5]],
        [[3.0, 3.5], [4.0, 4.5], [5.0, 5.5]],
    ];
    let flat: Vec<f64> = data.iter().flatten().flatten().copied().collect();
    std::fs::write(d.join("pop.npy"), npy_f64(&[2, 3, 2], &flat)).unwrap();
    let mut csv = String::from("shape,x,y\n");
    for (s, shape) in data.iter().enumerate() {
        for p in shape {
            csv.push_str(&format!("{s},{},{}\n", p[0], p[1]));
        }
    }
    std::fs::write(d.join("pop.csv"), csv).unwrap();
    let json = Population::Points(
        data.iter()
            .enumerate()
            .map(|(s, shape)| PointShape {
                name: Some(s.to_string()),
                points: shape.iter().map(|p| p.to_vec()).collect(),
                grid: None,
            })
            .collect(),
    );
    std::fs::write(d.join("pop.json"), write_population(&json).unwrap()).unwrap();
    let expected: Vec<Vec<Vec<f64>>> = data
        .iter()
        .map(|s| s.iter().map(|p| p.to_vec()).collect())
        .collect();
    for name in ["pop.npy", "pop.csv", "pop.json"] {
        assert_eq!(
            points(read_points(d.join(name)).unwrap()),
            expected,
            "{name}"
        );
        assert_eq!(
            points(read_input(d.join(name)).unwrap()),
            expected,
            "{name}"
        );
    }
    // The CSV and JSON files carry the names; the array has none.
    assert_eq!(read_points(d.join("pop.csv")).unwrap(), json);
    let Population::Points(npy) = read_points(d.join("pop.npy")).unwrap() else {
        unreachable!()
    };
    assert!(npy.iter().all(|s| s.name.is_none()));
}

#[test]
fn curves_are_input_but_not_points() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("curves.json");
    let text = r#"{"shapes": [{"type": "curve", "degree": 1, "knots": [0, 0, 1, 1],
        "control_points": [[0, 0], [1, 1]]}]}"#;
    std::fs::write(&path, text).unwrap();
    assert!(matches!(read_input(&path).unwrap(), Population::Curves(_)));
    let err = read_points(&path).unwrap_err();
    assert!(matches!(err, PointsError::NotPoints { .. }), "{err}");
    assert_eq!(
        err.to_string(),
        "the population holds curves, not point sets: this needs \"type\": \"points\""
    );
}

#[test]
fn errors_keep_their_format_and_read_errors_are_told_apart() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("bad.csv"), "a,0,0\na,1,x\n").unwrap();
    let err = read_points(d.join("bad.csv")).unwrap_err();
    assert!(
        matches!(err, PointsError::Csv(_)) && !err.is_read(),
        "{err}"
    );
    assert_eq!(err.to_string(), "row 2: column \"y\": not a number: \"x\"");
    std::fs::write(d.join("bad.npy"), b"not numpy").unwrap();
    let err = read_points(d.join("bad.npy")).unwrap_err();
    assert!(
        matches!(err, PointsError::Npy(_)) && !err.is_read(),
        "{err}"
    );
    std::fs::write(d.join("bad.json"), "{\"shapes\": []}").unwrap();
    let err = read_points(d.join("bad.json")).unwrap_err();
    assert!(
        matches!(err, PointsError::Population(_)) && !err.is_read(),
        "{err}"
    );
    for missing in ["none.npy", "none.csv", "none.json"] {
        let err = read_points(d.join(missing)).unwrap_err();
        assert!(err.is_read(), "{err}");
        assert!(err.to_string().contains(missing), "{err}");
    }
}
