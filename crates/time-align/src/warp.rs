//! Smooth monotone maps of [0, 1] onto [0, 1]: time warps.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::AlignError;

/// The demo's own times whose aligned times summarise a warp: its 25, 50
/// and 75 % points.
pub const QUARTILES: [f64; 3] = [0.25, 0.5, 0.75];

/// Ends of a warp may be off by this much from 0 and 1 before they are an
/// error (they are then set to 0 and 1 exactly).
pub const END_TOL: f64 = 1e-9;

/// A strictly increasing, continuously differentiable map of [0, 1] onto
/// [0, 1] with w(0) = 0 and w(1) = 1: the monotone cubic Hermite interpolant
/// (PCHIP, Fritsch and Carlson 1980, with the end slopes of SciPy's
/// `PchipInterpolator`) through knots (x_k, y_k), both strictly increasing.
///
/// Used as "own time -> aligned time" of one series. Between knots it is a
/// cubic with no overshoot, so it stays monotone; its slope is continuous, so
/// a series resampled on it has no velocity jumps at the knots.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "Knots", into = "Knots"))]
pub struct Warp {
    x: Vec<f64>,
    y: Vec<f64>,
    slope: Vec<f64>,
}

/// The serialised form of a [`Warp`]: its knots (validated on read).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Knots {
    /// Own times, strictly increasing from 0 to 1.
    pub x: Vec<f64>,
    /// Aligned times, strictly increasing from 0 to 1.
    pub y: Vec<f64>,
}

impl TryFrom<Knots> for Warp {
    type Error = AlignError;
    fn try_from(k: Knots) -> Result<Self, AlignError> {
        Warp::from_knots(k.x, k.y)
    }
}

impl From<Warp> for Knots {
    fn from(w: Warp) -> Self {
        Knots { x: w.x, y: w.y }
    }
}

fn check_knots(name: &str, v: &mut [f64]) -> Result<(), AlignError> {
    let bad = |m: String| Err(AlignError::InvalidWarp(m));
    if v.len() < 2 {
        return bad(format!(
            "{name}: at least two knots (0 and 1) needed, got {}",
            v.len()
        ));
    }
    if let Some(p) = v.iter().position(|t| !t.is_finite()) {
        return bad(format!("{name}[{p}] = {} is not finite", v[p]));
    }
    let last = v.len() - 1;
    if v[0].abs() > END_TOL || (v[last] - 1.0).abs() > END_TOL {
        return bad(format!(
            "{name} must run from 0 to 1 (got {} to {})",
            v[0], v[last]
        ));
    }
    v[0] = 0.0;
    v[last] = 1.0;
    if let Some(k) = (1..v.len()).find(|&k| v[k] <= v[k - 1]) {
        return bad(format!(
            "{name} must be strictly increasing: {name}[{}] = {} >= {name}[{k}] = {}",
            k - 1,
            v[k - 1],
            v[k]
        ));
    }
    Ok(())
}

/// Fritsch-Carlson slopes (SciPy's PCHIP: weighted harmonic mean inside,
/// shape-preserving three-point formula at the ends).
fn pchip_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|p| p[1] - p[0]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
    if n == 2 {
        return vec![delta[0]; 2];
    }
    let mut m = vec![0.0; n];
    for k in 1..n - 1 {
        let (d0, d1) = (delta[k - 1], delta[k]);
        if d0 > 0.0 && d1 > 0.0 {
            let w1 = 2.0 * h[k] + h[k - 1];
            let w2 = h[k] + 2.0 * h[k - 1];
            m[k] = (w1 + w2) / (w1 / d0 + w2 / d1);
        }
    }
    let end = |h0: f64, h1: f64, d0: f64, d1: f64| {
        let s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
        if s <= 0.0 {
            0.0
        } else if s > 3.0 * d0 {
            3.0 * d0
        } else {
            s
        }
    };
    m[0] = end(h[0], h[1], delta[0], delta[1]);
    m[n - 1] = end(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    m
}

