//! The paper's numbers (Sec. 6.1-6.3) reproduced on the built-in examples.
//!
//! * Quarter circles (eq. 49, Fig. 3): the continuous formulations straight from the exact
//!   arcs (|C_I| = 0.1284, |C_II| = 0.1200), checked against their closed forms, and the
//!   two discrete forms on the three sampling schemes converging to Fig. 3(f)-(g).
//! * Line-bump (Fig. 9-12) and plane-bump (Fig. 6-8): sizes, analytic formulation I against
//!   Gauss quadrature, formulation II's independence of a common reparameterization.
//! * Formulation II's default Gauss count against a 40-point reference.
//!
//! Run with `--nocapture` to see every measured value (recorded in docs/examples.md).

use std::f64::consts::PI;

use faer::Mat;
use splinessm_covariance::{
    curve_covariance, default_gauss_points_ii, point_covariance, surface_covariance, Covariance,
    CovarianceOptions, CurvePopulation, Formulation, Method, Par, PointPopulation,
    SurfacePopulation,
};
use splinessm_geometry::quadrature::{gauss_legendre_on, Rule};
use splinessm_paper::*;
use splinessm_stats::{frobenius_norm, Spectrum, WeightedSamples};

// ---------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------

fn opts(formulation: Formulation, method: Method, points: Option<usize>) -> CovarianceOptions {
    CovarianceOptions {
        formulation,
        method: Some(method),
        points,
        tolerance: splinessm_covariance::DEFAULT_TOLERANCE,
        par: Par::Seq,
    }
}

/// A composite Gauss-Legendre rule: `n` points on each of `spans` equal spans of `[a, b]`.
fn composite_gauss(n: usize, spans: usize, a: f64, b: f64) -> Rule {
    let h = (b - a) / spans as f64;
    let mut rule = Rule {
        nodes: Vec::new(),
        weights: Vec::new(),
    };
    for s in 0..spans {
        let r = gauss_legendre_on(n, a + s as f64 * h, a + (s + 1) as f64 * h).unwrap();
        rule.nodes.extend(r.nodes);
        rule.weights.extend(r.weights);
    }
    rule
}

/// `|A - B|_F / |B|_F`.
fn relative_difference(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let d = Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] - b[(i, j)]);
    frobenius_norm(d.as_ref()) / frobenius_norm(b.as_ref())
}

/// `(|C|, lambda_1)` of a covariance.
fn norm_and_lambda1(c: &Covariance) -> (f64, f64) {
    let spectrum = c.spectrum(Par::Seq).unwrap();
    (c.frobenius(Par::Seq), spectrum.eigenvalues[0])
}

fn points_population(scheme: SamplingScheme, n: usize) -> PointPopulation {
    let sets = quarter_circle_points_population(scheme, n).unwrap();
    PointPopulation::try_new(sets.dim, sets.shapes, None).unwrap()
}

// ---------------------------------------------------------------------------------------
// Quarter circles (Sec. 6.1, eq. 49, Fig. 3)
// ---------------------------------------------------------------------------------------

/// Closed forms of the continuous formulations on the quarter circles. With `θ = π u / 2`
/// the mean shape is `(x, 1/2)`, `x = (1 + sin θ − cos θ) / 2`, and the mean-removed arcs
/// are `(a, c − ½), (−a, s − ½), (−a, ½ − s), (a, ½ − c)` with `a = (s + c − 1) / 2`, so
/// `|C| = (2/3) sqrt(4 A² + 2 B² + 2 D²)` with `A = <a²>`, `B = <(c − ½)²>` and
/// `D = <(c − ½)(s − ½)>`, averages over `θ` (formulation I: `dθ 2/π`; II:
/// `|J| du / ∫|J| du = (c + s)/2 dθ`).
fn quarter_circle_closed_form(formulation: Formulation) -> f64 {
    let (a, b, d) = match formulation {
        Formulation::I => (0.5 * (1.0 - 3.0 / PI), 0.75 - 2.0 / PI, 0.25 - 1.0 / PI),
        Formulation::II => (5.0 / 12.0 - PI / 8.0, 0.5 - PI / 8.0, 1.0 / 3.0 - PI / 8.0),
    };
    2.0 / 3.0 * (4.0 * a * a + 2.0 * b * b + 2.0 * d * d).sqrt()
}

