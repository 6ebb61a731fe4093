//! A smooth curve through the markers of one sample: a not-a-knot cubic
//! spline in the chord-length parameter, with its arc length.
//!
//! Where naive versions go wrong:
//! - parameterising by marker index instead of chord length makes the spline
//!   overshoot when markers are unevenly spaced (stretching, occlusion);
//! - a natural spline forces zero curvature at both ends, but a clamped arm
//!   bends most at its base: not-a-knot keeps the end curvature;
//! - the not-a-knot system is not diagonally dominant, so it is solved by
//!   tridiagonal elimination with partial pivoting (LAPACK `dgtsv`);
//! - the chord length of the markers underestimates the arc length of a bent
//!   arm: arc length is integrated along the spline (5-point Gauss-Legendre
//!   per segment) and inverted by safeguarded Newton steps.

use nalgebra::{Point3, Vector3};

use crate::KinematicsError;

/// Consecutive markers closer than this fraction of the marker polyline's
/// length count as coinciding.
pub const COINCIDE_FRACTION: f64 = 1e-6;

/// Gauss-Legendre nodes on [0, 1] and weights (5 points).
const GL_X: [f64; 5] = [
    0.046_910_077_030_668_004,
    0.230_765_344_947_158_45,
    0.5,
    0.769_234_655_052_841_6,
    0.953_089_922_969_332,
];
const GL_W: [f64; 5] = [
    0.118_463_442_528_094_54,
    0.239_314_335_249_683_23,
    0.284_444_444_444_444_45,
    0.239_314_335_249_683_23,
    0.118_463_442_528_094_54,
];

/// Checks one sample's markers (base first): at least 3, all finite, no two
/// consecutive ones closer than [`COINCIDE_FRACTION`] of the polyline length.
pub fn check_markers(points: &[Point3<f64>]) -> Result<(), KinematicsError> {
    if points.len() < 3 {
        return Err(KinematicsError::TooFewMarkers(points.len()));
    }
    if let Some(marker) = points
        .iter()
        .position(|p| !p.coords.iter().all(|v| v.is_finite()))
    {
        return Err(KinematicsError::NonFiniteMarker { marker });
    }
    let total: f64 = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    if !total.is_finite() {
        // Coordinates so large that their differences overflow.
        return Err(KinematicsError::SingularCurve);
    }
    for (i, w) in points.windows(2).enumerate() {
        let distance = (w[1] - w[0]).norm();
        if distance <= COINCIDE_FRACTION * total {
            return Err(KinematicsError::MarkersCoincide {
                first: i,
                second: i + 1,
                distance,
            });
        }
    }
    Ok(())
}

/// One cubic segment `p(tau) = a + b tau + c tau^2 + d tau^3`, `tau` in `[0, h]`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment {
    a: Vector3<f64>,
    b: Vector3<f64>,
    c: Vector3<f64>,
    d: Vector3<f64>,
    h: f64,
}

impl Segment {
    fn point(&self, t: f64) -> Vector3<f64> {
        self.a + (self.b + (self.c + self.d * t) * t) * t
    }

    fn derivative(&self, t: f64) -> Vector3<f64> {
        self.b + (self.c * 2.0 + self.d * (3.0 * t)) * t
    }

    /// Arc length from `0` to `t`.
    fn arclength(&self, t: f64) -> f64 {
        GL_X.iter()
            .zip(GL_W)
            .map(|(&x, w)| w * self.derivative(x * t).norm())
            .sum::<f64>()
            * t
    }

    /// The parameter at arc length `target` (in `[0, len]`) from the start.
    fn invert(&self, target: f64, len: f64) -> f64 {
        if target <= 0.0 {
            return 0.0;
        }
        if target >= len {
            return self.h;
        }
        let (mut lo, mut hi) = (0.0, self.h);
        let mut t = self.h * target / len;
        for _ in 0..30 {
            let g = self.arclength(t) - target;
            if g.abs() <= 1e-15 * len {
                break;
            }
            if g > 0.0 {
                hi = t;
            } else {
                lo = t;
            }
            let speed = self.derivative(t).norm();
            let mut next = t - g / speed;
            if !(next >= lo && next <= hi) {
                next = 0.5 * (lo + hi);
            }
            let done = (next - t).abs() <= 1e-14 * self.h;
            t = next;
            if done {
                break;
            }
        }
        t
    }
}

/// An interpolating cubic spline through the markers of one sample.
#[derive(Clone, Debug, PartialEq)]
pub struct MarkerCurve {
    segments: Vec<Segment>,
    /// Arc length at each knot (marker), `0` at the first.
    knot_s: Vec<f64>,
}

