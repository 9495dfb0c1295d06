//! The figures of the workflow, as SVG files (pure Rust, no system library): a model's
//! spectrum and modes, the quality measures against the number of modes, and what an
//! optimization did (description length, reparameterizations, landmarks).

use std::path::Path;

use splinessm_plot::{
    correspondence_plot, curves_plot, landmarks_space_plot, line_chart, model_plot, offsets_plot,
    quality_plot, MeasureCurve, MeasurePanel, Mesh, ModeMeshes, ModeShapes, Modes, Series,
};

use crate::error::Result;
use crate::evaluate::{Measure, Quality};
use crate::model::ShapeModel;
use crate::optimize::{Optimized, Outcome};
use crate::population::{PointShape, Population};
use crate::AlignOptions;

/// Draws compactness, generalization and specificity of each named model against the
/// number of modes, with standard-error bars, into the SVG file `path`.
pub fn quality_figure(path: &Path, title: &str, models: &[(&str, &Quality)]) -> Result<()> {
    let panel = |title: &str, measure: fn(&Quality) -> &[Measure]| MeasurePanel {
        title: title.to_string(),
        y_label: "weighted mean squared distance".to_string(),
        curves: models
            .iter()
            .map(|(name, q)| MeasureCurve {
                name: name.to_string(),
                points: measure(q)
                    .iter()
                    .map(|m| (m.modes as f64, m.value, m.std_error))
                    .collect(),
            })
            .collect(),
    };
    let panels = [
        panel("compactness C(M)", |q| &q.compactness),
        panel("generalization G(M)", |q| &q.generalization),
        panel("specificity S(M)", |q| &q.specificity),
    ];
    Ok(quality_plot(path, title, &panels)?)
}

/// How the figures draw shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FigureStyle {
    /// Draw `y` growing downwards in 2-D figures, as in image coordinates (pixel rows), so
    /// that outlines traced on images appear upright. Figures in 3-D are unchanged.
    pub flip_y: bool,
}

/// Parameters at which a curve is drawn, less one.
const PLOT_SAMPLES: usize = 200;
/// Parameters per direction at which a surface is drawn as a wireframe, less one.
const MESH_SAMPLES: usize = 20;
/// Shapes drawn at most in a correspondence figure (evenly chosen from the population).
const MAX_DRAWN_SHAPES: usize = 100;
/// Landmarks drawn at most per shape (every k-th, in order).
const MAX_DRAWN_LANDMARKS: usize = 1024;

/// A one-shape population drawn in the plane or in space.
enum Drawn {
    Plane(Vec<[f64; 2]>),
    Space(Mesh),
}

/// How a one-shape population is drawn: 2-D curves and 2-D point lists in the plane (the
/// curve at 201 parameters, the points in order), 3-D curves, surfaces and point sets in
/// space (a curve as a polyline, a surface as a 21 x 21 wireframe, points as their grid
/// or in order); `None` for other dimensions.
fn drawn(shape: &Population) -> Option<Drawn> {
    let curve_points = |c: &crate::CurveShape| -> Vec<Vec<f64>> {
        (0..=PLOT_SAMPLES)
            .map(|j| c.point(j as f64 / PLOT_SAMPLES as f64))
            .collect()
    };
    let dim = shape.dim();
    match (shape, dim) {
        (Population::Curves(c), 2) => Some(Drawn::Plane(plane(&curve_points(&c[0])))),
        (Population::Points(p), 2) if p[0].grid.is_none() => {
            Some(Drawn::Plane(plane(&p[0].points)))
        }
        // One period and back to the start: the drawing closes.
        (Population::Closed(c), 2) => Some(Drawn::Plane(plane(
            &(0..=PLOT_SAMPLES)
                .map(|j| c[0].point(j as f64 / PLOT_SAMPLES as f64))
                .collect::<Vec<_>>(),
        ))),
        (Population::Curves(c), 3) => Some(Drawn::Space(Mesh {
            nu: PLOT_SAMPLES + 1,
            nv: 1,
            points: space(&curve_points(&c[0])),
        })),
        (Population::Surfaces(s), 3) => {
            let t = |k: usize| k as f64 / MESH_SAMPLES as f64;
            let pts: Vec<Vec<f64>> = (0..=MESH_SAMPLES)
                .flat_map(|i| (0..=MESH_SAMPLES).map(move |j| (i, j)))
                .map(|(i, j)| s[0].point(t(i), t(j)))
                .collect();
            Some(Drawn::Space(Mesh {
                nu: MESH_SAMPLES + 1,
                nv: MESH_SAMPLES + 1,
                points: space(&pts),
            }))
        }
        (Population::Points(p), 3) => {
            let (nu, nv) = p[0].grid.unwrap_or((p[0].points.len(), 1));
            Some(Drawn::Space(Mesh {
                nu,
                nv,
                points: space(&p[0].points),
            }))
        }
        _ => None,
    }
}