/// The limit of both discrete forms under the x-coordinate scheme: with uniform `x` the
/// arcs are `(x, q), (x, r), (x, 1 − r), (x, 1 − q)`, `q = sqrt(1 − x²)`,
/// `r = sqrt(1 − (1 − x)²)`, the mean is `(x, 1/2)` (so the plain and the length-weighted
/// forms agree), and `|C| = (2√2/3) sqrt(P² + Q²)` with `P = <(q − ½)²> = 11/12 − π/4`,
/// `Q = <(q − ½)(r − ½)> = ∫ q r dx − π/4 + 1/4`; `∫ q r dx` by Gauss after `x = sin² φ`,
/// which makes the integrand smooth.
fn x_scheme_limit() -> f64 {
    let rule = composite_gauss(32, 8, 0.0, PI / 2.0);
    let qr = rule.integrate(|phi| {
        let (s, c) = phi.sin_cos();
        let x = s * s;
        2.0 * s * s * c * c * ((1.0 + x) * (2.0 - x)).sqrt()
    });
    let p = 11.0 / 12.0 - PI / 4.0;
    let q = qr - PI / 4.0 + 0.25;
    2.0 * 2f64.sqrt() / 3.0 * (p * p + q * q).sqrt()
}

/// The continuous formulations straight from eq. 49, by 64-point Gauss-Legendre on 16
/// spans of `[0, 1]`: formulation I with the quadrature weights and normalizer 1,
/// formulation II with the weights times `|Sbar'(u)|` (the mean of the exact derivatives)
/// and their sum as normalizer.
fn quarter_circle_continuous(formulation: Formulation) -> f64 {
    let rule = composite_gauss(64, 16, 0.0, 1.0);
    let s = quarter_circle_functions();
    let ds = quarter_circle_derivatives();
    let n = rule.len();
    let values = Mat::from_fn(4, 2 * n, |i, k| s[i](rule.nodes[k / 2])[k % 2]);
    let (weights, normalizer) = match formulation {
        Formulation::I => (rule.weights.clone(), 1.0),
        Formulation::II => {
            let w: Vec<f64> = rule
                .nodes
                .iter()
                .zip(&rule.weights)
                .map(|(&u, &w)| {
                    let mut mean = [0.0; 2];
                    for d in &ds {
                        let v = d(u);
                        mean[0] += 0.25 * v[0];
                        mean[1] += 0.25 * v[1];
                    }
                    w * mean[0].hypot(mean[1])
                })
                .collect();
            let total = w.iter().sum();
            (w, total)
        }
    };
    let samples = WeightedSamples::try_new(values, 2, weights, normalizer).unwrap();
    let c = samples.features().covariance(Par::Seq);
    assert_eq!((c.nrows(), c.ncols()), (4, 4), "the covariance is nS x nS");
    frobenius_norm(c.as_ref())
}

#[test]
fn quarter_circles_continuous_formulations_match_the_paper() {
    for (formulation, paper) in [(Formulation::I, 0.1284), (Formulation::II, 0.1200)] {
        let got = quarter_circle_continuous(formulation);
        let exact = quarter_circle_closed_form(formulation);
        println!("quarter circles {formulation:?}: |C| = {got:.10} (closed form {exact:.10}, paper {paper})");
        assert!(
            (got - exact).abs() < 1e-13,
            "{formulation:?}: Gauss {got} vs closed form {exact}"
        );
        assert!(
            (got - paper).abs() < 5e-5,
            "{formulation:?}: {got} is not the paper's {paper} to 4 digits"
        );
    }
}

