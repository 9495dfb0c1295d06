//! Reading a population file: JSON text to a checked [`Population`].
//!
//! The document is parsed once into a `serde_json::Value` (a key given twice in one object
//! is noticed in the same pass, [`crate::duplicates`]); each shape is then read from it
//! on its own, so that every error can name the shape (index and name) and the field. Knots
//! on a range other than `[0, 1]` are mapped affinely onto `[0, 1]` ([`unit_knots`]).

use std::path::Path;

use serde_json::{Map, Value};
use splinessm_geometry::{
    BSplineCurve, BSplineSurface, ClosedCurve, ClosedReparam, CurveReparam, GeometryError,
    KnotError, KnotVector, PeriodicError, PeriodicKnots, ReparamError, SurfaceReparam,
};

use crate::closed::{self, ClosedShape};
use crate::duplicates::{self, Step};
use crate::error::{PopulationError, ShapeId, ShapeKind, ShapeProblem};
use crate::json;
use crate::locate;
use crate::parallel;
use crate::population::{
    unit_knots, CurveShape, DimensionCheck, PointShape, Population, SurfaceShape,
};

const CURVE_NEEDS: &str = r#"a curve needs "degree", "knots" and "control_points""#;
const CURVE_HAS: &str =
    r#"a curve has "type", "name", "closed", "degree", "knots", "control_points" and "reparam""#;
const CLOSED_REPARAM_NEEDS: &str =
    r#"a closed curve's reparam needs "degree", "knots", "coefficients" and "shift""#;
const CLOSED_REPARAM_HAS: &str =
    r#"a closed curve's reparam has "degree", "knots", "coefficients" and "shift""#;
const SURFACE_NEEDS: &str = r#"a surface needs "degree", "knots" and "control_points""#;
const SURFACE_HAS: &str =
    r#"a surface has "type", "name", "degree", "knots", "control_points" and "reparam""#;
const POINTS_NEEDS: &str = r#"a point set needs "points""#;
const POINTS_HAS: &str = r#"a point set has "type", "name", "points" and "grid""#;
const REPARAM_NEEDS: &str = r#"a reparam needs "degree", "knots" and "coefficients""#;
const REPARAM_HAS: &str = r#"a reparam has "degree", "knots" and "coefficients""#;
const TYPE_NEEDS: &str = r#"every shape needs "type": "curve", "surface" or "points""#;

/// Reads and checks the population file at `path`.
///
/// # Errors
/// [`PopulationError::Read`] when the file cannot be read, [`PopulationError::Utf8`] when it
/// is not UTF-8, and every error of [`parse_population`].
pub fn read_population(path: impl AsRef<Path>) -> Result<Population, PopulationError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| PopulationError::Read {
        path: path.to_owned(),
        source,
    })?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let good = &bytes[..e.valid_up_to()];
        let line_start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        PopulationError::Utf8 {
            line: 1 + good.iter().filter(|&&b| b == b'\n').count(),
            column: good.len() - line_start + 1,
        }
    })?;
    parse_population(text)
}

/// Parses and checks a population file's text. A leading byte-order mark is skipped.
///
/// A valid file of many shapes is read in parallel, shape by shape ([`crate::parallel`]);
/// any other text, and every error, takes the road of one parse of the whole document,
/// whose errors name the shape and the field. Both give the same population.
///
/// # Errors
/// [`PopulationError::Syntax`] or [`PopulationError::NotFiniteNumber`] when the text is not
/// JSON, and every error of [`population_from_json`].
///
/// ```
/// let text = r#"{"shapes": [{"type": "curve", "name": "line", "degree": 1,
///     "knots": [0, 0, 2, 2], "control_points": [[0, 0], [1, 1]]}]}"#;
/// let population = splinessm_io::parse_population(text).unwrap();
/// assert_eq!((population.len(), population.dim()), (1, 2));
/// // Knots on [0, 2] are mapped onto [0, 1]; the curve is unchanged.
/// let splinessm_io::Population::Curves(curves) = &population else { unreachable!() };
/// assert_eq!(curves[0].curve.knots().knots(), &[0.0, 0.0, 1.0, 1.0]);
/// assert_eq!(curves[0].point(0.5), vec![0.5, 0.5]);
/// ```
pub fn parse_population(text: &str) -> Result<Population, PopulationError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if let Some(population) = parallel::population(text) {
        return Ok(population);
    }
    let (document, duplicate) =
        duplicates::parse(text).map_err(|e| locate::syntax_error(text, &e))?;
    if let Some((path, key)) = duplicate {
        return Err(duplicate_key(&document, &path, key));
    }
    population_from_json(&document)
}