impl MarkerCurve {
    /// Fits the not-a-knot cubic spline (a parabola for 3 markers) through
    /// `points`, parameterised by chord length. Errors as [`check_markers`].
    pub fn fit(points: &[Point3<f64>]) -> Result<Self, KinematicsError> {
        check_markers(points)?;
        let m = points.len();
        let dx: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        let slope: Vec<Vector3<f64>> = points
            .windows(2)
            .zip(&dx)
            .map(|(w, &h)| (w[1] - w[0]) / h)
            .collect();
        let mut sub = vec![0.0; m - 1];
        let mut diag = vec![0.0; m];
        let mut sup = vec![0.0; m - 1];
        let mut rhs = vec![Vector3::zeros(); m];
        for i in 1..m - 1 {
            sub[i - 1] = dx[i];
            diag[i] = 2.0 * (dx[i - 1] + dx[i]);
            sup[i] = dx[i - 1];
            rhs[i] = (slope[i - 1] * dx[i] + slope[i] * dx[i - 1]) * 3.0;
        }
        if m == 3 {
            diag[0] = 1.0;
            sup[0] = 1.0;
            rhs[0] = slope[0] * 2.0;
            sub[1] = 1.0;
            diag[2] = 1.0;
            rhs[2] = slope[1] * 2.0;
        } else {
            let d = dx[0] + dx[1];
            diag[0] = dx[1];
            sup[0] = d;
            rhs[0] = (slope[0] * ((dx[0] + 2.0 * d) * dx[1]) + slope[1] * (dx[0] * dx[0])) / d;
            let (p, q) = (dx[m - 3], dx[m - 2]);
            let d = p + q;
            sub[m - 2] = d;
            diag[m - 1] = p;
            rhs[m - 1] = (slope[m - 3] * (q * q) + slope[m - 2] * ((2.0 * d + q) * p)) / d;
        }
        solve_tridiagonal(&mut sub, &mut diag, &mut sup, &mut rhs)?;
        let s = rhs;
        let mut segments = Vec::with_capacity(m - 1);
        let mut knot_s = Vec::with_capacity(m);
        knot_s.push(0.0);
        let mut acc = 0.0;
        for j in 0..m - 1 {
            let h = dx[j];
            let t = (s[j] + s[j + 1] - slope[j] * 2.0) / h;
            let seg = Segment {
                a: points[j].coords,
                b: s[j],
                c: (slope[j] - s[j]) / h - t,
                d: t / h,
                h,
            };
            acc += seg.arclength(h);
            knot_s.push(acc);
            segments.push(seg);
        }
        if !(acc.is_finite() && acc > 0.0) {
            return Err(KinematicsError::SingularCurve);
        }
        Ok(Self { segments, knot_s })
    }

    /// Total arc length of the curve.
    pub fn length(&self) -> f64 {
        self.knot_s.last().copied().unwrap_or(0.0)
    }

    /// Arc length at each marker, `0` at the first, [`MarkerCurve::length`] at the last.
    pub fn marker_arclengths(&self) -> &[f64] {
        &self.knot_s
    }

    /// Unit tangent at the first marker.
    pub fn start_tangent(&self) -> Vector3<f64> {
        self.segments
            .first()
            .map_or_else(Vector3::x, |s| s.b.normalize())
    }

    fn locate(&self, sigma: f64) -> (usize, f64) {
        let n = self.segments.len();
        let sigma = if sigma > 0.0 {
            sigma.min(self.length())
        } else {
            0.0
        };
        let j = self
            .knot_s
            .partition_point(|&c| c <= sigma)
            .saturating_sub(1)
            .min(n.saturating_sub(1));
        (j, sigma)
    }

    /// The point at arc length `sigma` (clamped to `[0, length]`; NaN gives the start).
    pub fn point_at_arclength(&self, sigma: f64) -> Point3<f64> {
        let (j, sigma) = self.locate(sigma);
        match self.segments.get(j) {
            Some(seg) => {
                let (s0, s1) = (self.knot_s[j], self.knot_s[j + 1]);
                Point3::from(seg.point(seg.invert(sigma - s0, s1 - s0)))
            }
            None => Point3::origin(),
        }
    }