#[test]
fn quarter_circles_lie_on_their_arcs_and_follow_their_schemes() {
    let centres = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let n = 17;
    for scheme in SamplingScheme::ALL {
        let arcs = quarter_circles(scheme, n).unwrap();
        let params = quarter_circle_parameters(scheme, n).unwrap();
        for (i, arc) in arcs.iter().enumerate() {
            assert_eq!(arc.len(), n);
            assert!(
                params[i].windows(2).all(|w| w[0] < w[1]),
                "{scheme}: u increases"
            );
            assert_eq!((params[i][0], params[i][n - 1]), (0.0, 1.0));
            let (start, end) = (arc[0], arc[n - 1]);
            for (j, p) in arc.iter().enumerate() {
                let radius = (p[0] - centres[i][0]).hypot(p[1] - centres[i][1]);
                assert!(
                    (radius - 1.0).abs() < 1e-14,
                    "{scheme} arc {i}: off the circle"
                );
                let t = j as f64 / (n - 1) as f64;
                match scheme {
                    SamplingScheme::Angle => {}
                    SamplingScheme::X => assert!((p[0] - t).abs() < 1e-14, "x uniform"),
                    SamplingScheme::Chord => {
                        // Orthogonal projection onto the chord, as a fraction of it.
                        let (cx, cy) = (end[0] - start[0], end[1] - start[1]);
                        let f =
                            ((p[0] - start[0]) * cx + (p[1] - start[1]) * cy) / (cx * cx + cy * cy);
                        assert!((f - t).abs() < 1e-14, "chord fraction {f} vs {t}");
                    }
                    SamplingScheme::ChordRadial => {
                        // The ray from the centre through the chord point at t.
                        let q = [
                            start[0] + t * (end[0] - start[0]) - centres[i][0],
                            start[1] + t * (end[1] - start[1]) - centres[i][1],
                        ];
                        let r = [p[0] - centres[i][0], p[1] - centres[i][1]];
                        assert!((q[0] * r[1] - q[1] * r[0]).abs() < 1e-14, "radial");
                    }
                }
            }
        }
    }
    assert_eq!(
        quarter_circle_points_population(SamplingScheme::Angle, 1),
        Err(ExampleError::TooFewPoints(1))
    );
}

#[test]
fn quarter_circle_discrete_forms_converge_to_figure_3() {
    let fi = quarter_circle_closed_form(Formulation::I);
    let fii = quarter_circle_closed_form(Formulation::II);
    let x = x_scheme_limit();
    // (scheme, paper plain (Fig. 3(f)), paper weighted (Fig. 3(g)), exact limits of both).
    let cases = [
        (SamplingScheme::Angle, 0.1284, 0.1200, fi, fii),
        (SamplingScheme::X, 0.1309, 0.1310, x, x),
        (SamplingScheme::Chord, 0.1200, 0.1200, fii, fii),
    ];
    for (scheme, paper_plain, paper_weighted, limit_plain, limit_weighted) in cases {
        for (formulation, paper, limit) in [
            (Formulation::I, paper_plain, limit_plain),
            (Formulation::II, paper_weighted, limit_weighted),
        ] {
            let at = |n| {
                point_covariance(&points_population(scheme, n), formulation)
                    .unwrap()
                    .frobenius(Par::Seq)
            };
            let (coarse, fine) = (at(100), at(10_000));
            println!(
                "{scheme} {formulation:?}: n=100 {coarse:.6}, n=10^4 {fine:.6}, limit {limit:.7}, paper {paper}"
            );
            assert!(
                (fine - paper).abs() < 1e-3,
                "{scheme} {formulation:?}: {fine} vs paper {paper}"
            );
            assert!(
                (fine - limit).abs() < (coarse - limit).abs(),
                "{scheme} {formulation:?}: no convergence ({coarse} -> {fine}, limit {limit})"
            );
            assert!((fine - limit).abs() < 2e-5, "{scheme} {formulation:?}");
        }
        // Fig. 3(f) and 3(g)'s limits are the paper's values to their 4 digits, but for
        // the weighted x scheme (0.13094 here, 0.1310 printed).
        assert!((limit_plain - paper_plain).abs() < 5e-5);
        if scheme != SamplingScheme::X {
            assert!((limit_weighted - paper_weighted).abs() < 5e-5);
        }
    }
}

