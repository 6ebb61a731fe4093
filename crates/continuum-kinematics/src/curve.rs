//! A smooth curve through the markers of one sample: an interpolating cubic
//! spline in the chord-length parameter, with its arc length. End
//! conditions: not-a-knot, a given start tangent (clamped base) or zero
//! curvature at the end (natural tip), see [`MarkerCurve::fit_with`].
//!
//! Where naive versions go wrong:
//! - parameterising by marker index instead of chord length makes the spline
//!   overshoot when markers are unevenly spaced (stretching, occlusion);
//! - a natural spline at both ends forces zero curvature at the base, where a
//!   clamped arm bends most: the base gets its tangent (or not-a-knot), only
//!   the tip, which carries no bending moment, is natural;
//! - the not-a-knot system is not diagonally dominant, so it is solved by
//!   tridiagonal elimination with partial pivoting (LAPACK `dgtsv`);
//! - the chord length of the markers underestimates the arc length of a bent
//!   arm: arc length is integrated along the spline (on 4 sub-intervals per
//!   segment, 3-point Gauss-Legendre each) and
//!   inverted on the cubic Hermite interpolant of that table (arc length and
//!   speed at the sub-interval ends).

use nalgebra::{Point3, Vector3};

use crate::KinematicsError;

/// Consecutive markers closer than this fraction of the marker polyline's
/// length count as coinciding.
pub const COINCIDE_FRACTION: f64 = 1e-6;

/// Gauss-Legendre nodes on [0, 1] and weights (5 points), for tests.
#[cfg(test)]
const GL_X: [f64; 5] = [
    0.046_910_077_030_668_004,
    0.230_765_344_947_158_45,
    0.5,
    0.769_234_655_052_841_6,
    0.953_089_922_969_332,
];
#[cfg(test)]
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

/// Sub-intervals per segment of the arc-length table.
const SUB: usize = 4;

/// Gauss-Legendre nodes on [0, 1] and weights (3 points), per sub-interval.
const GL3_X: [f64; 3] = [0.112_701_665_379_258_31, 0.5, 0.887_298_334_620_741_7];
const GL3_W: [f64; 3] = [
    0.277_777_777_777_777_8,
    0.444_444_444_444_444_4,
    0.277_777_777_777_777_8,
];

/// One cubic segment `p(tau) = a + b tau + c tau^2 + d tau^3`, `tau` in `[0, h]`,
/// with its arc length `s` and speed `v` at `SUB + 1` equally spaced parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment {
    a: Vector3<f64>,
    b: Vector3<f64>,
    c: Vector3<f64>,
    d: Vector3<f64>,
    h: f64,
    s: [f64; SUB + 1],
    v: [f64; SUB + 1],
}

impl Segment {
    fn new(a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>, d: Vector3<f64>, h: f64) -> Self {
        let mut seg = Self {
            a,
            b,
            c,
            d,
            h,
            s: [0.0; SUB + 1],
            v: [0.0; SUB + 1],
        };
        let dt = h / SUB as f64;
        seg.v[0] = seg.derivative(0.0).norm();
        for q in 0..SUB {
            let t0 = dt * q as f64;
            let part: f64 = GL3_X
                .iter()
                .zip(GL3_W)
                .map(|(&x, w)| w * seg.derivative(t0 + x * dt).norm())
                .sum();
            seg.s[q + 1] = seg.s[q] + part * dt;
            seg.v[q + 1] = seg.derivative(t0 + dt).norm();
        }
        seg
    }

    fn point(&self, t: f64) -> Vector3<f64> {
        self.a + (self.b + (self.c + self.d * t) * t) * t
    }

    fn derivative(&self, t: f64) -> Vector3<f64> {
        self.b + (self.c * 2.0 + self.d * (3.0 * t)) * t
    }

    /// Arc length of the whole segment.
    fn length(&self) -> f64 {
        self.s[SUB]
    }

