//! Algorithms on a control net seen as a sequence of rows of `stride` numbers.
//!
//! A curve's rows are its control points (`stride = dim`); a surface seen along `u` has rows
//! `P_{i,*}` of `stride = nv * dim` numbers. Knot refinement, degree elevation and Bezier
//! extraction are linear in the rows, so one implementation serves curves and both
//! directions of a surface.

use crate::error::GeometryError;
use crate::knot::KnotVector;

/// Flattens points into one vector, checking that they are non-empty and of one dimension.
pub(crate) fn flatten_points(points: &[Vec<f64>]) -> Result<(usize, Vec<f64>), GeometryError> {
    let dim = points.first().map_or(0, Vec::len);
    if points.is_empty() || dim == 0 {
        return Err(GeometryError::Empty(
            "at least one control point of dimension >= 1 is needed",
        ));
    }
    let mut flat = Vec::with_capacity(points.len() * dim);
    for (index, p) in points.iter().enumerate() {
        if p.len() != dim {
            return Err(GeometryError::Ragged {
                index,
                len: p.len(),
                expected: dim,
            });
        }
        flat.extend_from_slice(p);
    }
    Ok((dim, flat))
}

/// Checks every coordinate for finiteness.
pub(crate) fn check_finite(control: &[f64], dim: usize) -> Result<(), GeometryError> {
    match control.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(GeometryError::NotFinite {
            index: k / dim,
            coordinate: k % dim,
            value: control[k],
        }),
        None => Ok(()),
    }
}

/// Checks that `knots` has `n_control + p + 1` entries.
pub(crate) fn check_count(
    knots: &KnotVector,
    n_control: usize,
    direction: &'static str,
) -> Result<(), GeometryError> {
    if knots.n_basis() != n_control {
        return Err(GeometryError::Knots {
            direction,
            source: crate::KnotError::CountMismatch {
                len: knots.knots().len(),
                n_control,
                degree: knots.degree(),
                expected: n_control + knots.degree() + 1,
            },
        });
    }
    Ok(())
}

/// Knot refinement (The NURBS Book, A5.4): inserts every value of `new_knots` once.
pub(crate) fn refine(
    knots: &KnotVector,
    stride: usize,
    control: &[f64],
    new_knots: &[f64],
) -> Result<(KnotVector, Vec<f64>), GeometryError> {
    if new_knots.is_empty() {
        return Ok((knots.clone(), control.to_vec()));
    }
    let p = knots.degree();
    let (start, end) = knots.domain();
    let mut x = new_knots.to_vec();
    for &value in &x {
        if !(value > start && value < end) {
            return Err(GeometryError::OutsideDomain { value, start, end });
        }
    }
    x.sort_by(f64::total_cmp);
    let mut i = 0;
    while i < x.len() {
        let times = x[i..].iter().take_while(|&&v| v == x[i]).count();
        if knots.multiplicity(x[i]) + times > p {
            return Err(GeometryError::TooManyInsertions {
                value: x[i],
                times,
                max: p,
            });
        }
        i += times;
    }
    let u = knots.knots();
    let n = knots.n_basis() - 1;
    let m = n + p + 1;
    let r = x.len() - 1;
    let a = knots.find_span(x[0]);
    let b = knots.find_span(x[r]) + 1;
    let mut q = vec![0.0; (n + r + 2) * stride];
    let mut ubar = vec![0.0; m + r + 2];
    let row = |k: usize| k * stride..(k + 1) * stride;
    for j in 0..=a - p {
        q[row(j)].copy_from_slice(&control[row(j)]);
    }
    for j in b - 1..=n {
        q[row(j + r + 1)].copy_from_slice(&control[row(j)]);
    }
    ubar[..=a].copy_from_slice(&u[..=a]);
    for j in b + p..=m {
        ubar[j + r + 1] = u[j];
    }
    let mut i = b + p - 1;
    let mut k = b + p + r;
    for j in (0..=r).rev() {
        while x[j] <= u[i] && i > a {
            let tmp: Vec<f64> = control[row(i - p - 1)].to_vec();
            q[row(k - p - 1)].copy_from_slice(&tmp);
            ubar[k] = u[i];
            k -= 1;
            i -= 1;
        }
        let tmp: Vec<f64> = q[row(k - p)].to_vec();
        q[row(k - p - 1)].copy_from_slice(&tmp);
        for l in 1..=p {
            let ind = k - p + l;
            let mut alfa = ubar[k + l] - x[j];
            if alfa.abs() == 0.0 {
                let tmp: Vec<f64> = q[row(ind)].to_vec();
                q[row(ind - 1)].copy_from_slice(&tmp);
            } else {
                // The NURBS Book A5.4: alfa = (Ubar[k+l] - X[j]) / (Ubar[k+l] - U[i-p+l]).
                alfa /= ubar[k + l] - u[i + l - p];
                for c in 0..stride {
                    q[(ind - 1) * stride + c] =
                        alfa * q[(ind - 1) * stride + c] + (1.0 - alfa) * q[ind * stride + c];
                }
            }
        }
        ubar[k] = x[j];
        k = k.saturating_sub(1);
    }
    let knots = KnotVector::try_new(p, ubar).map_err(|source| GeometryError::Knots {
        direction: "",
        source,
    })?;
    Ok((knots, q))
}

