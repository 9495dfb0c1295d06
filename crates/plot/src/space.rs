//! Shapes in space, drawn in 3-D with plotters' projection: surfaces as wireframes of
//! their sampled grids, curves as polylines, landmarks as dots.

use std::path::Path;

use plotters::prelude::*;

use crate::colormap::{color_bar, of_index};
use crate::data::{range, tick};
use crate::error::PlotError;
use crate::svg::{write_svg, Area};

/// A sampled shape in space: `nu x nv` points, row by row (`points[i * nv + j]` at the
/// `i`-th `u` and `j`-th `v`). A curve is a mesh with `nv = 1`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Points along `u`.
    pub nu: usize,
    /// Points along `v` (1 for a curve).
    pub nv: usize,
    /// The `nu * nv` points.
    pub points: Vec<[f64; 3]>,
}

impl Mesh {
    /// The iso-parameter lines: the `nv` lines along `u` and, for a surface, the `nu`
    /// lines along `v`. A mesh whose size does not match its points draws nothing.
    fn lines(&self) -> Vec<Vec<(f64, f64, f64)>> {
        if self.nu * self.nv != self.points.len() || self.nu == 0 {
            return Vec::new();
        }
        let at = |i: usize, j: usize| {
            let p = self.points[i * self.nv + j];
            (p[0], p[1], p[2])
        };
        let mut out: Vec<Vec<(f64, f64, f64)>> = (0..self.nv)
            .map(|j| (0..self.nu).map(|i| at(i, j)).collect())
            .collect();
        if self.nv > 1 {
            out.extend((0..self.nu).map(|i| (0..self.nv).map(|j| at(i, j)).collect()));
        }
        // A line through a point that is not finite is dropped whole: plotters would
        // project it to nonsense.
        out.retain(|l| {
            l.iter()
                .all(|p| p.0.is_finite() && p.1.is_finite() && p.2.is_finite())
        });
        out
    }
}

/// One mode of variation of a shape model in space.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModeMeshes {
    /// The mode's number, from 1.
    pub mode: usize,
    /// Its fraction of the total variance (0 to 1).
    pub explained: f64,
    /// `mean - k sqrt(lambda) phi`.
    pub minus: Mesh,
    /// The mean shape.
    pub mean: Mesh,
    /// `mean + k sqrt(lambda) phi`.
    pub plus: Mesh,
}

/// Cube of equal scales holding every finite point of `points`: the same extent on the
/// three axes, centred on the data, so that the shapes are not distorted.
pub(crate) fn cube<'p>(points: impl Iterator<Item = &'p [f64; 3]> + Clone) -> [(f64, f64); 3] {
    let r: Vec<(f64, f64)> = (0..3)
        .map(|k| range(points.clone().map(|p| p[k]), false, 0.0))
        .collect();
    let half = r
        .iter()
        .map(|(a, b)| 0.5 * (b - a))
        .fold(0.0_f64, f64::max)
        .max(f64::MIN_POSITIVE)
        * 1.05;
    let c = |k: usize| 0.5 * (r[k].0 + r[k].1);
    [0, 1, 2].map(|k| (c(k) - half, c(k) + half))
}