    /// Arc length from `0` to `t` by 5-point Gauss-Legendre (a check of the table).
    #[cfg(test)]
    fn arclength(&self, t: f64) -> f64 {
        GL_X.iter()
            .zip(GL_W)
            .map(|(&x, w)| w * self.derivative(x * t).norm())
            .sum::<f64>()
            * t
    }

    /// The parameter at arc length `target` from the segment's start: the
    /// sub-interval from the table, then two Newton steps on the cubic
    /// Hermite interpolant of arc length (values and speeds at both ends).
    /// The interpolation error is a few 1e-6 of the segment's length for
    /// bends of 0.5 rad per segment (markers 5 cm apart on a 10 cm radius),
    /// and falls with the fourth power of the bend.
    fn invert(&self, target: f64) -> f64 {
        if target <= 0.0 {
            return 0.0;
        }
        if target >= self.length() {
            return self.h;
        }
        let q = self.s[1..SUB].partition_point(|&x| x <= target);
        let (s0, s1, v0, v1) = (self.s[q], self.s[q + 1], self.v[q], self.v[q + 1]);
        let dt = self.h / SUB as f64;
        let ds = s1 - s0;
        if ds.is_nan() || ds <= 0.0 {
            return dt * q as f64;
        }
        // s(x) = s0 + v0 x + c2 x^2 + c3 x^3 on x in [0, dt].
        let c2 = (3.0 * ds / dt - 2.0 * v0 - v1) / dt;
        let c3 = (v0 + v1 - 2.0 * ds / dt) / (dt * dt);
        let r = target - s0;
        let mut x = dt * r / ds;
        for _ in 0..2 {
            let g = (v0 + (c2 + c3 * x) * x) * x - r;
            let dg = v0 + (2.0 * c2 + 3.0 * c3 * x) * x;
            if dg.is_nan() || dg <= 0.0 {
                break;
            }
            x = (x - g / dg).clamp(0.0, dt);
        }
        let t0 = dt * q as f64;
        t0 + x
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
        Self::fit_impl(points, None, false)
    }

    /// As [`MarkerCurve::fit`], with a choice of end conditions: `start_tangent`
    /// gives the curve's direction at the first marker (a clamped base: the
    /// derivative `t / |t|` in the chord-length parameter) instead of
    /// not-a-knot; `natural_end` makes the curvature vanish at the last
    /// marker (a tip loaded by a force alone carries no bending moment)
    /// instead of not-a-knot. A zero or non-finite tangent counts as none.
    pub fn fit_with(
        points: &[Point3<f64>],
        start_tangent: Option<&Vector3<f64>>,
        natural_end: bool,
    ) -> Result<Self, KinematicsError> {
        let start = start_tangent.and_then(|t| {
            let norm = t.norm();
            (norm.is_finite() && norm > 0.0).then(|| t / norm)
        });
        Self::fit_impl(points, start, natural_end)
    }