impl Warp {
    /// The identity w(t) = t.
    pub fn identity() -> Self {
        Self {
            x: vec![0.0, 1.0],
            y: vec![0.0, 1.0],
            slope: vec![1.0, 1.0],
        }
    }

    /// The PCHIP warp through knots (x_k, y_k). Both must be finite and
    /// strictly increasing from 0 to 1 (ends within [`END_TOL`]).
    pub fn from_knots(mut x: Vec<f64>, mut y: Vec<f64>) -> Result<Self, AlignError> {
        if x.len() != y.len() {
            return Err(AlignError::InvalidWarp(format!(
                "{} x knots but {} y knots",
                x.len(),
                y.len()
            )));
        }
        check_knots("x", &mut x)?;
        check_knots("y", &mut y)?;
        let slope = pchip_slopes(&x, &y);
        Ok(Self { x, y, slope })
    }

    /// The warp through landmark pairs: the series' own landmark times
    /// `own` land on the aligned times `aligned` (both strictly increasing
    /// inside (0, 1)); the ends 0 and 1 are kept. Smooth (C1) between and
    /// through the landmarks. No landmarks gives the identity.
    pub fn through_landmarks(own: &[f64], aligned: &[f64]) -> Result<Self, AlignError> {
        if own.len() != aligned.len() {
            return Err(AlignError::InvalidWarp(format!(
                "{} own landmark times but {} aligned ones",
                own.len(),
                aligned.len()
            )));
        }
        for (name, v) in [("own landmark", own), ("aligned landmark", aligned)] {
            if let Some(&t) = v
                .iter()
                .find(|t| !(t.is_finite() && **t > 0.0 && **t < 1.0))
            {
                return Err(AlignError::InvalidWarp(format!(
                    "{name} time {t} is not inside (0, 1)"
                )));
            }
        }
        let x = std::iter::once(0.0)
            .chain(own.iter().copied())
            .chain([1.0])
            .collect();
        let y = std::iter::once(0.0)
            .chain(aligned.iter().copied())
            .chain([1.0])
            .collect();
        Self::from_knots(x, y)
    }

    /// A warp through (x_k, f_k) for a non-decreasing f with f(0) = 0 and
    /// f(1) = 1 (within [`END_TOL`]) at strictly increasing own times x_k
    /// from 0 to 1. Values are made non-decreasing by a running maximum (a
    /// no-op on exact input) and strictly increasing by blending with the
    /// identity by a weight of 1e-6.
    pub(crate) fn through_samples(x: Vec<f64>, values: &[f64]) -> Result<Self, AlignError> {
        const BLEND: f64 = 1e-6;
        let mut y: Vec<f64> = Vec::with_capacity(values.len());
        let mut running = f64::NEG_INFINITY;
        for (&xk, &v) in x.iter().zip(values) {
            running = running.max(v);
            y.push((1.0 - BLEND) * running + BLEND * xk);
        }
        Self::from_knots(x, y)
    }

    /// The PCHIP warp through (x_k, y_k), both non-decreasing from 0 to 1:
    /// knots whose x or y repeats the previous one (within 1e-12) are
    /// dropped, so nearly flat or nearly vertical pieces stay valid.
    pub(crate) fn through_increasing(x: Vec<f64>, y: Vec<f64>) -> Result<Self, AlignError> {
        let (mut kx, mut ky) = (Vec::with_capacity(x.len()), Vec::with_capacity(y.len()));
        for (a, b) in x.into_iter().zip(y) {
            match (kx.last(), ky.last()) {
                (Some(&pa), Some(&pb)) if a <= pa + 1e-12 || b <= pb + 1e-12 => {}
                _ => {
                    kx.push(a);
                    ky.push(b);
                }
            }
        }
        if let (Some(xl), Some(yl)) = (kx.last_mut(), ky.last_mut()) {
            // Keep the end (1, 1) even if the previous knot sat within 1e-12.
            if *xl < 1.0 - END_TOL || *yl < 1.0 - END_TOL {
                kx.push(1.0);
                ky.push(1.0);
            } else {
                *xl = 1.0;
                *yl = 1.0;
            }
        }
        Self::from_knots(kx, ky)
    }