/// The first two coordinates of each point (0 for a missing one).
fn plane(points: &[Vec<f64>]) -> Vec<[f64; 2]> {
    points
        .iter()
        .map(|p| [p[0], p.get(1).copied().unwrap_or(0.0)])
        .collect()
}

/// The first three coordinates of each point (0 for a missing one).
fn space(points: &[Vec<f64>]) -> Vec<[f64; 3]> {
    let at = |p: &[f64], k: usize| p.get(k).copied().unwrap_or(0.0);
    points
        .iter()
        .map(|p| [at(p, 0), at(p, 1), at(p, 2)])
        .collect()
}

/// Draws the model into the SVG file `path`: the explained variance per mode and
/// cumulative, and the first `n_modes` modes as mean and mean -/+ `k` sd: 2-D curves and
/// point lists on shared equal axes (with `y` down under [`FigureStyle::flip_y`]), 3-D
/// curves, surfaces and point sets in 3-D panels sharing one cube. Returns whether the
/// modes were drawn (the spectrum only, for shapes of other dimensions).
///
/// # Errors
/// [`crate::Error::Plot`] when the file cannot be drawn.
pub fn model_figure(
    model: &ShapeModel,
    k: f64,
    n_modes: usize,
    title: &str,
    path: &Path,
    style: &FigureStyle,
) -> Result<bool> {
    let mean = drawn(&model.mean()?);
    let shown = n_modes.min(model.n_modes());
    let side = |m: usize, sign: f64| -> Result<Option<Drawn>> {
        let mut b = vec![0.0; m + 1];
        b[m] = sign * k;
        Ok(drawn(&model.synthesize(&b, "side")?))
    };
    let explained = |m: usize| model.explained_variance.get(m).copied().unwrap_or(0.0);
    match mean {
        Some(Drawn::Plane(mean)) => {
            let mut panels = Vec::new();
            for m in 0..shown {
                let as_plane = |d: Option<Drawn>| match d {
                    Some(Drawn::Plane(p)) => p,
                    _ => Vec::new(),
                };
                panels.push(ModeShapes {
                    mode: m + 1,
                    explained: explained(m),
                    minus: as_plane(side(m, -1.0)?),
                    mean: mean.clone(),
                    plus: as_plane(side(m, 1.0)?),
                });
            }
            let modes = Modes::Plane {
                modes: &panels,
                flip_y: style.flip_y,
            };
            model_plot(path, title, &model.explained_variance, modes, k)?;
            Ok(true)
        }
        Some(Drawn::Space(mean)) => {
            let mut panels = Vec::new();
            for m in 0..shown {
                let as_mesh = |d: Option<Drawn>| match d {
                    Some(Drawn::Space(p)) => p,
                    _ => Mesh::default(),
                };
                panels.push(ModeMeshes {
                    mode: m + 1,
                    explained: explained(m),
                    minus: as_mesh(side(m, -1.0)?),
                    mean: mean.clone(),
                    plus: as_mesh(side(m, 1.0)?),
                });
            }
            model_plot(
                path,
                title,
                &model.explained_variance,
                Modes::Space(&panels),
                k,
            )?;
            Ok(true)
        }
        None => {
            model_plot(path, title, &model.explained_variance, Modes::None, k)?;
            Ok(false)
        }
    }
}

