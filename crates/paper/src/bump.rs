//! The bump benchmarks of the paper: the line-bump curves of Fig. 9 (Sec. 6.3) with the
//! reparameterizations `Ra`, `Rb` of Fig. 10(b), and the plane-bump surfaces of Fig. 6
//! (Sec. 6.2).
//!
//! The paper gives the degrees, the control point counts, the number of shapes and that
//! only the bump's position along `u` differs between the shapes; the coordinates are ours
//! (documented on [`LineBumpDesign`] and [`PlaneBumpDesign`]). Both designs put the control
//! points of the flat part at the Greville abscissae of uniform clamped knots, scaled to
//! the length of the line (side of the plane), so that the flat part is parameterized
//! linearly (`x = L u`), and raise a block of control points for the bump. Moving the block
//! by one control point moves the bump by one knot span, `L / spans`, as an exact
//! translation (all the basis functions involved are translates of one another).

use splinessm_geometry::{BSplineCurve, BSplineSurface, CurveReparam, KnotVector};

use crate::ExampleError;

/// The box profile of a bump made of `top` raised control points: 1 on `[0, top − 1]`,
/// linear ramps to 0 over one control point spacing on either side, 0 beyond. At integer
/// arguments it raises exactly `top` consecutive control points.
fn box_profile(t: f64, top: usize) -> f64 {
    (t + 1.0).min(top as f64 - t).clamp(0.0, 1.0)
}

/// The bump offset (in control points) of shape `k` of `n`: `0, ..., travel` evenly, or
/// the middle of the travel for a single shape.
fn offset(k: usize, n: usize, travel: f64) -> f64 {
    if n == 1 {
        0.5 * travel
    } else {
        travel * k as f64 / (n - 1) as f64
    }
}

/// The details of a line-bump population (Fig. 9): quadratic B-splines in the plane on
/// uniform clamped knots, a straight line from `(0, 0)` to `(length, 0)` with a box bump of
/// height `height` made of `top` raised control points, whose first raised control point
/// is `first + s_k` with `s_k` running evenly from 0 to `travel` over the shapes.
///
/// The defaults ([`LineBumpDesign::PAPER`]) follow Sec. 6.3: degree 2, 12 control points
/// (10 knot spans of length 0.1), a line from `x = 0` to `x = 60` (control points at
/// `x = 0, 3, 9, 15, ..., 57, 60`, 6 apart), a bump of height 14 made of 3 raised control
/// points (a flat top one span wide and a ramp one span wide on either side: 18 units wide
/// in all), first raised control point 3, 4, 5, 6 for the four shapes: the bump moves right
/// by 6 (one knot span) from shape to shape, centred at `x = 21, 27, 33, 39`. The paper
/// gives no coordinates; these were chosen (a tall, narrow bump, "the bump feature further
/// highlighted") so that the covariance norms come out near Fig. 11-12's
/// (`|C_II| = 19.32` against the paper's 19.27).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineBumpDesign {
    /// Degree `p` (2 in the paper).
    pub degree: usize,
    /// Number of control points (12 in the paper).
    pub n_control: usize,
    /// Length of the line along `x`.
    pub length: f64,
    /// Height of the bump along `y`.
    pub height: f64,
    /// Number of raised control points.
    pub top: usize,
    /// Index of the first raised control point of the first shape.
    pub first: usize,
    /// How many control points the bump moves from the first shape to the last (integer
    /// values keep every shape an exact translate of the first; fractional positions ramp
    /// the edge control points linearly).
    pub travel: f64,
}

impl LineBumpDesign {
    /// The line-bump of Fig. 9 as documented on [`LineBumpDesign`].
    pub const PAPER: LineBumpDesign = LineBumpDesign {
        degree: 2,
        n_control: 12,
        length: 60.0,
        height: 14.0,
        top: 3,
        first: 3,
        travel: 3.0,
    };