    /// The smooth warp of a DTW path (from [`crate::dtw`]) between a series
    /// of length n (own time i / (n - 1)) and one of length m (aligned time
    /// j / (m - 1)), not the raw staircase:
    ///
    /// 1. for each i, the mean aligned time j / (m - 1) of the path's cells in
    ///    row i (0 at i = 0 and 1 at i = n - 1, where the path is pinned);
    /// 2. Gaussian smoothing along own time with standard deviation
    ///    `smoothing.sigma`, mirrored by point reflection at both ends (which
    ///    keeps the ends and monotonicity);
    /// 3. the PCHIP warp through `smoothing.knots` evenly spaced own times.
    ///
    /// A series of one sample gives the identity. Errors on a path that is
    /// not a monotone, continuous path from (0, 0) to (n - 1, m - 1).
    pub fn from_path(
        path: &[(usize, usize)],
        n: usize,
        m: usize,
        smoothing: &PathSmoothing,
    ) -> Result<Self, AlignError> {
        smoothing.check()?;
        check_path(path, n, m)?;
        if n < 2 || m < 2 {
            return Ok(Self::identity());
        }
        let mut sum = vec![0.0; n];
        let mut count = vec![0usize; n];
        for &(i, j) in path {
            sum[i] += j as f64 / (m - 1) as f64;
            count[i] += 1;
        }
        let mut g: Vec<f64> = sum.iter().zip(&count).map(|(s, &c)| s / c as f64).collect();
        g[0] = 0.0;
        g[n - 1] = 1.0;
        let smooth = crate::Series::new(g, 1)?.smoothed(smoothing.sigma)?;
        let knots = smoothing.knots;
        let x: Vec<f64> = (0..knots).map(|k| k as f64 / (knots - 1) as f64).collect();
        let mut v = [0.0];
        let values: Vec<f64> = x
            .iter()
            .map(|&t| {
                smooth.interpolate_into(t, &mut v);
                v[0]
            })
            .collect();
        Self::through_samples(x, &values)
    }

    /// Own times of the knots.
    pub fn knots_x(&self) -> &[f64] {
        &self.x
    }

    /// Aligned times of the knots.
    pub fn knots_y(&self) -> &[f64] {
        &self.y
    }

    fn segment(v: &[f64], t: f64) -> usize {
        // Largest k with v[k] <= t, at most len - 2.
        v.partition_point(|&a| a <= t)
            .saturating_sub(1)
            .min(v.len() - 2)
    }

    fn hermite(&self, k: usize, t: f64) -> (f64, f64) {
        let h = self.x[k + 1] - self.x[k];
        let s = (t - self.x[k]) / h;
        let (y0, y1) = (self.y[k], self.y[k + 1]);
        let (m0, m1) = (self.slope[k] * h, self.slope[k + 1] * h);
        let s2 = s * s;
        let s3 = s2 * s;
        let v = (2.0 * s3 - 3.0 * s2 + 1.0) * y0
            + (s3 - 2.0 * s2 + s) * m0
            + (-2.0 * s3 + 3.0 * s2) * y1
            + (s3 - s2) * m1;
        let dv = ((6.0 * s2 - 6.0 * s) * y0
            + (3.0 * s2 - 4.0 * s + 1.0) * m0
            + (-6.0 * s2 + 6.0 * s) * y1
            + (3.0 * s2 - 2.0 * s) * m1)
            / h;
        (v, dv)
    }