/// The figures of an optimization of `population` into `dir`: `dl.svg` (Fig. 13b),
/// `quality.svg` (the measures before and after), `reparams.svg` (`R_i(u) - u` of every
/// shape for curves, Fig. 13c-d; the parameter grids of Fig. 15(d-e) for surfaces) and the
/// landmark plots (Fig. 14): `landmarks.svg` and `landmarks-initial.svg`, the landmarks at
/// the optimized and at the initial correspondence, coloured by index, over the shapes
/// aligned by Procrustes of their landmarks (all shapes up to 100, evenly chosen beyond),
/// in the plane for 2-D shapes and in 3-D for shapes in space. Returns the names of the
/// landmark plots.
///
/// # Errors
/// [`crate::Error::Plot`] when a file cannot be drawn; [`crate::Error::Covariance`] when
/// the landmarks cannot be aligned.
pub fn optimization_figures(
    dir: &Path,
    population: &Population,
    result: &Optimized,
    style: &FigureStyle,
) -> Result<&'static str> {
    let dl = Series::new(
        "description length",
        result
            .history
            .iter()
            .map(|r| (r.iteration as f64, r.value))
            .collect(),
    );
    // The run kept by a search may start elsewhere than the shapes as given: the plot
    // names it and draws the shapes' own value.
    let last = result.history.last().map_or(0.0, |r| r.iteration as f64);
    let initial = result.report.initial_description_length;
    let (title, series) = match (result.history_note(), &result.report.search_winner) {
        (Some(_), winner) => (
            format!(
                "Description length (eq. 47a) of the run kept, from {}",
                winner.as_deref().unwrap_or(match result.outcome {
                    Outcome::Closed(_) => "the start-point search",
                    _ => "another start",
                })
            ),
            vec![
                dl,
                Series::new("the shapes as given", vec![(0.0, initial), (last, initial)]),
            ],
        ),
        (None, _) => ("Description length (eq. 47a)".to_string(), vec![dl]),
    };
    line_chart(
        &dir.join("dl.svg"),
        &title,
        "iteration",
        "DL",
        &series,
        false,
    )?;
    quality_figure(
        &dir.join("quality.svg"),
        "quality of the landmark models",
        &[
            ("initial correspondence", &result.quality.before),
            ("optimized", &result.quality.after),
        ],
    )?;
    match (population, &result.outcome) {
        (Population::Curves(shapes), Outcome::Curves(o)) => {
            offsets(dir, &o.reparams, |r, u| r.eval(u) - u, population.len())?;
            let curves: Vec<_> = shapes
                .iter()
                .map(|s| polyline(|u| s.curve.point(u)))
                .collect();
            curve_landmarks(dir, &curves, result, population.len(), style)?;
        }
        (Population::Closed(shapes), Outcome::Closed(o)) => {
            offsets(dir, &o.reparams, |r, u| r.eval(u) - u, population.len())?;
            let curves: Vec<_> = shapes
                .iter()
                .map(|s| polyline(|u| s.curve.point(u)))
                .collect();
            curve_landmarks(dir, &curves, result, population.len(), style)?;
        }
        (Population::Surfaces(_), Outcome::Surfaces(o)) => {
            surface_reparams(dir, o)?;
            let grid = result.grid.unwrap_or((0, 0));
            for (name, landmarks, when) in [
                ("landmarks.svg", &result.landmarks_after, "optimized"),
                ("landmarks-initial.svg", &result.landmarks_before, "initial"),
            ] {
                let title = format!(
                    "{} x {} landmarks at the {when} correspondence, by index ({})",
                    grid.0,
                    grid.1,
                    counted(population.len())
                );
                correspondence(&dir.join(name), &title, &[], landmarks, Some(grid), style)?;
            }
        }
        _ => {
            return Err(crate::Error::Invalid(
                "the optimization is not of the population's kind".into(),
            ))
        }
    }
    Ok("landmarks.svg, landmarks-initial.svg")
}