    /// The `n_shapes` curves of the design (shape `k` has its bump offset by
    /// `travel k / (n_shapes − 1)` control points; a single shape has it offset by half
    /// the travel).
    ///
    /// ```
    /// use splinessm_paper::{ExampleError, LineBumpDesign};
    /// let curves = LineBumpDesign::PAPER.build(4).unwrap();
    /// // Flat ends at y = 0 from x = 0 to 60; shape 0's raised points are 3, 4, 5.
    /// assert_eq!(curves[0].control_point(0), &[0.0, 0.0]);
    /// assert_eq!(curves[3].control_point(11), &[60.0, 0.0]);
    /// assert_eq!(curves[0].control_point(4)[1], 14.0);
    /// // The bump of shape 3 has moved by 3 control points.
    /// assert_eq!(curves[3].control_point(7)[1], 14.0);
    /// assert_eq!(curves[3].control_point(4)[1], 0.0);
    /// // A bump moving off the end of the line does not fit.
    /// let far = LineBumpDesign { travel: 9.0, ..LineBumpDesign::PAPER };
    /// assert!(matches!(far.build(4), Err(ExampleError::Design(_))));
    /// ```
    ///
    /// # Errors
    /// [`ExampleError::NoShapes`] for `n_shapes = 0`, [`ExampleError::Design`] when the
    /// bump does not fit between the ends of the line or the degree does not fit the
    /// control point count.
    pub fn build(&self, n_shapes: usize) -> Result<Vec<BSplineCurve>, ExampleError> {
        if n_shapes == 0 {
            return Err(ExampleError::NoShapes);
        }
        let last_raised = self.first as f64 + self.travel + self.top as f64;
        if self.first < 1 || self.top == 0 || last_raised > (self.n_control - 1) as f64 {
            return Err(ExampleError::Design(format!(
                "a bump of {} control points starting at {} and moving by {} does not fit {} control points with flat ends",
                self.top, self.first, self.travel, self.n_control
            )));
        }
        // Sized before the starts are allocated.
        crate::check_size(n_shapes, 2 * self.n_control, "shapes")?;
        let starts: Vec<f64> = (0..n_shapes)
            .map(|k| self.first as f64 + offset(k, n_shapes, self.travel))
            .collect();
        self.build_at(&starts)
    }

    /// One curve per entry of `starts`: the shape whose first raised control point sits at
    /// `starts[k]` (a fractional start ramps the two edge control points linearly, see
    /// [`LineBumpDesign::travel`]); `first` and `travel` are not used. A start of 1 puts
    /// the bump's rising ramp on the first control point (the bump touches the start of
    /// the line), `n_control - 1 - top` its falling ramp on the last one.
    ///
    /// ```
    /// use splinessm_paper::LineBumpDesign;
    /// let d = LineBumpDesign::PAPER;
    /// let c = d.build_at(&[1.0, 8.0]).unwrap();
    /// assert_eq!(c[0].control_point(1)[1], 14.0);
    /// assert_eq!(c[1].control_point(10)[1], 14.0);
    /// assert!(d.build_at(&[0.5]).is_err());
    /// ```
    ///
    /// # Errors
    /// [`ExampleError::NoShapes`] for no starts, [`ExampleError::Design`] for a start
    /// outside `[1, n_control - 1 - top]` (or not finite), or a degree that does not fit
    /// the control point count.
    pub fn build_at(&self, starts: &[f64]) -> Result<Vec<BSplineCurve>, ExampleError> {
        if starts.is_empty() {
            return Err(ExampleError::NoShapes);
        }
        let last = self.n_control as f64 - 1.0 - self.top as f64;
        if let Some((k, s)) = starts
            .iter()
            .enumerate()
            .find(|(_, s)| !(1.0..=last).contains(*s))
        {
            return Err(ExampleError::Design(format!(
                "shape {k}: a bump of {} control points starting at {s} does not fit {} \
                 control points with flat ends (starts run from 1 to {last})",
                self.top, self.n_control
            )));
        }
        crate::check_size(starts.len(), 2 * self.n_control, "shapes")?;
        let knots = KnotVector::uniform(self.degree, self.n_control)
            .map_err(|e| ExampleError::Design(e.to_string()))?;
        let xs = knots.greville();
        starts
            .iter()
            .map(|&s| {
                let pts: Vec<Vec<f64>> = xs
                    .iter()
                    .enumerate()
                    .map(|(i, &x)| {
                        vec![
                            self.length * x,
                            self.height * box_profile(i as f64 - s, self.top),
                        ]
                    })
                    .collect();
                Ok(BSplineCurve::try_new(knots.clone(), &pts)?)
            })
            .collect()
    }
}

impl Default for LineBumpDesign {
    fn default() -> Self {
        Self::PAPER
    }
}

/// The line-bump training set of Fig. 9 (Sec. 6.3): `n_shapes` quadratic B-spline curves
/// (the paper uses 4) of 12 control points on uniform knots, a line from `x = 0` to
/// `x = 60` with a bump of height 14 whose horizontal position moves by one knot span (6)
/// from shape to shape; see [`LineBumpDesign::PAPER`] for every number.
///
/// ```
/// let curves = splinessm_paper::line_bump(4).unwrap();
/// assert_eq!(curves.len(), 4);
/// assert_eq!((curves[0].degree(), curves[0].n_control()), (2, 12));
/// ```
///
/// # Errors
/// [`ExampleError::NoShapes`] for `n_shapes = 0`.
pub fn line_bump(n_shapes: usize) -> Result<Vec<BSplineCurve>, ExampleError> {
    LineBumpDesign::PAPER.build(n_shapes)
}

