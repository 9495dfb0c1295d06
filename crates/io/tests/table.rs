//! Tables of points in every layout: one row per landmark, one row per shape, one column
//! per shape; commas and white space; the shipped raw data read both ways.

use std::path::PathBuf;

use splinessm_io::{
    parse_table, read_input, read_input_with, CsvError, Layout, Order, PointShape, PointsError,
    Population, ReadOptions, Separator,
};

fn data(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data")
        .join(path)
}

fn shapes(p: Population) -> Vec<PointShape> {
    match p {
        Population::Points(s) => s,
        other => panic!("not points: {other:?}"),
    }
}

fn wide(dim: usize, order: Order) -> Layout {
    Layout::Wide { dim, order }
}

fn columns(dim: usize, order: Order) -> Layout {
    Layout::Columns { dim, order }
}

/// The hands' raw file (one column per hand: 56 x rows, then 56 y rows) read with the
/// columns layout is the shipped population file, point for point.
#[test]
fn the_hands_raw_file_read_by_columns_is_the_population_file() {
    let raw = data("hands/shapes.txt");
    let err = read_input(&raw).unwrap_err();
    assert!(
        matches!(err, PointsError::Csv(CsvError::Wide { row: 1, found: 40 })),
        "{err}"
    );
    let options = ReadOptions {
        layout: columns(2, Order::Blocks),
        ..ReadOptions::default()
    };
    let from_raw = shapes(read_input_with(&raw, &options).unwrap());
    let json = shapes(read_input(data("hands/hands.points.json")).unwrap());
    assert_eq!(from_raw.len(), 40);
    assert_eq!(from_raw.len(), json.len());
    for (a, b) in from_raw.iter().zip(&json) {
        assert_eq!(a.points, b.points);
        assert_eq!(a.name, None, "the raw file has no names");
    }
    // Interleaved is another reading of the same numbers: not the hands.
    let options = ReadOptions {
        layout: columns(2, Order::Interleaved),
        ..ReadOptions::default()
    };
    let other = shapes(read_input_with(&raw, &options).unwrap());
    assert_eq!(
        other[0].points[0],
        vec![json[0].points[0][0], json[0].points[1][0]]
    );
}

/// The worms' raw file (one row per worm, 24 numbers) is refused as a wide table, and
/// read with the wide layout gives the real parts as x and the imaginary parts as y.
#[test]
fn the_worms_raw_file_is_refused_as_wide_and_read_with_the_wide_layout() {
    let raw = data("worms/6376_open_worms_6ctrlpts.csv");
    let err = read_input(&raw).unwrap_err().to_string();
    assert!(err.starts_with("row 1: 24 fields"), "{err}");
    assert!(err.contains("--layout wide --dim D"), "{err}");
    let options = ReadOptions {
        layout: wide(2, Order::Blocks),
        ..ReadOptions::default()
    };
    let worms = shapes(read_input_with(&raw, &options).unwrap());
    assert_eq!(worms.len(), 6376);
    assert!(worms
        .iter()
        .all(|w| w.points.len() == 12 && w.name.is_none()));
    let first_line = std::fs::read_to_string(&raw).unwrap();
    let numbers: Vec<f64> = first_line
        .lines()
        .next()
        .unwrap()
        .split(',')
        .map(|f| f.parse().unwrap())
        .collect();
    for j in 0..12 {
        assert_eq!(worms[0].points[j], vec![numbers[j], numbers[12 + j]]);
    }
}