/// A curve drawn at `2 PLOT_SAMPLES + 1` parameters over `[0, 1]`.
fn polyline(point: impl Fn(f64) -> Vec<f64>) -> Vec<Vec<f64>> {
    (0..=PLOT_SAMPLES * 2)
        .map(|k| point(k as f64 / (2 * PLOT_SAMPLES) as f64))
        .collect()
}

/// `landmarks.svg` and `landmarks-initial.svg` of curves: the landmarks over the drawn
/// `curves`, coloured by index.
fn curve_landmarks(
    dir: &Path,
    curves: &[Vec<Vec<f64>>],
    result: &Optimized,
    n_shapes: usize,
    style: &FigureStyle,
) -> Result<()> {
    let n = result.landmarks_after.first().map_or(0, Vec::len);
    for (name, landmarks, when) in [
        ("landmarks.svg", &result.landmarks_after, "optimized"),
        ("landmarks-initial.svg", &result.landmarks_before, "initial"),
    ] {
        let title = format!(
            "{n} landmarks at the {when} correspondence, by index ({})",
            counted(n_shapes)
        );
        correspondence(&dir.join(name), &title, curves, landmarks, None, style)?;
    }
    Ok(())
}

/// `"all 40 shapes"`, or `"100 of 6376 shapes"` when the figure draws a choice.
fn counted(n: usize) -> String {
    match n {
        1 => "1 shape".to_string(),
        n if n <= MAX_DRAWN_SHAPES => format!("all {n} shapes"),
        n => format!("{MAX_DRAWN_SHAPES} of {n} shapes"),
    }
}

/// Up to [`MAX_DRAWN_SHAPES`] indices of `0..n`, evenly spread, first and last included.
fn chosen(n: usize) -> Vec<usize> {
    if n <= MAX_DRAWN_SHAPES {
        return (0..n).collect();
    }
    let last = (MAX_DRAWN_SHAPES - 1) as f64;
    (0..MAX_DRAWN_SHAPES)
        .map(|k| ((k as f64 * (n - 1) as f64 / last).round() as usize).min(n - 1))
        .collect()
}

/// A landmark figure: the landmark sets aligned by generalized Procrustes (rotation and
/// translation), each `curves[i]` moved by the similarity that moved its landmarks, then
/// drawn by [`correspondence_plot`] (2-D) or [`landmarks_space_plot`] (3-D; a surface's
/// landmark `grid` drawn as its wireframe).
fn correspondence(
    path: &Path,
    title: &str,
    curves: &[Vec<Vec<f64>>],
    landmarks: &[Vec<Vec<f64>>],
    grid: Option<(usize, usize)>,
    style: &FigureStyle,
) -> Result<()> {
    let picked = chosen(landmarks.len());
    let sets: Vec<PointShape> = picked
        .iter()
        .map(|&i| PointShape {
            name: None,
            points: landmarks[i].clone(),
            grid,
        })
        .collect();
    let dim = sets
        .first()
        .and_then(|s| s.points.first())
        .map_or(2, Vec::len);
    let aligned = match sets.len() {
        0 => Vec::new(),
        _ => match crate::align(&Population::Points(sets.clone()), &AlignOptions::default())? {
            Population::Points(p) => p.into_iter().map(|s| s.points).collect(),
            _ => unreachable_kind()?,
        },
    };
    let stride = |len: usize| len.div_ceil(MAX_DRAWN_LANDMARKS).max(1);
    if dim == 2 {
        let moved: Vec<Vec<[f64; 2]>> = picked
            .iter()
            .zip(&sets)
            .zip(&aligned)
            .filter_map(|((&i, from), to)| {
                let c = curves.get(i)?;
                let (a, t) = similarity(&from.points, to);
                Some(plane(c).iter().map(|p| apply(&a, &t, p)).collect())
            })
            .collect();
        let dots: Vec<Vec<[f64; 2]>> = aligned
            .iter()
            .map(|l| plane(l).into_iter().step_by(stride(l.len())).collect())
            .collect();
        correspondence_plot(path, title, &moved, &dots, style.flip_y)?;
    } else {
        let meshes: Vec<Mesh> = match grid {
            Some((nu, nv)) => aligned
                .iter()
                .map(|l| Mesh {
                    nu,
                    nv,
                    points: space(l),
                })
                .collect(),
            None => Vec::new(),
        };
        let dots: Vec<Vec<[f64; 3]>> = aligned
            .iter()
            .map(|l| space(l).into_iter().step_by(stride(l.len())).collect())
            .collect();
        landmarks_space_plot(path, title, &meshes, &dots)?;
    }
    Ok(())
}