/// The error for `key` given twice in the object at `path` of `document`.
fn duplicate_key(document: &Value, path: &[Step], key: String) -> PopulationError {
    let render = |steps: &[Step]| {
        let mut out = String::new();
        for step in steps {
            match step {
                Step::Key(k) if out.is_empty() => out.push_str(k),
                Step::Key(k) => {
                    out.push('.');
                    out.push_str(k);
                }
                Step::Index(i) => out.push_str(&format!("[{i}]")),
            }
        }
        out
    };
    match path {
        [Step::Key(shapes), Step::Index(index), rest @ ..] if shapes == "shapes" => {
            let name = document["shapes"][*index]["name"].as_str();
            let mut field = rest.to_vec();
            field.push(Step::Key(key));
            PopulationError::Field {
                shape: ShapeId::new(*index, name),
                field: render(&field),
                problem: Box::new(ShapeProblem::DuplicateKey),
            }
        }
        [] => PopulationError::TopLevel {
            problem: format!("{key:?} is given twice"),
        },
        _ => PopulationError::TopLevel {
            problem: format!("{key:?} is given twice in {}", render(path)),
        },
    }
}

/// Reads and checks a population from a parsed JSON document.
///
/// ```
/// use serde_json::json;
/// use splinessm_io::{population_from_json, PopulationError};
/// let line = |name: &str, knots: Vec<f64>| json!({"type": "curve", "name": name, "degree": 1,
///     "knots": knots, "control_points": [[0, 0], [1, 1], [2, 0]]});
/// let good = json!({"shapes": [line("a", vec![0.0, 0.0, 0.5, 1.0, 1.0])]});
/// assert_eq!(population_from_json(&good).unwrap().len(), 1);
/// // The second shape's knots decrease: the error names the shape, its name and the field.
/// let bad = json!({"shapes": [line("a", vec![0.0, 0.0, 0.5, 1.0, 1.0]), line("b", vec![0.0, 0.0, 1.5, 1.0, 1.0])]});
/// let err = population_from_json(&bad).unwrap_err();
/// assert!(matches!(&err, PopulationError::Field { shape, field, .. } if shape.index == 1 && field == "knots"));
/// assert_eq!(err.to_string(), "shape 1 (\"b\"): field \"knots\": knots decrease at index 3: 1.5 is followed by 1");
/// ```
///
/// # Errors
/// [`PopulationError::TopLevel`] unless the document is `{"shapes": [...]}`,
/// [`PopulationError::Empty`] for no shapes, [`PopulationError::NotAnObject`],
/// [`PopulationError::Field`] for a missing, unknown or invalid field,
/// [`PopulationError::MixedTypes`] and [`PopulationError::MixedDimensions`] naming the first
/// shape that differs from shape 0.
pub fn population_from_json(document: &Value) -> Result<Population, PopulationError> {
    let top = |problem: String| PopulationError::TopLevel { problem };
    let object = document
        .as_object()
        .ok_or_else(|| top(format!("found {}", json::describe(document))))?;
    if let Some(key) = object.keys().find(|k| *k != "shapes") {
        return Err(top(format!(
            "unknown field {key:?} (the top level has only \"shapes\")"
        )));
    }
    let shapes = object
        .get("shapes")
        .ok_or_else(|| top("there is no field \"shapes\"".to_owned()))?;
    let shapes = shapes.as_array().ok_or_else(|| {
        top(format!(
            "\"shapes\" must be an array, found {}",
            json::describe(shapes)
        ))
    })?;
    let mut population: Option<Population> = None;
    let mut dims = DimensionCheck::default();
    for (index, entry) in shapes.iter().enumerate() {
        let fields = Fields::open(index, entry)?;
        let kind = fields.kind()?;
        let is_closed = match kind {
            ShapeKind::Curve => closed::is_closed(fields.optional("closed"))
                .map_err(|p| fields.error("closed", p))?,
            _ => false,
        };
        let population = population.get_or_insert_with(|| match kind {
            ShapeKind::Curve if is_closed => Population::Closed(Vec::with_capacity(shapes.len())),
            ShapeKind::Curve => Population::Curves(Vec::with_capacity(shapes.len())),
            ShapeKind::Surface => Population::Surfaces(Vec::with_capacity(shapes.len())),
            ShapeKind::Points => Population::Points(Vec::with_capacity(shapes.len())),
        });
        if kind != population.kind() {
            return Err(PopulationError::MixedTypes {
                shape: fields.id,
                found: kind,
                first: ShapeId::new(0, population.name(0)),
                expected: population.kind(),
            });
        }
        if is_closed != population.is_closed() {
            return Err(PopulationError::MixedClosed {
                shape: fields.id,
                closed: is_closed,
                first: ShapeId::new(0, population.name(0)),
            });
        }
        let (field, dim) = match population {
            Population::Curves(v) => {
                v.push(curve(&fields)?);
                ("control_points", v[index].dim())
            }
            Population::Closed(v) => {
                v.push(closed_curve(&fields)?);
                ("control_points", v[index].dim())
            }
            Population::Surfaces(v) => {
                v.push(surface(&fields)?);
                ("control_points", v[index].dim())
            }
            Population::Points(v) => {
                v.push(points(&fields)?);
                ("points", v[index].dim())
            }
        };
        dims.check(fields.id, field, dim)?;
    }
    population.ok_or(PopulationError::Empty)
}