#[test]
fn radial_chord_reading_does_not_reproduce_figure_3f() {
    // Projecting chord points radially from the arc's centre gives another correspondence
    // limit for the plain form (0.1477), far from Fig. 3(f)'s 0.1200 for chords; the
    // weighted form still tends to formulation II (the correspondence is the same on every
    // arc).
    let pop = points_population(SamplingScheme::ChordRadial, 10_000);
    let plain = point_covariance(&pop, Formulation::I)
        .unwrap()
        .frobenius(Par::Seq);
    let weighted = point_covariance(&pop, Formulation::II)
        .unwrap()
        .frobenius(Par::Seq);
    println!("chord-radial: plain {plain:.6}, weighted {weighted:.6}");
    assert!((plain - 0.1477).abs() < 1e-3);
    assert!((weighted - quarter_circle_closed_form(Formulation::II)).abs() < 1e-4);
}

#[test]
fn quarter_circle_cubics_approximate_eq_49() {
    let curves = quarter_circle_curves();
    let s = quarter_circle_functions();
    let centres = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    for (i, c) in curves.iter().enumerate() {
        assert_eq!((c.degree(), c.n_control(), c.dim()), (3, 4, 2));
        for k in 0..=100 {
            let p = c.point(k as f64 / 100.0);
            let r = (p[0] - centres[i][0]).hypot(p[1] - centres[i][1]);
            assert!((r - 1.0).abs() < 2.8e-4, "radial error {}", r - 1.0);
        }
        for u in [0.0, 1.0] {
            let (a, b) = (c.point(u), s[i](u));
            assert!((a[0] - b[0]).abs() < 1e-15 && (a[1] - b[1]).abs() < 1e-15);
        }
    }
    let pop = CurvePopulation::try_new(curves, vec![]).unwrap();
    let fi = curve_covariance(&pop, &opts(Formulation::I, Method::Analytic, None)).unwrap();
    let fii = curve_covariance(&pop, &opts(Formulation::II, Method::Gauss, Some(20))).unwrap();
    let (fi, fii) = (fi.frobenius(Par::Seq), fii.frobenius(Par::Seq));
    println!("quarter-circle cubics: |C_I| = {fi:.6}, |C_II| = {fii:.6}");
    // Formulation II sees only the geometry, which is within 2.7e-4 of the arcs; formulation
    // I also sees the cubic's parameter, which is only close to proportional to the angle.
    assert!((fii - quarter_circle_closed_form(Formulation::II)).abs() < 1e-4);
    assert!((fi - quarter_circle_closed_form(Formulation::I)).abs() < 5e-3);
}

// ---------------------------------------------------------------------------------------
// Line-bump (Sec. 6.3, Fig. 9-12) and plane-bump (Sec. 6.2, Fig. 6-8)
// ---------------------------------------------------------------------------------------