fn unreachable_kind<T>() -> Result<T> {
    Err(crate::Error::Invalid(
        "the alignment of landmarks returned another kind of population".into(),
    ))
}

/// The similarity `y = A x + t` in the plane that maps the points `from` onto `to` (an
/// exact similarity image of them, as a Procrustes alignment gives) by least squares:
/// `A = S_yx S_xx^-1` of the centred points. The identity when `from` spans no area.
fn similarity(from: &[Vec<f64>], to: &[Vec<f64>]) -> ([[f64; 2]; 2], [f64; 2]) {
    let (x, y) = (plane(from), plane(to));
    let n = x.len().min(y.len()).max(1) as f64;
    let centre = |p: &[[f64; 2]]| {
        let s = p.iter().fold([0.0, 0.0], |a, q| [a[0] + q[0], a[1] + q[1]]);
        [s[0] / n, s[1] / n]
    };
    let (cx, cy) = (centre(&x), centre(&y));
    let (mut sxx, mut syx) = ([[0.0; 2]; 2], [[0.0; 2]; 2]);
    for (p, q) in x.iter().zip(&y) {
        let (a, b) = ([p[0] - cx[0], p[1] - cx[1]], [q[0] - cy[0], q[1] - cy[1]]);
        for r in 0..2 {
            for c in 0..2 {
                sxx[r][c] += a[r] * a[c];
                syx[r][c] += b[r] * a[c];
            }
        }
    }
    let det = sxx[0][0] * sxx[1][1] - sxx[0][1] * sxx[1][0];
    let scale = sxx[0][0] * sxx[1][1] + sxx[0][1] * sxx[1][0];
    if det.abs() <= 1e-12 * scale.abs() || !det.is_finite() || !scale.is_finite() {
        return ([[1.0, 0.0], [0.0, 1.0]], [cy[0] - cx[0], cy[1] - cx[1]]);
    }
    let inv = [
        [sxx[1][1] / det, -sxx[0][1] / det],
        [-sxx[1][0] / det, sxx[0][0] / det],
    ];
    let mut a = [[0.0; 2]; 2];
    for r in 0..2 {
        for c in 0..2 {
            a[r][c] = syx[r][0] * inv[0][c] + syx[r][1] * inv[1][c];
        }
    }
    let t = [
        cy[0] - a[0][0] * cx[0] - a[0][1] * cx[1],
        cy[1] - a[1][0] * cx[0] - a[1][1] * cx[1],
    ];
    (a, t)
}

fn apply(a: &[[f64; 2]; 2], t: &[f64; 2], p: &[f64; 2]) -> [f64; 2] {
    [
        a[0][0] * p[0] + a[0][1] * p[1] + t[0],
        a[1][0] * p[0] + a[1][1] * p[1] + t[1],
    ]
}