/// Draws into `area` a 3-D panel titled `title` over the cube `ranges`: each mesh of
/// `meshes` as a wireframe in its style, named in a legend when its name is not empty, and
/// `dots` (position, colour) over them.
pub(crate) fn space_panel(
    area: &Area<'_>,
    title: &str,
    ranges: [(f64, f64); 3],
    meshes: &[(&Mesh, ShapeStyle, String)],
    dots: &[([f64; 3], RGBColor)],
) -> Result<(), String> {
    let e = |err: DrawingAreaErrorKind<_>| err.to_string();
    let [(x0, x1), (y0, y1), (z0, z1)] = ranges;
    // plotters' 3-D charts put their second axis upwards: the shapes' z is drawn up.
    let mut ctx = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .build_cartesian_3d(x0..x1, z0..z1, y0..y1)
        .map_err(e)?;
    ctx.with_projection(|mut p| {
        p.yaw = 0.65;
        p.pitch = 0.35;
        p.scale = 0.85;
        p.into_matrix()
    });
    ctx.configure_axes()
        .light_grid_style(RGBColor(235, 235, 235))
        .max_light_lines(3)
        .label_style(("sans-serif", 11))
        .x_formatter(&|v| tick(*v))
        .y_formatter(&|v| tick(*v))
        .z_formatter(&|v| tick(*v))
        .draw()
        .map_err(e)?;
    let mut named = false;
    for (mesh, style, name) in meshes {
        let style = *style;
        for (k, line) in mesh.lines().into_iter().enumerate() {
            let drawn = ctx
                .draw_series(LineSeries::new(
                    line.into_iter().map(|(x, y, z)| (x, z, y)),
                    style,
                ))
                .map_err(e)?;
            if k == 0 && !name.is_empty() {
                named = true;
                drawn
                    .label(name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
        }
    }
    let finite = |p: &[f64; 3]| p.iter().all(|v| v.is_finite());
    ctx.draw_series(
        dots.iter()
            .filter(|(p, _)| finite(p))
            .map(|(p, c)| Circle::new((p[0], p[2], p[1]), 3, c.filled())),
    )
    .map_err(e)?;
    if named {
        ctx.configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

/// The correspondence of a population in space: every shape of `shapes` drawn as a light
/// grey wireframe (the caller has aligned them), and the landmarks of `landmarks[i]` (those
/// of shape `i`, in their order) as dots coloured by index on a sequential scale, with a
/// colour bar. Corresponding landmarks share a colour. Into the SVG file `path`.
///
/// ```
/// use splinessm_plot::{landmarks_space_plot, Mesh};
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("landmarks.svg");
/// let grid = |h: f64| Mesh {
///     nu: 3,
///     nv: 3,
///     points: (0..9).map(|k| [(k / 3) as f64, (k % 3) as f64, h]).collect(),
/// };
/// let landmarks = vec![grid(0.0).points, grid(0.5).points];
/// landmarks_space_plot(&path, "two grids", &[grid(0.0), grid(0.5)], &landmarks).unwrap();
/// let svg = std::fs::read_to_string(&path).unwrap();
/// assert_eq!(svg.matches("<circle").count(), 18);
/// ```
///
/// # Errors
/// [`PlotError`] when the file cannot be written.
pub fn landmarks_space_plot(
    path: &Path,
    title: &str,
    shapes: &[Mesh],
    landmarks: &[Vec<[f64; 3]>],
) -> Result<(), PlotError> {
    const SIZE: (u32, u32) = (800, 700);
    const STRIP: u32 = 48;
    let ranges = cube(
        shapes
            .iter()
            .flat_map(|m| m.points.iter())
            .chain(landmarks.iter().flatten()),
    );
    let n = landmarks.iter().map(Vec::len).max().unwrap_or(0);
    let grey = RGBColor(110, 110, 110).mix(0.35).stroke_width(1);
    let meshes: Vec<(&Mesh, ShapeStyle, String)> =
        shapes.iter().map(|m| (m, grey, String::new())).collect();
    let dots: Vec<([f64; 3], RGBColor)> = landmarks
        .iter()
        .flat_map(|set| set.iter().enumerate().map(|(j, p)| (*p, of_index(j, n))))
        .collect();
    write_svg(path, (SIZE.0, SIZE.1 + STRIP), |root| {
        let e = |err: DrawingAreaErrorKind<_>| err.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (top, strip) = root.split_vertically(SIZE.1);
        space_panel(&top, title, ranges, &meshes, &dots)?;
        if n > 0 {
            color_bar(&strip, (60, 4), 360, "landmark index", "1", &n.to_string())?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mesh_has_its_iso_lines_and_a_curve_one_line() {
        let grid = Mesh {
            nu: 2,
            nv: 3,
            points: (0..6).map(|k| [k as f64, 0.0, 0.0]).collect(),
        };
        let lines = grid.lines();
        assert_eq!(lines.len(), 3 + 2);
        assert!(lines[..3].iter().all(|l| l.len() == 2));
        assert!(lines[3..].iter().all(|l| l.len() == 3));
        let curve = Mesh {
            nu: 4,
            nv: 1,
            points: vec![[0.0; 3]; 4],
        };
        assert_eq!(curve.lines().len(), 1);
        let wrong = Mesh {
            nu: 4,
            nv: 4,
            points: vec![[0.0; 3]; 3],
        };
        assert!(wrong.lines().is_empty());
        let nan = Mesh {
            nu: 2,
            nv: 1,
            points: vec![[0.0; 3], [f64::NAN, 0.0, 0.0]],
        };
        assert!(nan.lines().is_empty());
    }

    #[test]
    fn the_cube_has_equal_sides_and_holds_the_points() {
        let pts = [[0.0, 0.0, 0.0], [4.0, 1.0, 0.1], [f64::NAN, 9.0, 9.0]];
        let c = cube(pts.iter());
        let sides: Vec<f64> = c.iter().map(|(a, b)| b - a).collect();
        assert!((sides[0] - sides[1]).abs() < 1e-12 && (sides[1] - sides[2]).abs() < 1e-12);
        for p in &pts[..2] {
            for k in 0..3 {
                assert!(c[k].0 <= p[k] && p[k] <= c[k].1);
            }
        }
    }
}