#[test]
fn line_bump_has_the_papers_sizes_and_moves_its_bump_by_a_span() {
    let curves = line_bump(PAPER_N_SHAPES).unwrap();
    assert_eq!(curves.len(), 4);
    for c in &curves {
        assert_eq!((c.degree(), c.n_control(), c.dim()), (2, 12, 2));
        assert_eq!(c.knots().breakpoints().len(), 11, "10 uniform spans");
        assert_eq!(c.point(0.0), vec![0.0, 0.0]);
        assert_eq!(c.point(1.0), vec![60.0, 0.0]);
    }
    // The flat part is x = 60 u, and each bump is the previous one moved by one span.
    for k in 1..4 {
        for j in 0..=90 {
            let u = j as f64 / 100.0;
            let (a, b) = (curves[k].point(u + 0.1), curves[k - 1].point(u));
            assert!((a[0] - 60.0 * (u + 0.1)).abs() < 1e-12);
            assert!((a[1] - b[1]).abs() < 1e-12, "shape {k} at u = {u}");
        }
    }
    let top = curves[0].point(0.35);
    assert!((top[1] - 14.0).abs() < 1e-12, "bump height");
    assert_eq!(line_bump(0), Err(ExampleError::NoShapes));
    // Other population sizes spread the bump over the same travel.
    let six = line_bump(6).unwrap();
    assert_eq!(six.len(), 6);
    assert_eq!(six[0], curves[0]);
    assert_eq!(six[5], curves[3]);
}

#[test]
fn plane_bump_has_the_papers_sizes_and_moves_its_bump_along_u() {
    let surfaces = plane_bump(PAPER_N_SHAPES).unwrap();
    assert_eq!(surfaces.len(), 4);
    for s in &surfaces {
        assert_eq!((s.degree(), s.n_control(), s.dim()), ((2, 2), (11, 11), 3));
        assert_eq!(s.knots_u().breakpoints().len(), 10, "9 uniform spans");
        assert_eq!(s.point(1.0, 1.0), vec![110.0, 110.0, 0.0]);
    }
    let span = 1.0 / 9.0;
    for k in 1..4 {
        for a in 0..=20 {
            for b in 0..=20 {
                let (u, v) = (a as f64 * (1.0 - span) / 20.0, b as f64 / 20.0);
                let (p, q) = (surfaces[k].point(u + span, v), surfaces[k - 1].point(u, v));
                assert!((p[0] - 110.0 * (u + span)).abs() < 1e-10);
                assert!((p[1] - q[1]).abs() < 1e-10 && (p[2] - q[2]).abs() < 1e-10);
            }
        }
    }
    let top = surfaces[0].point(3.0 * span, 0.5);
    assert!((top[2] - 16.2).abs() < 1e-12, "bump height");
}

#[test]
fn line_bump_reparams_are_those_of_figure_10b() {
    let r = line_bump_reparams();
    for j in 1..100 {
        let u = j as f64 / 100.0;
        let (a, da) = r.ra.eval_with_derivative(u);
        let (b, db) = r.rb.eval_with_derivative(u);
        assert!(
            a < u && u - a <= 0.05 + 1e-15,
            "Ra slightly below the identity"
        );
        assert!(b > u, "Rb above the identity");
        assert!(da > 0.0 && db > 0.0);
    }
    assert!((r.ra.eval(0.5) - 0.45).abs() < 1e-15);
    assert!((r.rb.eval(0.5) - 0.835).abs() < 1e-15);
}

#[test]
fn line_bump_formulation_i_analytic_equals_gauss() {
    let curves = line_bump(4).unwrap();
    let r = line_bump_reparams();
    for (name, reparam) in [("identity", None), ("Ra", Some(r.ra)), ("Rb", Some(r.rb))] {
        let pop = CurvePopulation::try_new(curves.clone(), vec![reparam; 4]).unwrap();
        let analytic = curve_covariance(&pop, &opts(Formulation::I, Method::Analytic, None))
            .unwrap()
            .matrix(Par::Seq);
        for points in [None, Some(20)] {
            let gauss = curve_covariance(&pop, &opts(Formulation::I, Method::Gauss, points))
                .unwrap()
                .matrix(Par::Seq);
            let d = relative_difference(&gauss, &analytic);
            assert!(d < 1e-12, "{name}, Gauss {points:?}: {d:e}");
        }
    }
}