/// `reparams.svg` of curves: `R_i(u) - u` of every shape but the first (the reference,
/// whose parameter is kept).
fn offsets<R>(
    dir: &Path,
    reparams: &[R],
    offset: impl Fn(&R, f64) -> f64,
    n_shapes: usize,
) -> Result<()> {
    let fns: Vec<Series> = reparams
        .iter()
        .enumerate()
        .skip(1)
        .map(|(i, r)| {
            Series::new(
                format!("R_{}(u) - u", i + 1),
                (0..=200)
                    .map(|k| k as f64 / 200.0)
                    .map(|u| (u, offset(r, u)))
                    .collect(),
            )
        })
        .collect();
    let title = match n_shapes {
        0..=2 => "Optimized reparameterization of shape 2".to_string(),
        n => format!("Optimized reparameterizations of shapes 2-{n}"),
    };
    Ok(offsets_plot(&dir.join("reparams.svg"), &title, &fns)?)
}

/// `reparams.svg` of surfaces: the parameter grid of each `R_i` of shapes 2 to 5 (Fig.
/// 15(d-e)), iso-lines side by side.
fn surface_reparams(dir: &Path, result: &crate::SurfaceOptimization) -> Result<()> {
    let mut lines: Vec<Vec<[f64; 2]>> = Vec::new();
    let shown = result.reparams.len().saturating_sub(1).min(4);
    for (i, r) in result.reparams.iter().enumerate().skip(1).take(shown) {
        let off = 1.2 * (i - 1) as f64;
        for k in 0..=10 {
            let c = k as f64 / 10.0;
            lines.push(
                (0..=50)
                    .map(|j| r.eval(c, j as f64 / 50.0))
                    .map(|[x, y]| [x + off, y])
                    .collect(),
            );
            lines.push(
                (0..=50)
                    .map(|j| r.eval(j as f64 / 50.0, c))
                    .map(|[x, y]| [x + off, y])
                    .collect(),
            );
        }
    }
    let which = match shown {
        0 => "no shape but the reference".to_string(),
        1 => "shape 2".to_string(),
        k => format!("shapes 2-{}", k + 1),
    };
    Ok(curves_plot(
        &dir.join("reparams.svg"),
        &format!("Optimized reparameterizations R_i ({which}), iso-parameter lines"),
        &lines,
        None,
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_similarity_of_a_procrustes_image_is_recovered() {
        let from: Vec<Vec<f64>> = (0..7)
            .map(|k| {
                let t = k as f64;
                vec![t.cos() * (1.0 + 0.1 * t), 2.0 * t.sin()]
            })
            .collect();
        let (c, s, scale) = (0.3f64.cos(), 0.3f64.sin(), 1.7);
        let to: Vec<Vec<f64>> = from
            .iter()
            .map(|p| {
                vec![
                    scale * (c * p[0] - s * p[1]) + 4.0,
                    scale * (s * p[0] + c * p[1]) - 2.0,
                ]
            })
            .collect();
        let (a, t) = similarity(&from, &to);
        for (p, q) in from.iter().zip(&to) {
            let m = apply(&a, &t, &[p[0], p[1]]);
            assert!((m[0] - q[0]).abs() < 1e-12 && (m[1] - q[1]).abs() < 1e-12);
        }
        // Points on a line (no area): translation only, never a division by zero.
        let line = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![2.0, 0.0]];
        let moved: Vec<Vec<f64>> = line.iter().map(|p| vec![p[0] + 1.0, p[1]]).collect();
        let (a, t) = similarity(&line, &moved);
        assert_eq!(a, [[1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(t, [1.0, 0.0]);
    }

    #[test]
    fn a_large_population_is_drawn_by_an_even_choice_with_its_ends() {
        assert_eq!(chosen(3), vec![0, 1, 2]);
        let c = chosen(6376);
        assert_eq!(c.len(), MAX_DRAWN_SHAPES);
        assert_eq!((c[0], c[MAX_DRAWN_SHAPES - 1]), (0, 6375));
        assert!(c.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(counted(40), "all 40 shapes");
        assert_eq!(counted(6376), "100 of 6376 shapes");
    }
}