/// Binomial coefficient as f64.
pub(crate) fn binomial(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    let k = k.min(n - k);
    let mut r = 1.0;
    for i in 0..k {
        r = r * (n - i) as f64 / (i + 1) as f64;
    }
    r.round()
}

/// Degree elevation by `t` (The NURBS Book, A5.9): Bezier pieces are extracted one after
/// another, elevated, and the knots between them removed again, so each knot's multiplicity
/// grows by exactly `t`.
pub(crate) fn elevate(
    knots: &KnotVector,
    stride: usize,
    control: &[f64],
    t: usize,
) -> (KnotVector, Vec<f64>) {
    if t == 0 {
        return (knots.clone(), control.to_vec());
    }
    let p = knots.degree();
    let u = knots.knots();
    let n = knots.n_basis() - 1;
    let m = n + p + 1;
    let ph = p + t;
    let ph2 = ph / 2;
    // Coefficients of Bezier degree elevation.
    let mut bezalfs = vec![vec![0.0; p + 1]; ph + 1];
    bezalfs[0][0] = 1.0;
    bezalfs[ph][p] = 1.0;
    for i in 1..=ph2 {
        let inv = 1.0 / binomial(ph, i);
        for j in i.saturating_sub(t)..=p.min(i) {
            bezalfs[i][j] = inv * binomial(p, j) * binomial(t, i - j);
        }
    }
    for i in ph2 + 1..ph {
        for j in i.saturating_sub(t)..=p.min(i) {
            bezalfs[i][j] = bezalfs[ph - i][p - j];
        }
    }
    let s = stride;
    let n_breaks = knots.breakpoints().len();
    let max_out = n + 1 + (n_breaks - 1) * t + t + 1;
    let mut qw = vec![0.0; max_out * s];
    let mut uh = vec![0.0; max_out + ph + 1];
    let mut bpts = vec![0.0; (p + 1) * s];
    let mut next_bpts = vec![0.0; p.max(1) * s];
    let mut ebpts = vec![0.0; (ph + 1) * s];
    let mut alfs = vec![0.0; p.max(1)];
    let mut mh = ph;
    let mut kind = ph + 1;
    let mut r: isize = -1;
    let mut a = p;
    let mut b = p + 1;
    let mut cind = 1;
    let mut ua = u[0];
    qw[..s].copy_from_slice(&control[..s]);
    for item in uh.iter_mut().take(ph + 1) {
        *item = ua;
    }
    bpts.copy_from_slice(&control[..(p + 1) * s]);
    while b < m {
        let i0 = b;
        while b < m && u[b] == u[b + 1] {
            b += 1;
        }
        let mul = b - i0 + 1;
        mh += mul + t;
        let ub = u[b];
        let oldr = r;
        r = p as isize - mul as isize;
        let lbz = if oldr > 0 {
            ((oldr + 2) / 2) as usize
        } else {
            1
        };
        let rbz = if r > 0 {
            ph - ((r + 1) / 2) as usize
        } else {
            ph
        };
        if r > 0 {
            let numer = ub - ua;
            for k in (mul + 1..=p).rev() {
                alfs[k - mul - 1] = numer / (u[a + k] - ua);
            }
            for j in 1..=r as usize {
                let save = r as usize - j;
                let sj = mul + j;
                for k in (sj..=p).rev() {
                    let al = alfs[k - sj];
                    for c in 0..s {
                        bpts[k * s + c] = al * bpts[k * s + c] + (1.0 - al) * bpts[(k - 1) * s + c];
                    }
                }
                next_bpts[save * s..(save + 1) * s].copy_from_slice(&bpts[p * s..(p + 1) * s]);
            }
        }
        for i in lbz..=ph {
            for c in 0..s {
                ebpts[i * s + c] = 0.0;
            }
            for j in i.saturating_sub(t)..=p.min(i) {
                let f = bezalfs[i][j];
                for c in 0..s {
                    ebpts[i * s + c] += f * bpts[j * s + c];
                }
            }
        }
        if oldr > 1 {
            let mut first = kind - 2;
            let mut last = kind;
            let den = ub - ua;
            let bet = (ub - uh[kind - 1]) / den;
            for tr in 1..oldr as usize {
                let mut i = first;
                let mut j = last;
                let mut kj = j as isize - kind as isize + 1;
                while j - i > tr {
                    if i < cind {
                        let alf = (ub - uh[i]) / (ua - uh[i]);
                        for c in 0..s {
                            qw[i * s + c] = alf * qw[i * s + c] + (1.0 - alf) * qw[(i - 1) * s + c];
                        }
                    }
                    if j >= lbz {
                        let kj_u = kj as usize;
                        let w = if j - tr <= kind - ph + oldr as usize {
                            (ub - uh[j - tr]) / den
                        } else {
                            bet
                        };
                        for c in 0..s {
                            ebpts[kj_u * s + c] =
                                w * ebpts[kj_u * s + c] + (1.0 - w) * ebpts[(kj_u + 1) * s + c];
                        }
                    }
                    i += 1;
                    j -= 1;
                    kj -= 1;
                }
                first -= 1;
                last += 1;
            }
        }
        if a != p {
            for _ in 0..(ph as isize - oldr) as usize {
                uh[kind] = ua;
                kind += 1;
            }
        }
        for j in lbz..=rbz {
            qw[cind * s..(cind + 1) * s].copy_from_slice(&ebpts[j * s..(j + 1) * s]);
            cind += 1;
        }
        if b < m {
            let rr = r.max(0) as usize;
            bpts[..rr * s].copy_from_slice(&next_bpts[..rr * s]);
            for j in rr..=p {
                bpts[j * s..(j + 1) * s]
                    .copy_from_slice(&control[(b - p + j) * s..(b - p + j + 1) * s]);
            }
            a = b;
            b += 1;
            ua = ub;
        } else {
            for i in 0..=ph {
                uh[kind + i] = ub;
            }
        }
    }
    let nh = mh - ph - 1;
    uh.truncate(nh + ph + 2);
    qw.truncate((nh + 1) * s);
    let knots = KnotVector::try_new(ph, uh).expect("degree elevation keeps a valid knot vector");
    (knots, qw)
}

/// The Bezier segments of a net: `(start, end, rows)` for each non-empty span, where `rows`
/// holds the `p + 1` Bezier control rows of that span.
pub(crate) fn bezier_segments(
    knots: &KnotVector,
    stride: usize,
    control: &[f64],
) -> Vec<(f64, f64, Vec<f64>)> {
    let p = knots.degree();
    let mut insert = Vec::new();
    let breaks = knots.breakpoints();
    for &x in &breaks[1..breaks.len() - 1] {
        let mult = knots.multiplicity(x);
        insert.extend(std::iter::repeat_n(x, p.saturating_sub(mult)));
    }
    let (fine, q) = refine(knots, stride, control, &insert)
        .expect("breakpoints are interior knots below multiplicity p");
    let u = fine.knots();
    let mut out = Vec::with_capacity(breaks.len() - 1);
    for i in p..fine.n_basis() {
        if u[i] < u[i + 1] {
            out.push((
                u[i],
                u[i + 1],
                q[(i - p) * stride..(i + 1) * stride].to_vec(),
            ));
        }
    }
    out
}