#[test]
fn wide_rows_in_blocks_or_interleaved_with_or_without_names_and_header() {
    let blocks = "# one shape per row\nname,x1,x2,y1,y2\na,0,1,10,11\nb,2,3,12,13\n";
    let s =
        shapes(parse_table(blocks.as_bytes(), Separator::Comma, wide(2, Order::Blocks)).unwrap());
    assert_eq!(s[0].name.as_deref(), Some("a"));
    assert_eq!(s[0].points, vec![vec![0.0, 10.0], vec![1.0, 11.0]]);
    assert_eq!(s[1].points, vec![vec![2.0, 12.0], vec![3.0, 13.0]]);
    let interleaved = "a 0 10 1 11\nb 2 12 3 13\n";
    let t = shapes(
        parse_table(
            interleaved.as_bytes(),
            Separator::Whitespace,
            wide(2, Order::Interleaved),
        )
        .unwrap(),
    );
    assert_eq!(t, s);
    // Without names; rows of different lengths; 3-D.
    let u = shapes(
        parse_table(
            b"0,1,2\n0,1,2,3,4,5\n",
            Separator::Comma,
            wide(3, Order::Blocks),
        )
        .unwrap(),
    );
    assert_eq!(u[0].points, vec![vec![0.0, 1.0, 2.0]]);
    assert_eq!(u[1].points, vec![vec![0.0, 2.0, 4.0], vec![1.0, 3.0, 5.0]]);
    assert!(u.iter().all(|s| s.name.is_none()));
}

#[test]
fn wide_and_columns_refusals_name_the_row_and_the_column() {
    let err = parse_table(b"0,1,2\n", Separator::Comma, wide(2, Order::Blocks)).unwrap_err();
    assert_eq!(
        err.to_string(),
        "row 1: 3 numbers, which is not a whole number of points of dimension 2"
    );
    let err = parse_table(b"0,1\n2,x\n", Separator::Comma, wide(2, Order::Blocks)).unwrap_err();
    assert_eq!(err.to_string(), "row 2: column \"2\": not a number: \"x\"");
    let err = parse_table(b"0 1\n", Separator::Whitespace, wide(0, Order::Blocks)).unwrap_err();
    assert!(matches!(err, CsvError::NoDimension { .. }), "{err}");
    let err = parse_table(
        b"0 1\n2 3\n4 5\n",
        Separator::Whitespace,
        columns(2, Order::Blocks),
    )
    .unwrap_err();
    assert!(err.to_string().starts_with("3 rows of numbers"), "{err}");
    let err = parse_table(
        b"a b\n0 1\n2\n",
        Separator::Whitespace,
        columns(1, Order::Blocks),
    )
    .unwrap_err();
    assert_eq!(err.to_string(), "row 3: 1 columns, but row 1 has 2");
    let err = parse_table(
        b"a b\n0 1\n2 nan\n",
        Separator::Whitespace,
        columns(1, Order::Blocks),
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "row 3: column \"b\": \"nan\" is not a finite number"
    );
}

#[test]
fn columns_with_a_header_name_the_shapes() {
    let text = "left right\n0 5\n1 6\n10 15\n11 16\n";
    let s = shapes(
        parse_table(
            text.as_bytes(),
            Separator::Whitespace,
            columns(2, Order::Blocks),
        )
        .unwrap(),
    );
    assert_eq!(s[0].name.as_deref(), Some("left"));
    assert_eq!(s[1].name.as_deref(), Some("right"));
    assert_eq!(s[1].points, vec![vec![5.0, 15.0], vec![6.0, 16.0]]);
}

#[test]
fn a_long_txt_table_reads_as_the_csv_one() {
    let csv = "shape,x,y\na,0,1\na,2,3\n";
    let txt = "# white space\nshape\tx  y\na 0 1\n\na\t2\t3\n";
    let a = parse_table(csv.as_bytes(), Separator::Comma, Layout::Long).unwrap();
    let b = parse_table(txt.as_bytes(), Separator::Whitespace, Layout::Long).unwrap();
    assert_eq!(a, b);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pop.txt");
    std::fs::write(&path, txt).unwrap();
    assert_eq!(read_input(&path).unwrap(), a);
}

#[test]
fn a_wide_layout_is_for_tables_only() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pop.json");
    std::fs::write(
        &path,
        r#"{"shapes": [{"type": "points", "points": [[0, 0]]}]}"#,
    )
    .unwrap();
    let options = ReadOptions {
        layout: wide(2, Order::Blocks),
        ..ReadOptions::default()
    };
    let err = read_input_with(&path, &options).unwrap_err();
    assert_eq!(
        err.to_string(),
        "the wide layout is for tables (.csv, .txt), not for .json files"
    );
}