#[test]
fn plane_bump_formulation_i_analytic_equals_gauss() {
    let pop = SurfacePopulation::try_new(plane_bump(4).unwrap(), vec![]).unwrap();
    let analytic = surface_covariance(&pop, &opts(Formulation::I, Method::Analytic, None))
        .unwrap()
        .matrix(Par::Seq);
    for points in [None, Some(3), Some(20)] {
        let gauss = surface_covariance(&pop, &opts(Formulation::I, Method::Gauss, points))
            .unwrap()
            .matrix(Par::Seq);
        let d = relative_difference(&gauss, &analytic);
        assert!(d < 1e-12, "Gauss {points:?}: {d:e}");
    }
}

/// The values recorded in docs/examples.md, checked to 1e-4 relative.
fn assert_recorded(what: &str, got: f64, recorded: f64) {
    assert!(
        ((got - recorded) / recorded).abs() < 1e-4,
        "{what}: {got} is not the recorded {recorded} (update docs/examples.md)"
    );
}

#[test]
fn line_bump_values_and_formulation_ii_under_reparameterization() {
    let curves = line_bump(4).unwrap();
    let r = line_bump_reparams();
    let fii_opts = opts(Formulation::II, Method::Gauss, Some(20));
    let base = CurvePopulation::try_new(curves.clone(), vec![]).unwrap();
    let fi0 = curve_covariance(&base, &opts(Formulation::I, Method::Analytic, None)).unwrap();
    let fii0 = curve_covariance(&base, &fii_opts).unwrap();
    let recorded = [
        ("identity", 18.3821, 17.8690),
        ("Ra", 18.1496, 17.6441),
        ("Rb", 11.3525, 11.0400),
    ];
    let (n, l) = norm_and_lambda1(&fii0);
    println!("line-bump FII (Gauss 20): |C| = {n:.4}, lambda1 = {l:.4} (paper 19.27, 18.57)");
    assert_recorded("line-bump |C_II|", n, 19.3166);
    assert_recorded("line-bump lambda1 II", l, 18.8226);
    for ((name, rec_norm, rec_l1), reparam) in recorded.iter().zip([None, Some(r.ra), Some(r.rb)]) {
        let pop = CurvePopulation::try_new(curves.clone(), vec![reparam; 4]).unwrap();
        let fi = curve_covariance(&pop, &opts(Formulation::I, Method::Analytic, None)).unwrap();
        let fii = curve_covariance(&pop, &fii_opts).unwrap();
        let (n, l) = norm_and_lambda1(&fi);
        println!("line-bump FI analytic, {name}: |C| = {n:.4}, lambda1 = {l:.4}");
        assert_recorded("line-bump |C_I|", n, *rec_norm);
        assert_recorded("line-bump lambda1 I", l, *rec_l1);
        // Formulation II does not see a reparameterization shared by all shapes (Fig. 11(b)).
        let d = relative_difference(&fii.matrix(Par::Seq), &fii0.matrix(Par::Seq));
        println!("line-bump FII, {name} vs identity: relative difference {d:.2e}");
        assert!(d < 1e-10, "{name}: formulation II changed by {d:e}");
        // Formulation I does (Fig. 11(a)).
        if *name != "identity" {
            let d = relative_difference(&fi.matrix(Par::Seq), &fi0.matrix(Par::Seq));
            assert!(d > 1e-3, "{name}: formulation I should change, {d:e}");
        }
    }
}

#[test]
fn plane_bump_values() {
    let pop = SurfacePopulation::try_new(plane_bump(4).unwrap(), vec![]).unwrap();
    let fi = surface_covariance(&pop, &opts(Formulation::I, Method::Analytic, None)).unwrap();
    let fii = surface_covariance(&pop, &opts(Formulation::II, Method::Gauss, Some(20))).unwrap();
    let (ni, li) = norm_and_lambda1(&fi);
    let (nii, lii) = norm_and_lambda1(&fii);
    println!("plane-bump FI analytic: |C| = {ni:.4}, lambda1 = {li:.4} (paper 8.154, 8.027)");
    println!("plane-bump FII Gauss 20: |C| = {nii:.4}, lambda1 = {lii:.4} (paper 8.45, 8.32)");
    assert_recorded("plane-bump |C_I|", ni, 8.1668);
    assert_recorded("plane-bump lambda1 I", li, 8.0195);
    assert_recorded("plane-bump |C_II|", nii, 8.4491);
    assert_recorded("plane-bump lambda1 II", lii, 8.2958);
    // The spectrum through the small matrix agrees with the features road (eq. 9).
    let small = Spectrum::of_matrix(fi.matrix(Par::Seq).as_ref()).unwrap();
    assert!((small.eigenvalues[0] - li).abs() < 1e-12 * li);
}

