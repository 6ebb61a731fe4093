//! The fitted domain: the data's bounding box in (t, s), mapped affinely to
//! the normalised square [-1, 1]^2 where the bases live.

use crate::SurfaceError;

/// A box `[t_min, t_max] x [s_min, s_max]` and its affine map onto [-1, 1]^2.
///
/// An axis of zero width (all points share one t, or one s) is given a
/// half-width of 1 around its value, so the map stays finite; a fit of any
/// degree above 0 along that axis is then rank-deficient (see the crate docs).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Domain {
    /// Smallest t of the data.
    pub t_min: f64,
    /// Largest t of the data.
    pub t_max: f64,
    /// Smallest s of the data.
    pub s_min: f64,
    /// Largest s of the data.
    pub s_max: f64,
}

impl Domain {
    /// The bounding box of the points; errors on an empty or non-finite input.
    pub fn bounding_box(t: &[f64], s: &[f64]) -> Result<Self, SurfaceError> {
        if t.len() != s.len() {
            return Err(SurfaceError::Shape(format!(
                "t has {} points, s has {}",
                t.len(),
                s.len()
            )));
        }
        if t.is_empty() {
            return Err(SurfaceError::Empty);
        }
        let mut d = Self {
            t_min: f64::INFINITY,
            t_max: f64::NEG_INFINITY,
            s_min: f64::INFINITY,
            s_max: f64::NEG_INFINITY,
        };
        for (row, (&ti, &si)) in t.iter().zip(s).enumerate() {
            check_finite("t", row, ti)?;
            check_finite("s", row, si)?;
            d.t_min = d.t_min.min(ti);
            d.t_max = d.t_max.max(ti);
            d.s_min = d.s_min.min(si);
            d.s_max = d.s_max.max(si);
        }
        Ok(d)
    }

    /// Checks that the box is finite and ordered (for stored surfaces).
    pub fn validate(&self) -> Result<(), SurfaceError> {
        let ok = [self.t_min, self.t_max, self.s_min, self.s_max]
            .iter()
            .all(|v| v.is_finite())
            && self.t_min <= self.t_max
            && self.s_min <= self.s_max;
        if ok {
            Ok(())
        } else {
            Err(SurfaceError::InvalidModel(format!("bad domain {self:?}")))
        }
    }

    /// Whether (t, s) lies in the closed box.
    pub fn contains(&self, t: f64, s: f64) -> bool {
        (self.t_min..=self.t_max).contains(&t) && (self.s_min..=self.s_max).contains(&s)
    }

    /// Normalised coordinate u in [-1, 1] of t, and du/dt.
    pub fn map_t(&self, t: f64) -> (f64, f64) {
        map(t, self.t_min, self.t_max)
    }

    /// Normalised coordinate v in [-1, 1] of s, and dv/ds.
    pub fn map_s(&self, s: f64) -> (f64, f64) {
        map(s, self.s_min, self.s_max)
    }
}

fn map(x: f64, lo: f64, hi: f64) -> (f64, f64) {
    let half = 0.5 * (hi - lo);
    let half = if half > 0.0 { half } else { 1.0 };
    let centre = 0.5 * (lo + hi);
    ((x - centre) / half, 1.0 / half)
}

/// Error unless `value` is finite.
pub(crate) fn check_finite(what: &str, row: usize, value: f64) -> Result<(), SurfaceError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SurfaceError::NonFinite {
            what: what.to_string(),
            row,
            value,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_box_corners_to_minus_one_and_one() {
        let d = Domain::bounding_box(&[0.0, 2.0, 1.0], &[-1.0, 3.0, 0.0]).unwrap();
        assert_eq!(d.map_t(0.0), (-1.0, 1.0));
        assert_eq!(d.map_t(2.0).0, 1.0);
        assert_eq!(d.map_s(-1.0), (-1.0, 0.5));
        assert_eq!(d.map_s(3.0).0, 1.0);
        assert!(d.contains(1.0, 0.0));
        assert!(!d.contains(2.5, 0.0));
    }

    #[test]
    fn zero_width_axis_stays_finite() {
        let d = Domain::bounding_box(&[1.0, 1.0], &[0.0, 1.0]).unwrap();
        assert_eq!(d.map_t(1.0), (0.0, 1.0));
    }

    #[test]
    fn rejects_bad_input() {
        assert_eq!(Domain::bounding_box(&[], &[]), Err(SurfaceError::Empty));
        assert!(matches!(
            Domain::bounding_box(&[0.0, f64::NAN], &[0.0, 1.0]),
            Err(SurfaceError::NonFinite { row: 1, .. })
        ));
        assert!(matches!(
            Domain::bounding_box(&[0.0], &[0.0, 1.0]),
            Err(SurfaceError::Shape(_))
        ));
    }
}