    /// w(t) for t clamped to [0, 1] (no validation: NaN gives NaN).
    pub(crate) fn eval_unchecked(&self, t: f64) -> f64 {
        let t = t.clamp(0.0, 1.0);
        self.hermite(Self::segment(&self.x, t), t).0.clamp(0.0, 1.0)
    }

    /// w(t): the aligned time of own time t in [0, 1].
    pub fn eval(&self, t: f64) -> Result<f64, AlignError> {
        crate::series::check_unit("t", t)?;
        Ok(self.eval_unchecked(t))
    }

    /// w'(t), the warp's slope at own time t in [0, 1].
    pub fn derivative(&self, t: f64) -> Result<f64, AlignError> {
        crate::series::check_unit("t", t)?;
        Ok(self.hermite(Self::segment(&self.x, t), t).1)
    }

    /// w⁻¹(u) for u clamped to [0, 1]: bisection safeguarded Newton on the
    /// cubic of the segment holding u, to 1e-15.
    pub(crate) fn inverse_unchecked(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let k = Self::segment(&self.y, u);
        let (mut lo, mut hi) = (self.x[k], self.x[k + 1]);
        let mut t = lo + (hi - lo) * (u - self.y[k]) / (self.y[k + 1] - self.y[k]);
        for _ in 0..100 {
            let (v, dv) = self.hermite(k, t);
            let f = v - u;
            if f.abs() <= 1e-15 {
                break;
            }
            if f > 0.0 {
                hi = t;
            } else {
                lo = t;
            }
            let newton = t - f / dv;
            t = if dv > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= 1e-16 {
                break;
            }
        }
        t.clamp(0.0, 1.0)
    }

    /// w⁻¹(u): the own time that lands on aligned time u in [0, 1].
    pub fn inverse(&self, u: f64) -> Result<f64, AlignError> {
        crate::series::check_unit("u", u)?;
        Ok(self.inverse_unchecked(u))
    }

    /// Where the given own times land: w(t) for each t in [0, 1].
    pub fn landing(&self, times: &[f64]) -> Result<Vec<f64>, AlignError> {
        times.iter().map(|&t| self.eval(t)).collect()
    }

    /// Where the own 25, 50 and 75 % points land ([`QUARTILES`]).
    pub fn quartiles(&self) -> [f64; 3] {
        QUARTILES.map(|t| self.eval_unchecked(t))
    }

    /// The composition `outer ∘ self` (first this warp, then `outer`): the
    /// PCHIP warp through `n_knots` (>= 2) evenly spaced own times and the
    /// knots of `self`, where it equals the composition exactly.
    pub fn then(&self, outer: &Warp, n_knots: usize) -> Result<Warp, AlignError> {
        let n = n_knots.max(2);
        let mut x: Vec<f64> = (0..n).map(|k| k as f64 / (n - 1) as f64).collect();
        x.extend_from_slice(&self.x);
        x.sort_by(f64::total_cmp);
        x.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        let v: Vec<f64> = x
            .iter()
            .map(|&t| outer.eval_unchecked(self.eval_unchecked(t)))
            .collect();
        Warp::through_samples(x, &v)
    }
}

/// How [`Warp::from_path`] smooths a DTW path.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct PathSmoothing {
    /// Standard deviation of the Gaussian smoothing, in normalised own time
    /// (>= 0; 0 = no smoothing).
    pub sigma: f64,
    /// Number of evenly spaced knots of the warp (>= 2).
    pub knots: usize,
}

impl Default for PathSmoothing {
    /// sigma 0.08, 11 knots (one every 10 % of the series): smooth enough
    /// that a surface smoother fitted on the warped times keeps its fit
    /// (docs/time-align.md; sigma 0.02 with 41 knots cost 5-10 mm).
    fn default() -> Self {
        Self {
            sigma: 0.08,
            knots: 11,
        }
    }
}