/// One entry of `"shapes"`, read on its own: its kind is its own.
pub(crate) enum OneShape {
    Curve(CurveShape),
    Closed(ClosedShape),
    Surface(SurfaceShape),
    Points(PointShape),
}

/// Entry `index` of `"shapes"` read as [`population_from_json`] reads a shape of its own
/// kind (the checks against the other shapes are the caller's).
pub(crate) fn one_shape(index: usize, entry: &Value) -> Result<OneShape, PopulationError> {
    let fields = Fields::open(index, entry)?;
    Ok(match fields.kind()? {
        ShapeKind::Curve => {
            let is_closed = closed::is_closed(fields.optional("closed"))
                .map_err(|p| fields.error("closed", p))?;
            if is_closed {
                OneShape::Closed(closed_curve(&fields)?)
            } else {
                OneShape::Curve(curve(&fields)?)
            }
        }
        ShapeKind::Surface => OneShape::Surface(surface(&fields)?),
        ShapeKind::Points => OneShape::Points(points(&fields)?),
    })
}

/// The fields of one shape (or of its `"reparam"`), with the shape's id for errors.
struct Fields<'a> {
    id: ShapeId,
    map: &'a Map<String, Value>,
    /// `""` for the shape, `"reparam."` inside its reparameterization.
    prefix: &'static str,
}

impl<'a> Fields<'a> {
    /// The fields of entry `index` of `"shapes"`; reads its `"name"` first.
    fn open(index: usize, entry: &'a Value) -> Result<Self, PopulationError> {
        let map = entry
            .as_object()
            .ok_or_else(|| PopulationError::NotAnObject {
                shape: ShapeId::new(index, None),
                found: json::describe(entry),
            })?;
        let mut fields = Self {
            id: ShapeId::new(index, None),
            map,
            prefix: "",
        };
        if let Some(name) = fields.optional("name") {
            let name = name
                .as_str()
                .ok_or_else(|| fields.error("name", json::wrong("name", "a string", name)))?;
            fields.id.name = Some(name.to_owned());
        }
        Ok(fields)
    }

    /// The shape's `"type"`.
    fn kind(&self) -> Result<ShapeKind, PopulationError> {
        let value = self.required("type", TYPE_NEEDS)?;
        let name = value
            .as_str()
            .ok_or_else(|| self.error("type", json::wrong("type", "a string", value)))?;
        ShapeKind::from_type(name).ok_or_else(|| {
            self.error(
                "type",
                ShapeProblem::UnknownType {
                    found: name.to_owned(),
                },
            )
        })
    }