/// The reparameterizations of Fig. 10(b), applied to every line-bump shape in Fig. 10(c)-(d)
/// and 11-12.
#[derive(Debug, Clone, PartialEq)]
pub struct LineBumpReparams {
    /// `Ra`: below the identity by a little (`Ra(u) < u` inside, at most 0.05 lower, at
    /// `u = 1/2`), so that uniform parameters are slightly squeezed toward `u = 0`.
    /// Quadratic, uniform knots `[0, 0, 0, 0.5, 1, 1, 1]`, coefficients
    /// `[0, 0.2, 0.7, 1]` (the identity's are `[0, 0.25, 0.75, 1]`); `Ra'` runs linearly
    /// over `[0.8, 1, 1.2]` on the knots `0, 0.5, 1`.
    pub ra: CurveReparam,
    /// `Rb`: far above the identity (`Rb(u) > u` inside, `Rb(1/2) = 0.835`), so that
    /// uniform parameters are severely squeezed toward `u = 1`. Quadratic, the same knots,
    /// coefficients `[0, 0.7, 0.97, 1]`; `Rb'` runs linearly over `[2.8, 0.54, 0.12]` on
    /// the knots `0, 0.5, 1`.
    pub rb: CurveReparam,
}

/// The reparameterizations `Ra` and `Rb` of Fig. 10(b) (see [`LineBumpReparams`]), both
/// strictly increasing maps of `[0, 1]` onto itself (eq. 31-32).
///
/// ```
/// let r = splinessm_paper::line_bump_reparams();
/// assert!((r.ra.eval(0.5) - 0.45).abs() < 1e-15);
/// assert!((r.rb.eval(0.5) - 0.835).abs() < 1e-15);
/// let (_, slope) = r.rb.eval_with_derivative(0.0);
/// assert!((slope - 2.8).abs() < 1e-14);
/// assert_eq!((r.ra.eval(0.0), r.ra.eval(1.0)), (0.0, 1.0));
/// ```
pub fn line_bump_reparams() -> LineBumpReparams {
    let knots = KnotVector::uniform(2, 4).expect("valid knots");
    let make = |b: Vec<f64>| CurveReparam::try_new(knots.clone(), b).expect("increasing");
    LineBumpReparams {
        ra: make(vec![0.0, 0.2, 0.7, 1.0]),
        rb: make(vec![0.0, 0.7, 0.97, 1.0]),
    }
}

/// The details of a plane-bump population (Fig. 6): bi-quadratic B-spline surfaces in 3-D
/// on uniform clamped knots, the square `[0, side]^2` in the plane `z = 0` with a box bump
/// of height `height` made of `top_u x top_v` raised control points, whose first raised
/// row along `u` is `first_u + s_k` (`s_k` running evenly from 0 to `travel` over the
/// shapes) and along `v` is `first_v` for every shape.
///
/// The defaults ([`PlaneBumpDesign::PAPER`]) follow Sec. 6.2: degrees (2, 2), 11 x 11
/// control points (9 knot spans of length 1/9 per direction) at the Greville abscissae
/// times `side` (`0, side/18, 3 side/18, ..., side`); see the constant for the bump.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneBumpDesign {
    /// Degree in both directions (2 in the paper).
    pub degree: usize,
    /// Control points per direction (11 in the paper).
    pub n_control: usize,
    /// Side of the square plane.
    pub side: f64,
    /// Height of the bump along `z`.
    pub height: f64,
    /// Raised control points along `u`.
    pub top_u: usize,
    /// Raised control points along `v`.
    pub top_v: usize,
    /// First raised control point along `u` of the first shape.
    pub first_u: usize,
    /// First raised control point along `v`.
    pub first_v: usize,
    /// How many control points the bump moves along `u` from the first shape to the last.
    pub travel: f64,
}

impl PlaneBumpDesign {
    /// The plane-bump of Fig. 6: the square `[0, 110]^2` of the plane `z = 0` with a bump
    /// of height 16.2 made of 4 x 3 raised control points (rows 2-5 along `u` for the first
    /// shape, columns 4-6 along `v`): a flat top 2 x 1 knot spans wide with ramps one span
    /// wide around it. The bump moves along `u` by one row (one knot span, 110/9) from
    /// shape to shape: its centre is at `u = 3/9, 4/9, 5/9, 6/9` (`x = 36.7, 48.9, 61.1,
    /// 73.3`) and `v = 1/2` (`y = 55`). The paper gives no coordinates; the bump's size and
    /// height and the side were chosen to bring the covariance near Fig. 7-8's values
    /// (`|C_I| = 8.167`, `λ1 = 8.020`, `|C_II| = 8.449`, `λ1 = 8.296` against the paper's
    /// 8.154, 8.027, 8.45, 8.32).
    pub const PAPER: PlaneBumpDesign = PlaneBumpDesign {
        degree: 2,
        n_control: 11,
        side: 110.0,
        height: 16.2,
        top_u: 4,
        top_v: 3,
        first_u: 2,
        first_v: 4,
        travel: 3.0,
    };