    fn fit_impl(
        points: &[Point3<f64>],
        start: Option<Vector3<f64>>,
        natural_end: bool,
    ) -> Result<Self, KinematicsError> {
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
        let both_free = start.is_none() && !natural_end;
        if both_free && m == 3 {
            // Not-a-knot at both ends of 3 points: the parabola through them.
            diag[0] = 1.0;
            sup[0] = 1.0;
            rhs[0] = slope[0] * 2.0;
            sub[1] = 1.0;
            diag[2] = 1.0;
            rhs[2] = slope[1] * 2.0;
        } else {
            if let Some(t) = start {
                diag[0] = 1.0;
                sup[0] = 0.0;
                rhs[0] = t;
            } else {
                let d = dx[0] + dx[1];
                diag[0] = dx[1];
                sup[0] = d;
                rhs[0] = (slope[0] * ((dx[0] + 2.0 * d) * dx[1]) + slope[1] * (dx[0] * dx[0])) / d;
            }
            if natural_end {
                // p'' = 0 at the last marker: s_{m-2} + 2 s_{m-1} = 3 slope.
                sub[m - 2] = 1.0;
                diag[m - 1] = 2.0;
                rhs[m - 1] = slope[m - 2] * 3.0;
            } else {
                let (p, q) = (dx[m - 3], dx[m - 2]);
                let d = p + q;
                sub[m - 2] = d;
                diag[m - 1] = p;
                rhs[m - 1] = (slope[m - 3] * (q * q) + slope[m - 2] * ((2.0 * d + q) * p)) / d;
            }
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
            let seg = Segment::new(points[j].coords, s[j], (slope[j] - s[j]) / h - t, t / h, h);
            acc += seg.length();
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
            Some(seg) => Point3::from(seg.point(seg.invert(sigma - self.knot_s[j]))),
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
            out.push(Point3::from(seg.point(seg.invert(sigma - self.knot_s[j]))));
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
    fn arc_length_table_inverts_accurately() {
        let pts: Vec<_> = (0..6)
            .map(|i| {
                let a = 0.5 * i as f64;
                Point3::new(
                    0.1 * a.sin() + 0.02 * a,
                    0.1 * (1.0 - a.cos()),
                    0.01 * a * a,
                )
            })
            .collect();
        let c = MarkerCurve::fit(&pts).unwrap();
        for seg in &c.segments {
            // Reference: composite 5-point Gauss-Legendre on 64 pieces.
            let fine = |t: f64| -> f64 {
                (0..64)
                    .map(|k| {
                        let (a, w) = (t * k as f64 / 64.0, t / 64.0);
                        GL_X.iter()
                            .zip(GL_W)
                            .map(|(&x, gw)| gw * seg.derivative(a + x * w).norm())
                            .sum::<f64>()
                            * w
                    })
                    .sum()
            };
            let e = (seg.length() - fine(seg.h)).abs() / seg.length();
            assert!(e < 1e-10, "table length error {e}");
            assert!((seg.arclength(seg.h) - fine(seg.h)).abs() < 1e-9 * seg.length());
            for k in 1..20 {
                let r = seg.length() * k as f64 / 20.0;
                let t = seg.invert(r);
                let rel = (fine(t) - r).abs() / seg.length();
                assert!(rel < 5e-6, "relative error {rel}");
            }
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
    fn clamped_start_follows_the_given_tangent() {
        let pts = circle(0.2, &[0.0, 0.3, 0.6, 0.9]);
        let free = MarkerCurve::fit(&pts).unwrap();
        let clamped =
            MarkerCurve::fit_with(&pts, Some(&Vector3::new(2.0, 0.0, 0.0)), false).unwrap();
        assert_relative_eq!(clamped.start_tangent(), Vector3::x(), epsilon = 1e-15);
        assert!((free.start_tangent() - Vector3::x()).norm() > 1e-5);
        // Both interpolate; the clamped one is closer to the circle near the start.
        let exact = circle(0.2, &[0.15])[0];
        let s = 0.2 * 0.15;
        let ef = (free.point_at_arclength(s) - exact).norm();
        let ec = (clamped.point_at_arclength(s) - exact).norm();
        assert!(ec < ef, "clamped {ec} vs free {ef}");
        let three = MarkerCurve::fit_with(&pts[..3], Some(&Vector3::x()), false).unwrap();
        for (s, p) in three.marker_arclengths().iter().zip(&pts) {
            assert_relative_eq!(
                three.point_at_arclength(*s).coords,
                p.coords,
                epsilon = 1e-12
            );
        }
    }

    #[test]
    fn natural_end_has_zero_curvature_at_the_tip() {
        let pts = circle(0.2, &[0.0, 0.3, 0.6, 0.9, 1.2]);
        for m in [3, 5] {
            for start in [None, Some(Vector3::x())] {
                let c = MarkerCurve::fit_with(&pts[..m], start.as_ref(), true).unwrap();
                let last = c.segments.last().unwrap();
                let acc = last.c * 2.0 + last.d * (6.0 * last.h);
                assert!(acc.norm() < 1e-9, "{acc}");
                for (s, p) in c.marker_arclengths().iter().zip(&pts) {
                    assert_relative_eq!(c.point_at_arclength(*s).coords, p.coords, epsilon = 1e-12);
                }
            }
        }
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