impl PathSmoothing {
    fn check(&self) -> Result<(), AlignError> {
        if !(self.sigma.is_finite() && self.sigma >= 0.0) {
            return Err(AlignError::InvalidParameter {
                name: "sigma",
                value: self.sigma,
                expected: "finite and >= 0 (normalised time)",
            });
        }
        if self.knots < 2 {
            return Err(AlignError::InvalidParameter {
                name: "knots",
                value: self.knots as f64,
                expected: "at least 2",
            });
        }
        Ok(())
    }
}

fn check_path(path: &[(usize, usize)], n: usize, m: usize) -> Result<(), AlignError> {
    let bad = |m: String| Err(AlignError::InvalidWarp(format!("DTW path: {m}")));
    if n == 0 || m == 0 {
        return bad(format!("series lengths must be >= 1 (got {n} and {m})"));
    }
    if path.first() != Some(&(0, 0)) || path.last() != Some(&(n - 1, m - 1)) {
        return bad(format!("must run from (0, 0) to ({}, {})", n - 1, m - 1));
    }
    for (k, p) in path.windows(2).enumerate() {
        let (di, dj) = (p[1].0.wrapping_sub(p[0].0), p[1].1.wrapping_sub(p[0].1));
        if !matches!((di, dj), (1, 0) | (0, 1) | (1, 1)) {
            return bad(format!(
                "step {k} from {:?} to {:?} is not (1, 0), (0, 1) or (1, 1)",
                p[0], p[1]
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_and_two_knots_are_linear() {
        let w = Warp::identity();
        for t in [0.0, 0.3, 1.0] {
            assert_eq!(w.eval(t).unwrap(), t);
            assert!((w.inverse(t).unwrap() - t).abs() < 1e-15);
        }
        assert_eq!(w.quartiles(), QUARTILES);
    }

    #[test]
    fn landmarks_land_where_asked() {
        let w = Warp::through_landmarks(&[0.3, 0.5], &[0.45, 0.6]).unwrap();
        assert!((w.eval(0.3).unwrap() - 0.45).abs() < 1e-15);
        assert!((w.eval(0.5).unwrap() - 0.6).abs() < 1e-15);
        assert!((w.inverse(0.6).unwrap() - 0.5).abs() < 1e-13);
        let mut prev = 0.0;
        for k in 1..=1000 {
            let v = w.eval(k as f64 / 1000.0).unwrap();
            assert!(v > prev);
            prev = v;
        }
    }

    #[test]
    fn bad_knots_are_errors() {
        assert!(Warp::from_knots(vec![0.0, 0.5, 1.0], vec![0.0, 0.5]).is_err());
        assert!(Warp::from_knots(vec![0.0, 0.5, 0.5, 1.0], vec![0.0, 0.2, 0.4, 1.0]).is_err());
        assert!(Warp::from_knots(vec![0.0, 1.0], vec![0.1, 1.0]).is_err());
        assert!(Warp::from_knots(vec![0.0, f64::NAN, 1.0], vec![0.0, 0.5, 1.0]).is_err());
        assert!(Warp::through_landmarks(&[0.0], &[0.5]).is_err());
        assert!(Warp::through_landmarks(&[0.6, 0.4], &[0.5, 0.7]).is_err());
        assert!(Warp::identity().eval(1.2).is_err());
        assert!(Warp::identity().inverse(f64::NAN).is_err());
    }

    #[cfg(feature = "serde")]
    #[test]
    fn serde_round_trip_validates() {
        let w = Warp::through_landmarks(&[0.3], &[0.5]).unwrap();
        let text = serde_json::to_string(&w).unwrap();
        let back: Warp = serde_json::from_str(&text).unwrap();
        assert_eq!(back, w);
        let bad = r#"{"x":[0.0,0.7,0.6,1.0],"y":[0.0,0.1,0.2,1.0]}"#;
        assert!(serde_json::from_str::<Warp>(bad).is_err());
    }
}