    /// The error `problem` in `field`.
    fn error(&self, field: &str, problem: ShapeProblem) -> PopulationError {
        PopulationError::Field {
            shape: self.id.clone(),
            field: format!("{}{field}", self.prefix),
            problem: Box::new(problem),
        }
    }

    /// The path of `key` for messages, e.g. `reparam.knots`.
    fn at(&self, key: &str) -> String {
        format!("{}{key}", self.prefix)
    }

    /// Field `key`, which must be present (and not null).
    fn required(&self, key: &str, needs: &'static str) -> Result<&'a Value, PopulationError> {
        self.optional(key)
            .ok_or_else(|| self.error(key, ShapeProblem::Missing { needs }))
    }

    /// Field `key`; absent and `null` are the same.
    fn optional(&self, key: &str) -> Option<&'a Value> {
        self.map.get(key).filter(|v| !v.is_null())
    }

    /// Refuses every field not in `allowed`.
    fn only(&self, allowed: &[&str], has: &'static str) -> Result<(), PopulationError> {
        match self.map.keys().find(|k| !allowed.contains(&k.as_str())) {
            Some(key) => Err(self.error(key, ShapeProblem::UnknownField { allowed: has })),
            None => Ok(()),
        }
    }

    /// The object in field `key` (the reparameterization), as fields of the same shape.
    fn nested(&self, key: &'static str, value: &'a Value) -> Result<Self, PopulationError> {
        let map = value
            .as_object()
            .ok_or_else(|| self.error(key, json::wrong(key, "an object", value)))?;
        Ok(Self {
            id: self.id.clone(),
            map,
            prefix: "reparam.",
        })
    }