    /// `n + 1` points equally spaced in arc length from the first marker to
    /// the last (both included exactly), appended to `out` after clearing it.
    pub fn resample_into(&self, n: usize, out: &mut Vec<Point3<f64>>) {
        out.clear();
        let (Some(first), Some(last)) = (self.segments.first(), self.segments.last()) else {
            return;
        };
        out.push(Point3::from(first.a));
        let total = self.length();
        let mut j = 0;
        for k in 1..n {
            let sigma = total * k as f64 / n as f64;
            while j + 1 < self.segments.len() && self.knot_s[j + 1] <= sigma {
                j += 1;
            }
            let seg = &self.segments[j];
            let (s0, s1) = (self.knot_s[j], self.knot_s[j + 1]);
            out.push(Point3::from(seg.point(seg.invert(sigma - s0, s1 - s0))));
        }
        if n > 0 {
            out.push(Point3::from(last.point(last.h)));
        }
    }
}

/// Solves a tridiagonal system in place by Gaussian elimination with partial
/// pivoting (LAPACK `dgtsv`). `sub[i] = A[i+1][i]`, `sup[i] = A[i][i+1]`;
/// the solution replaces `rhs`; `sub` is overwritten by the fill-in.
fn solve_tridiagonal(
    sub: &mut [f64],
    diag: &mut [f64],
    sup: &mut [f64],
    rhs: &mut [Vector3<f64>],
) -> Result<(), KinematicsError> {
    let n = diag.len();
    if n == 0 || sub.len() + 1 != n || sup.len() + 1 != n || rhs.len() != n {
        return Err(KinematicsError::SingularCurve);
    }
    for i in 0..n - 1 {
        if diag[i].abs() >= sub[i].abs() {
            if diag[i] == 0.0 {
                return Err(KinematicsError::SingularCurve);
            }
            let f = sub[i] / diag[i];
            diag[i + 1] -= f * sup[i];
            let r = rhs[i];
            rhs[i + 1] -= r * f;
            sub[i] = 0.0;
        } else {
            let f = diag[i] / sub[i];
            diag[i] = sub[i];
            let tmp = diag[i + 1];
            diag[i + 1] = sup[i] - f * tmp;
            if i + 2 < n {
                sub[i] = sup[i + 1];
                sup[i + 1] *= -f;
            } else {
                sub[i] = 0.0;
            }
            sup[i] = tmp;
            let r = rhs[i];
            rhs[i] = rhs[i + 1];
            rhs[i + 1] = r - rhs[i + 1] * f;
        }
    }
    if !(diag[n - 1] != 0.0 && diag[n - 1].is_finite()) {
        return Err(KinematicsError::SingularCurve);
    }
    rhs[n - 1] /= diag[n - 1];
    if n > 1 {
        let v = (rhs[n - 2] - rhs[n - 1] * sup[n - 2]) / diag[n - 2];
        rhs[n - 2] = v;
    }
    for i in (0..n.saturating_sub(2)).rev() {
        let v = (rhs[i] - rhs[i + 1] * sup[i] - rhs[i + 2] * sub[i]) / diag[i];
        rhs[i] = v;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn circle(r: f64, angles: &[f64]) -> Vec<Point3<f64>> {
        angles
            .iter()
            .map(|a| Point3::new(r * a.sin(), r * (1.0 - a.cos()), 0.0))
            .collect()
    }

    #[test]
    fn straight_markers_give_a_straight_curve() {
        let pts: Vec<_> = [0.0, 0.1, 0.25, 0.3, 0.4]
            .iter()
            .map(|&x| Point3::new(x, 2.0 * x, -x))
            .collect();
        let c = MarkerCurve::fit(&pts).unwrap();
        let len = 0.4 * 6f64.sqrt();
        assert_relative_eq!(c.length(), len, epsilon = 1e-14);
        let mut out = Vec::new();
        c.resample_into(8, &mut out);
        for (k, p) in out.iter().enumerate() {
            let x = 0.05 * k as f64;
            assert_relative_eq!(p.coords, Vector3::new(x, 2.0 * x, -x), epsilon = 1e-13);
        }
    }

    #[test]
    fn arc_length_of_a_circle() {
        // 9 markers on a half circle of radius 0.2: length pi r to ~1e-5.
        let angles: Vec<f64> = (0..9)
            .map(|i| i as f64 * std::f64::consts::PI / 8.0)
            .collect();
        let c = MarkerCurve::fit(&circle(0.2, &angles)).unwrap();
        assert_relative_eq!(c.length(), 0.2 * std::f64::consts::PI, max_relative = 2e-4);
        let mut out = Vec::new();
        c.resample_into(20, &mut out);
        for (k, p) in out.iter().enumerate() {
            let a = std::f64::consts::PI * k as f64 / 20.0;
            let expect = circle(0.2, &[a])[0];
            assert!((p - expect).norm() < 2e-4, "k={k} {p} {expect}");
        }
        // Resampled points are equally spaced along the curve.
        let chords: Vec<f64> = out.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        for w in chords.windows(2) {
            assert_relative_eq!(w[0], w[1], max_relative = 1e-3);
        }
    }

    #[test]
    fn three_markers_give_a_parabola_through_them() {
        let pts = vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.1, 0.01, 0.0),
            Point3::new(0.2, 0.04, 0.0),
        ];
        let c = MarkerCurve::fit(&pts).unwrap();
        for (s, p) in c.marker_arclengths().iter().zip(&pts) {
            assert_relative_eq!(c.point_at_arclength(*s).coords, p.coords, epsilon = 1e-12);
        }
        // Arc length of y = x^2 from 0 to 0.2 (exact formula), parameterised by chords:
        // close to it, not exact (the parameter is not x).
        let exact = {
            let f = |x: f64| (x * (1.0 + 4.0 * x * x).sqrt() + (2.0 * x).asinh() / 2.0) / 2.0;
            f(0.2)
        };
        assert_relative_eq!(c.length(), exact, max_relative = 1e-4);
    }

    #[test]
    fn bad_markers_are_errors() {
        let p = Point3::new(0.0, 0.0, 0.0);
        let q = Point3::new(1.0, 0.0, 0.0);
        assert_eq!(
            MarkerCurve::fit(&[p, q]),
            Err(KinematicsError::TooFewMarkers(2))
        );
        assert!(matches!(
            MarkerCurve::fit(&[p, q, q, p]),
            Err(KinematicsError::MarkersCoincide {
                first: 1,
                second: 2,
                ..
            })
        ));
        assert!(matches!(
            MarkerCurve::fit(&[p, p, p]),
            Err(KinematicsError::MarkersCoincide { first: 0, .. })
        ));
        let nan = Point3::new(f64::NAN, 0.0, 0.0);
        assert_eq!(
            MarkerCurve::fit(&[p, q, nan]),
            Err(KinematicsError::NonFiniteMarker { marker: 2 })
        );
    }

    #[test]
    fn pivoting_solver_matches_a_dense_solve() {
        // A matrix that needs pivoting: tiny first diagonal.
        let mut sub = vec![1.0, 2.0, 1.0];
        let mut diag = vec![1e-14, 1.0, 3.0, 2.0];
        let mut sup = vec![2.0, 1.0, 0.5];
        let a = nalgebra::Matrix4::new(
            1e-14, 2.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 2.0, 3.0, 0.5, 0.0, 0.0, 1.0, 2.0,
        );
        let x = [
            Vector3::new(1.0, 2.0, 3.0),
            Vector3::new(-1.0, 0.5, 0.0),
            Vector3::new(0.3, 0.2, 0.1),
            Vector3::new(2.0, -2.0, 1.0),
        ];
        let mut b: Vec<Vector3<f64>> = (0..4)
            .map(|i| (0..4).map(|j| x[j] * a[(i, j)]).sum())
            .collect();
        solve_tridiagonal(&mut sub, &mut diag, &mut sup, &mut b).unwrap();
        for (got, want) in b.iter().zip(&x) {
            assert_relative_eq!(got, want, epsilon = 1e-10);
        }
    }

    proptest! {
        #[test]
        fn spline_interpolates_and_is_c2(
            ys in proptest::collection::vec(-0.05..0.05f64, 3..12),
            zs in proptest::collection::vec(-0.05..0.05f64, 12),
        ) {
            let pts: Vec<_> = ys.iter().enumerate()
                .map(|(i, &y)| Point3::new(0.1 * i as f64, y, zs[i]))
                .collect();
            let c = MarkerCurve::fit(&pts).unwrap();
            for (seg, p) in c.segments.iter().zip(&pts[1..]) {
                prop_assert!((seg.point(seg.h) - p.coords).norm() < 1e-12);
            }
            for w in c.segments.windows(2) {
                let (l, r) = (&w[0], &w[1]);
                prop_assert!((l.derivative(l.h) - r.b).norm() < 1e-9);
                prop_assert!((l.c * 2.0 + l.d * (6.0 * l.h) - r.c * 2.0).norm() < 1e-6 * (1.0 + r.c.norm()));
            }
            for (s, p) in c.marker_arclengths().iter().zip(&pts) {
                prop_assert!((c.point_at_arclength(*s) - p).norm() < 1e-9);
            }
        }
    }
}
