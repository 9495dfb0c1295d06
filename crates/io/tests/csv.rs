//! CSV landmark tables: with and without a header, in 2-D and 3-D, shapes by name or index,
//! and every refusal with the row and the column it names.

use splinessm_io::{
    parse_csv_points, parse_table_noted, read_csv_points, CsvError, Layout, PointShape, Population,
    Separator,
};

fn shapes(text: &str) -> Vec<PointShape> {
    match parse_csv_points(text.as_bytes()).unwrap() {
        Population::Points(s) => s,
        other => panic!("not points: {other:?}"),
    }
}

fn error(text: &str) -> String {
    parse_csv_points(text.as_bytes()).unwrap_err().to_string()
}

#[test]
fn with_a_header() {
    let s = shapes("shape,x,y\nhand-01,1,2\nhand-01,3,4\nhand-02,5,6\n");
    assert_eq!(s.len(), 2);
    assert_eq!(s[0].name.as_deref(), Some("hand-01"));
    assert_eq!(s[0].points, vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
    assert_eq!(s[1].points, vec![vec![5.0, 6.0]]);
    assert!(s.iter().all(|p| p.grid.is_none()));
}

#[test]
fn without_a_header_in_3d_with_index_names() {
    let s = shapes("0,1,2,3\n0,4,5,6\n1,7,8,9e-1\n1,-1,+2,0.5\n");
    assert_eq!(s.len(), 2);
    assert_eq!(s[0].name.as_deref(), Some("0"));
    assert_eq!(s[1].name.as_deref(), Some("1"));
    assert_eq!(s[1].points, vec![vec![7.0, 8.0, 0.9], vec![-1.0, 2.0, 0.5]]);
}

#[test]
fn shapes_in_order_of_first_appearance_points_in_order_of_rows() {
    let s = shapes("b,0,0\na,1,1\nb,2,2\na,3,3\nc,4,4\n");
    let names: Vec<_> = s.iter().map(|p| p.name.clone().unwrap()).collect();
    assert_eq!(names, ["b", "a", "c"]);
    assert_eq!(s[0].points, vec![vec![0.0, 0.0], vec![2.0, 2.0]]);
    assert_eq!(s[1].points, vec![vec![1.0, 1.0], vec![3.0, 3.0]]);
}

#[test]
fn whitespace_comments_blank_lines_crlf_and_bom() {
    let text =
        "\u{feff}# hands, in mm\r\nshape , x , y\r\n\r\n a , 1 , 2 \r\n# a comment\r\na,3,4\r\n";
    let s = shapes(text);
    assert_eq!(s.len(), 1);
    assert_eq!(s[0].name.as_deref(), Some("a"));
    assert_eq!(s[0].points, vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
}

#[test]
fn rows_are_lines_of_the_file_whatever_comes_between() {
    let text = "shape,x,y\n\n# a comment\n\r\na,0,0\n\n\n# again\na,1,bad\n";
    assert_eq!(error(text), "row 9: column \"y\": not a number: \"bad\"");
    let text = "shape,x,y\r\n\r\na,0,0\r\n#\r\na,x,1\r\n";
    assert_eq!(error(text), "row 5: column \"x\": not a number: \"x\"");
    assert_eq!(
        error("# c\n\nx,y\n"),
        "row 3: the header has no column \"shape\""
    );
}

#[test]
fn quoted_names() {
    let s = shapes("\"hand, left\",1,2\n\"hand, left\",3,4\n");
    assert_eq!(s[0].name.as_deref(), Some("hand, left"));
    assert_eq!(s[0].points.len(), 2);
}

#[test]
fn read_from_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pop.csv");
    std::fs::write(&path, "shape,x,y\na,0,0\na,1,1\n").unwrap();
    let Population::Points(s) = read_csv_points(&path).unwrap() else {
        panic!("not points");
    };
    assert_eq!(s[0].points.len(), 2);
    let err = read_csv_points(dir.path().join("no.csv")).unwrap_err();
    assert!(matches!(err, CsvError::Read { .. }), "{err}");
}

#[test]
fn a_field_that_is_not_a_number_names_row_and_column() {
    let text = "shape,x,y\na,0,0\na,1,0.3x\n";
    assert_eq!(error(text), "row 3: column \"y\": not a number: \"0.3x\"");
    // Without a header, the columns are x, y, z.
    assert_eq!(
        error("a,0,0,0\na,1,1,one\n"),
        "row 2: column \"z\": not a number: \"one\""
    );
    // The header's own names.
    assert_eq!(
        error("Shape,X,Y\na,0,0\n\na,,1\n"),
        "row 4: column \"X\": not a number: \"\""
    );
}

#[test]
fn non_finite_coordinates_are_refused() {
    for bad in ["NaN", "nan", "inf", "-Infinity", "1e999"] {
        let text = format!("shape,x,y\na,0,0\na,1,{bad}\n");
        let err = parse_csv_points(text.as_bytes()).unwrap_err();
        assert!(
            matches!(&err, CsvError::NotFinite { row: 3, column, .. } if column == "y"),
            "{err}"
        );
        assert_eq!(
            err.to_string(),
            format!("row 3: column \"y\": {bad:?} is not a finite number")
        );
    }
    let err = parse_csv_points("shape,x,y\na,0,0\na,-2e150,1\n".as_bytes()).unwrap_err();
    assert!(
        matches!(&err, CsvError::TooLarge { row: 3, column, .. } if column == "x"),
        "{err}"
    );
    assert!(parse_csv_points("shape,x,y\na,0,0\na,-1e100,1\n".as_bytes()).is_ok());
}

#[test]
fn rows_of_the_wrong_width_are_refused() {
    assert_eq!(
        error("shape,x,y\na,0,0\na,1,1,1\n"),
        "row 3: 4 columns, but row 1 has 3"
    );
    assert_eq!(error("a,0,0\na,1\n"), "row 2: 2 columns, but row 1 has 3");
    assert_eq!(
        error("a\n"),
        "row 1: 1 column(s): a landmark row is shape,x,y[,z]"
    );
}

#[test]
fn empty_shape_names_and_empty_files_are_refused() {
    assert_eq!(
        error("shape,x,y\na,0,0\n,1,1\n"),
        "row 3: column \"shape\": empty: every row names its shape"
    );
    for text in ["", "# nothing\n", "shape,x,y\n", "\n\n"] {
        let err = parse_csv_points(text.as_bytes()).unwrap_err();
        assert!(matches!(err, CsvError::Empty), "{text:?}: {err}");
    }
}

#[test]
fn header_columns_are_read_by_name_in_any_order() {
    let plain = shapes("shape,x,y\na,1,2\na,3,4\nb,5,6\n");
    for text in [
        "y,x,shape\n2,1,a\n4,3,a\n6,5,b\n",
        "x,shape,y\n1,a,2\n3,a,4\n5,b,6\n",
        "SHAPE , Y , X\na,2,1\na,4,3\nb,6,5\n",
    ] {
        assert_eq!(shapes(text), plain, "{text}");
    }
    // shape,y,x is not x,y read by position: the axes follow the names.
    let swapped = shapes("shape,y,x\na,1,2\n");
    assert_eq!(swapped[0].points, vec![vec![2.0, 1.0]]);
    let s = shapes("z,shape,y,x\n3,a,2,1\n");
    assert_eq!(s[0].points, vec![vec![1.0, 2.0, 3.0]]);
    let s = shapes("shape,c4,x,z,y\na,4,1,3,2\n");
    assert_eq!(s[0].points, vec![vec![1.0, 2.0, 3.0, 4.0]]);
}

/// The shapes of a long table read with its notes, the shape column named `shape_column`.
fn noted(text: &str, shape_column: Option<&str>) -> (Vec<PointShape>, Vec<String>) {
    let (pop, notes) = parse_table_noted(
        text.as_bytes(),
        Separator::Comma,
        Layout::Long,
        shape_column,
    )
    .unwrap();
    let Population::Points(s) = pop else {
        panic!("points")
    };
    (s, notes)
}

#[test]
fn exported_tables_are_read_by_their_names_with_the_other_columns_noted() {
    // The shape column under the names exports give it.
    for name in ["specimen", "id", "Subject", "NAME", "shape"] {
        let (s, notes) = noted(&format!("{name},x,y\na,0,0\na,1,0\nb,0,1\n"), None);
        assert_eq!(s.len(), 2, "{name}");
        assert!(notes.is_empty(), "{notes:?}");
    }
    // `shape` wins over another candidate, which is ignored with a note.
    let (s, notes) = noted("id,shape,x,y\n1,a,0,0\n2,b,0,1\n", None);
    assert_eq!(s[0].name.as_deref(), Some("a"));
    assert_eq!(notes.len(), 1);
    assert!(notes[0].contains("\"id\""), "{notes:?}");
    // A landmark index orders the points; other columns are ignored, named.
    let text =
        "specimen,landmark,x,y,weight,sex\nb,3,3,0,1,m\nb,1,1,0,1,m\nb,2,2,0,1,m\na,1,0,0,2,f\n";
    let (s, notes) = noted(text, None);
    assert_eq!(s[0].name.as_deref(), Some("b"));
    assert_eq!(
        s[0].points,
        vec![vec![1.0, 0.0], vec![2.0, 0.0], vec![3.0, 0.0]]
    );
    assert_eq!(
        notes,
        vec![
            "row 1: columns \"weight\", \"sex\" ignored: a table of landmarks reads the shape, \
              x, y, z (c4, ...) and a landmark index"
                .to_string()
        ]
    );
    // A chosen shape column of any name; the candidates are then ordinary columns.
    let (s, notes) = noted("id,individual,x,y\n1,a,0,0\n2,a,1,0\n", Some("Individual"));
    assert_eq!(s.len(), 1);
    assert_eq!(notes.len(), 1);
    let err = parse_table_noted(
        b"id,x,y\n1,0,0\n",
        Separator::Comma,
        Layout::Long,
        Some("animal"),
    )
    .unwrap_err()
    .to_string();
    assert_eq!(err, "row 1: the header has no column \"animal\"");
}

#[test]
fn header_columns_that_are_repeated_missing_or_ambiguous_are_refused_by_name() {
    // Two columns that could both name the shape, neither of them `shape`.
    assert_eq!(
        error("id,name,x,y\na,b,0,0\n"),
        "row 1: the columns \"id\" and \"name\" could both name the shape: choose one \
         (--shape-column NAME)"
    );
    // A landmark index twice in one shape.
    assert_eq!(
        error("shape,landmark,x,y\na,1,0,0\na,2,1,0\na,1,2,0\n"),
        "row 4: shape \"a\" has landmark 1 already (row 2): each landmark index occurs once per \
         shape"
    );
    assert_eq!(
        error("shape,x,y,X\na,0,0,1\n"),
        "row 1: column \"X\" is given twice"
    );
    assert_eq!(
        error("x,y\n0,0\n"),
        "row 1: the header has no column \"shape\""
    );
    assert_eq!(
        error("shape,x,z\na,0,0\n"),
        "row 1: the header has no column \"y\" but has \"z\""
    );
}

#[test]
fn a_headerless_wide_table_is_refused_with_a_hint() {
    let err = parse_csv_points(b"1,2,3,4,5,6\n7,8,9,10,11,12\n").unwrap_err();
    assert!(matches!(err, CsvError::Wide { row: 1, found: 6 }), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("this looks like a wide table"), "{msg}");
    assert!(msg.contains("--layout wide --dim D"), "{msg}");
    // Four fields are shape,x,y,z.
    assert_eq!(shapes("a,1,2,3\n")[0].points, vec![vec![1.0, 2.0, 3.0]]);
}

#[test]
fn invalid_utf8_is_a_syntax_error_with_its_row() {
    let err = parse_csv_points(b"shape,x,y\na,0,0\n\xff\xfe,1,1\n").unwrap_err();
    assert!(matches!(err, CsvError::Syntax { row: 3, .. }), "{err}");
}