    /// Applies a typed reader to field `key`, blaming `key` for its error.
    fn read<T>(
        &self,
        key: &str,
        needs: &'static str,
        reader: impl FnOnce(&'a Value, &str) -> Result<T, ShapeProblem>,
    ) -> Result<T, PopulationError> {
        let value = self.required(key, needs)?;
        reader(value, &self.at(key)).map_err(|p| self.error(key, p))
    }

    /// A pair field `key` (`[u part, v part]` of a surface), each part read by `reader` and
    /// blamed as `key[0]` or `key[1]`.
    fn read_pair<T>(
        &self,
        key: &str,
        needs: &'static str,
        reader: impl Fn(&'a Value, &str) -> Result<T, ShapeProblem>,
    ) -> Result<[T; 2], PopulationError> {
        let [u, v] = self.read(key, needs, json::pair)?;
        let part = |value, i: usize| {
            let field = format!("{key}[{i}]");
            reader(value, &self.at(&field)).map_err(|p| self.error(&field, p))
        };
        Ok([part(u, 0)?, part(v, 1)?])
    }

    /// A validated knot vector from `knots`, mapped onto `[0, 1]`; errors blame `field`.
    fn knot_vector(
        &self,
        field: &str,
        degree: usize,
        knots: Vec<f64>,
    ) -> Result<KnotVector, PopulationError> {
        if degree > knots.len() {
            // KnotVector::try_new would compute 2 (degree + 1); refuse before it can overflow.
            let min = degree.saturating_add(1).saturating_mul(2);
            let len = knots.len();
            return Err(self.error(field, KnotError::TooFew { len, degree, min }.into()));
        }
        let knots = KnotVector::try_new(degree, knots).map_err(|e| self.error(field, e.into()))?;
        unit_knots(&knots).map_err(|p| self.error(field, p))
    }

    /// The error of building a curve or surface (or, with `prefix`, a reparameterization):
    /// knot errors blame the knots of their direction, the rest `rest`.
    fn geometry_error(&self, err: GeometryError, rest: &str) -> PopulationError {
        match err {
            GeometryError::Knots { direction, source } => {
                let field = match direction.trim() {
                    "u" => "knots[0]",
                    "v" => "knots[1]",
                    _ => "knots",
                };
                self.error(field, ShapeProblem::Knots(source))
            }
            other => self.error(rest, ShapeProblem::Geometry(other)),
        }
    }

    /// The error of building a reparameterization.
    fn reparam_error(&self, err: ReparamError) -> PopulationError {
        match err {
            ReparamError::Geometry(e) => self.geometry_error(e, "coefficients"),
            other => self.error("coefficients", ShapeProblem::Reparam(other)),
        }
    }
}

/// A `"curve"` shape.
fn curve(f: &Fields<'_>) -> Result<CurveShape, PopulationError> {
    f.only(
        &[
            "type",
            "name",
            "closed",
            "degree",
            "knots",
            "control_points",
            "reparam",
        ],
        CURVE_HAS,
    )?;
    let degree = f.read("degree", CURVE_NEEDS, json::degree)?;
    let knots = f.read("knots", CURVE_NEEDS, json::numbers)?;
    let knots = f.knot_vector("knots", degree, knots)?;
    let control = f.read("control_points", CURVE_NEEDS, json::points)?;
    let curve = BSplineCurve::try_new(knots, &control)
        .map_err(|e| f.geometry_error(e, "control_points"))?;
    let reparam = match f.optional("reparam") {
        Some(value) => Some(curve_reparam(&f.nested("reparam", value)?)?),
        None => None,
    };
    Ok(CurveShape {
        name: f.id.name.clone(),
        curve,
        reparam,
    })
}

/// A `"curve"` shape with `"closed": true`: periodic knots of one period, as many control
/// points as knot intervals.
fn closed_curve(f: &Fields<'_>) -> Result<ClosedShape, PopulationError> {
    f.only(
        &[
            "type",
            "name",
            "closed",
            "degree",
            "knots",
            "control_points",
            "reparam",
        ],
        CURVE_HAS,
    )?;
    let blame = |e: PeriodicError| {
        let (field, problem) = closed::problem(e);
        f.error(field, problem)
    };
    let degree = f.read("degree", CURVE_NEEDS, json::degree)?;
    let knots = f.read("knots", CURVE_NEEDS, json::numbers)?;
    let knots = PeriodicKnots::try_new(degree, knots).map_err(blame)?;
    let control = f.read("control_points", CURVE_NEEDS, json::points)?;
    let curve = ClosedCurve::try_new(knots, &control).map_err(blame)?;
    let reparam = match f.optional("reparam") {
        Some(value) => Some(closed_reparam(&f.nested("reparam", value)?)?),
        None => None,
    };
    Ok(ClosedShape {
        name: f.id.name.clone(),
        curve,
        reparam,
    })
}

/// The `"reparam"` of a closed curve: `R(u) = u + shift + sum_j c_j M_j(u)`.
fn closed_reparam(f: &Fields<'_>) -> Result<ClosedReparam, PopulationError> {
    f.only(
        &["degree", "knots", "coefficients", "shift"],
        CLOSED_REPARAM_HAS,
    )?;
    let blame = |e: PeriodicError| {
        let (field, problem) = closed::problem(e);
        let field = if field == "control_points" {
            "coefficients"
        } else {
            field
        };
        f.error(field, problem)
    };
    let degree = f.read("degree", CLOSED_REPARAM_NEEDS, json::degree)?;
    let knots = f.read("knots", CLOSED_REPARAM_NEEDS, json::numbers)?;
    let knots = PeriodicKnots::try_new(degree, knots).map_err(blame)?;
    let coefficients = f.read("coefficients", CLOSED_REPARAM_NEEDS, json::numbers)?;
    let shift = f.read("shift", CLOSED_REPARAM_NEEDS, |v, at| {
        v.as_f64().ok_or_else(|| json::wrong(at, "a number", v))
    })?;
    ClosedReparam::try_new(knots, coefficients, shift).map_err(blame)
}

/// The `"reparam"` of a curve (eq. 31-32).
fn curve_reparam(f: &Fields<'_>) -> Result<CurveReparam, PopulationError> {
    f.only(&["degree", "knots", "coefficients"], REPARAM_HAS)?;
    let degree = f.read("degree", REPARAM_NEEDS, json::degree)?;
    let knots = f.read("knots", REPARAM_NEEDS, json::numbers)?;
    let knots = f.knot_vector("knots", degree, knots)?;
    let coefficients = f.read("coefficients", REPARAM_NEEDS, json::numbers)?;
    CurveReparam::try_new(knots, coefficients).map_err(|e| f.reparam_error(e))
}

/// A `"surface"` shape.
fn surface(f: &Fields<'_>) -> Result<SurfaceShape, PopulationError> {
    f.only(
        &[
            "type",
            "name",
            "degree",
            "knots",
            "control_points",
            "reparam",
        ],
        SURFACE_HAS,
    )?;
    let [p, q] = f.read_pair("degree", SURFACE_NEEDS, json::degree)?;
    let [ku, kv] = f.read_pair("knots", SURFACE_NEEDS, json::numbers)?;
    let ku = f.knot_vector("knots[0]", p, ku)?;
    let kv = f.knot_vector("knots[1]", q, kv)?;
    let net = f.read("control_points", SURFACE_NEEDS, json::net)?;
    check_net(&net).map_err(|p| f.error("control_points", p))?;
    let surface =
        BSplineSurface::try_new(ku, kv, &net).map_err(|e| f.geometry_error(e, "control_points"))?;
    let reparam = match f.optional("reparam") {
        Some(value) => Some(surface_reparam(&f.nested("reparam", value)?)?),
        None => None,
    };
    Ok(SurfaceShape {
        name: f.id.name.clone(),
        surface,
        reparam,
    })
}

/// Checks that a control net is rectangular and its points of one dimension, with messages
/// that give the point as `[i][j]`.
fn check_net(net: &[Vec<Vec<f64>>]) -> Result<(), ShapeProblem> {
    json::check_rows(net)?;
    let expected = net.first().and_then(|r| r.first()).map_or(0, Vec::len);
    for (i, row) in net.iter().enumerate() {
        if let Some(j) = row.iter().position(|p| p.len() != expected) {
            return Err(ShapeProblem::Ragged {
                what: "control point",
                at: format!("[{i}][{j}]"),
                len: row[j].len(),
                first: "[0][0]",
                expected,
            });
        }
    }
    Ok(())
}

/// The `"reparam"` of a surface (eq. 33-34).
fn surface_reparam(f: &Fields<'_>) -> Result<SurfaceReparam, PopulationError> {
    f.only(&["degree", "knots", "coefficients"], REPARAM_HAS)?;
    let [d, e] = f.read_pair("degree", REPARAM_NEEDS, json::degree)?;
    let [ku, kv] = f.read_pair("knots", REPARAM_NEEDS, json::numbers)?;
    let ku = f.knot_vector("knots[0]", d, ku)?;
    let kv = f.knot_vector("knots[1]", e, kv)?;
    let net = f.read("coefficients", REPARAM_NEEDS, json::net)?;
    json::check_rows(&net).map_err(|p| f.error("coefficients", p))?;
    let mut coefficients = Vec::with_capacity(net.len());
    for (i, row) in net.iter().enumerate() {
        let mut pairs = Vec::with_capacity(row.len());
        for (j, b) in row.iter().enumerate() {
            match b.as_slice() {
                [bu, bv] => pairs.push([*bu, *bv]),
                _ => {
                    return Err(f.error(
                        "coefficients",
                        ShapeProblem::WrongType {
                            at: format!("{}[{i}][{j}]", f.at("coefficients")),
                            expected: "a pair [bu, bv]",
                            found: format!("{} numbers", b.len()),
                        },
                    ))
                }
            }
        }
        coefficients.push(pairs);
    }
    SurfaceReparam::try_new(ku, kv, &coefficients).map_err(|e| f.reparam_error(e))
}

/// A `"points"` shape.
fn points(f: &Fields<'_>) -> Result<PointShape, PopulationError> {
    f.only(&["type", "name", "points", "grid"], POINTS_HAS)?;
    let points = f.read("points", POINTS_NEEDS, json::points)?;
    let grid = match f.optional("grid") {
        Some(_) => {
            let [nu, nv] = f.read_pair("grid", POINTS_NEEDS, |v, at| {
                json::whole(v).ok_or_else(|| json::wrong(at, "a whole number", v))
            })?;
            Some((nu, nv))
        }
        None => None,
    };
    let shape = PointShape {
        name: f.id.name.clone(),
        points,
        grid,
    };
    shape.check().map_err(|(field, p)| f.error(field, p))?;
    Ok(shape)
}