// ---------------------------------------------------------------------------------------
// Formulation II's default Gauss count
// ---------------------------------------------------------------------------------------

/// Relative Frobenius distance of formulation II with `points` Gauss points per span (None:
/// the default) from the 40-point reference.
fn fii_curve_error(pop: &CurvePopulation, points: Option<usize>) -> f64 {
    let reference = curve_covariance(pop, &opts(Formulation::II, Method::Gauss, Some(40)))
        .unwrap()
        .matrix(Par::Seq);
    let c = curve_covariance(pop, &opts(Formulation::II, Method::Gauss, points)).unwrap();
    relative_difference(&c.matrix(Par::Seq), &reference)
}

fn fii_surface_error(pop: &SurfacePopulation, points: Option<usize>) -> f64 {
    let reference = surface_covariance(pop, &opts(Formulation::II, Method::Gauss, Some(40)))
        .unwrap()
        .matrix(Par::Seq);
    let c = surface_covariance(pop, &opts(Formulation::II, Method::Gauss, points)).unwrap();
    relative_difference(&c.matrix(Par::Seq), &reference)
}

#[test]
fn formulation_ii_default_reaches_1e_10() {
    let r = line_bump_reparams();
    let curves = line_bump(4).unwrap();
    let mut cases: Vec<(String, usize, CurvePopulation)> = vec![
        (
            "line-bump".into(),
            default_gauss_points_ii(2, 1),
            CurvePopulation::try_new(curves.clone(), vec![]).unwrap(),
        ),
        (
            "line-bump, Ra".into(),
            default_gauss_points_ii(2, 2),
            CurvePopulation::try_new(curves.clone(), vec![Some(r.ra); 4]).unwrap(),
        ),
        (
            "line-bump, Rb".into(),
            default_gauss_points_ii(2, 2),
            CurvePopulation::try_new(curves, vec![Some(r.rb); 4]).unwrap(),
        ),
    ];
    cases.push((
        "quarter-circle cubics".into(),
        default_gauss_points_ii(3, 1),
        CurvePopulation::try_new(quarter_circle_curves(), vec![]).unwrap(),
    ));
    // The smallest count that reaches 1e-10, for the record.
    let least = |error: &dyn Fn(usize) -> f64| (1..=40).find(|&n| error(n) < 1e-10).unwrap();
    let mut worst: f64 = 0.0;
    for (name, n, pop) in &cases {
        let e = fii_curve_error(pop, None);
        let m = least(&|k| fii_curve_error(pop, Some(k)));
        println!(
            "FII default rule (the fixed one has {n} points/span) vs 40, {name}: {e:.2e}; 1e-10 from {m} fixed points ({:.2e})",
            fii_curve_error(pop, Some(m))
        );
        worst = worst.max(e);
    }
    let pop = SurfacePopulation::try_new(plane_bump(4).unwrap(), vec![]).unwrap();
    let n = default_gauss_points_ii(2, 1);
    let e = fii_surface_error(&pop, None);
    let m = least(&|k| fii_surface_error(&pop, Some(k)));
    println!(
        "FII default rule (the fixed one has {n} points/span) vs 40, plane-bump: {e:.2e}; 1e-10 from {m} fixed points ({:.2e})",
        fii_surface_error(&pop, Some(m))
    );
    worst = worst.max(e);
    assert!(worst < 1e-10, "the default reaches only {worst:e}");
}