    /// The `n_shapes` surfaces of the design.
    ///
    /// ```
    /// use splinessm_paper::PlaneBumpDesign;
    /// let small = PlaneBumpDesign { n_control: 7, top_u: 2, top_v: 2, first_u: 1, first_v: 2, travel: 2.0, ..PlaneBumpDesign::PAPER };
    /// let surfaces = small.build(3).unwrap();
    /// assert_eq!((surfaces.len(), surfaces[0].n_control()), (3, (7, 7)));
    /// // The corners stay on the plane z = 0 of the square [0, 110]^2.
    /// assert_eq!(surfaces[2].control_point(6, 6), &[110.0, 110.0, 0.0]);
    /// // Shape 0's bump starts at row 1, shape 2's at row 1 + 2.
    /// assert_eq!(surfaces[0].control_point(1, 2)[2], 16.2);
    /// assert_eq!(surfaces[2].control_point(1, 2)[2], 0.0);
    /// assert_eq!(surfaces[2].control_point(3, 2)[2], 16.2);
    /// ```
    ///
    /// # Errors
    /// [`ExampleError::NoShapes`] for `n_shapes = 0`, [`ExampleError::Design`] when the bump
    /// does not fit inside the plane.
    pub fn build(&self, n_shapes: usize) -> Result<Vec<BSplineSurface>, ExampleError> {
        if n_shapes == 0 {
            return Err(ExampleError::NoShapes);
        }
        let last = (self.n_control - 1) as f64;
        let fits_u =
            self.first_u >= 1 && self.first_u as f64 + self.travel + self.top_u as f64 <= last;
        let fits_v = self.first_v >= 1 && self.first_v + self.top_v < self.n_control;
        if self.top_u == 0 || self.top_v == 0 || !fits_u || !fits_v {
            return Err(ExampleError::Design(format!(
                "a bump of {} x {} control points at ({}, {}) moving by {} does not fit a {} x {} net with flat borders",
                self.top_u, self.top_v, self.first_u, self.first_v, self.travel, self.n_control, self.n_control
            )));
        }
        crate::check_size(n_shapes, 3 * self.n_control * self.n_control, "shapes")?;
        let knots = KnotVector::uniform(self.degree, self.n_control)
            .map_err(|e| ExampleError::Design(e.to_string()))?;
        let g = knots.greville();
        (0..n_shapes)
            .map(|k| {
                let s = self.first_u as f64 + offset(k, n_shapes, self.travel);
                let net: Vec<Vec<Vec<f64>>> = g
                    .iter()
                    .enumerate()
                    .map(|(i, &x)| {
                        let zu = box_profile(i as f64 - s, self.top_u);
                        g.iter()
                            .enumerate()
                            .map(|(j, &y)| {
                                let zv = box_profile(j as f64 - self.first_v as f64, self.top_v);
                                vec![self.side * x, self.side * y, self.height * zu * zv]
                            })
                            .collect()
                    })
                    .collect();
                Ok(BSplineSurface::try_new(knots.clone(), knots.clone(), &net)?)
            })
            .collect()
    }
}

impl Default for PlaneBumpDesign {
    fn default() -> Self {
        Self::PAPER
    }
}

/// The plane-bump training set of Fig. 6 (Sec. 6.2): `n_shapes` bi-quadratic B-spline
/// surfaces (the paper uses 4) of 11 x 11 control points in 3-D on uniform knots, a plane
/// with a bump whose position along `u` moves by one knot span from shape to shape; see
/// [`PlaneBumpDesign::PAPER`] for every number.
///
/// ```
/// let surfaces = splinessm_paper::plane_bump(4).unwrap();
/// assert_eq!(surfaces.len(), 4);
/// assert_eq!((surfaces[0].degree(), surfaces[0].n_control()), ((2, 2), (11, 11)));
/// ```
///
/// # Errors
/// [`ExampleError::NoShapes`] for `n_shapes = 0`.
pub fn plane_bump(n_shapes: usize) -> Result<Vec<BSplineSurface>, ExampleError> {
    PlaneBumpDesign::PAPER.build(n_shapes)
}
