//! The colour maps (a perceptual viridis-like map for values, a diverging
//! blue-white-red map for signed differences) and the mapping of values to
//! colours.

use plotters::style::RGBColor;

/// Eleven evenly spaced samples of matplotlib's viridis map (dark blue → yellow),
/// interpolated linearly in between. Perceptually ordered: lightness grows
/// monotonically, so a grey-scale print still reads low → high.
const VIRIDIS: [[u8; 3]; 11] = [
    [0x44, 0x01, 0x54],
    [0x48, 0x24, 0x75],
    [0x41, 0x44, 0x87],
    [0x35, 0x5f, 0x8d],
    [0x2a, 0x78, 0x8e],
    [0x21, 0x90, 0x8d],
    [0x22, 0xa7, 0x84],
    [0x42, 0xbe, 0x71],
    [0x7a, 0xd1, 0x51],
    [0xbb, 0xdf, 0x27],
    [0xfd, 0xe7, 0x25],
];

/// Seven samples of a diverging map (blue below zero, white at zero, red
/// above; close to the "coolwarm" family with a white centre), interpolated
/// linearly in between. Lightness is highest at the centre and falls
/// symmetrically, so a zero difference reads as blank paper.
const DIVERGING: [[u8; 3]; 7] = [
    [0x2c, 0x4b, 0xa0],
    [0x5b, 0x88, 0xc8],
    [0xa9, 0xc8, 0xe6],
    [0xff, 0xff, 0xff],
    [0xf3, 0xb1, 0x9a],
    [0xd6, 0x60, 0x4d],
    [0xa2, 0x1b, 0x2b],
];

/// Number of distinct colour levels used for heat maps and colour bars.
pub(crate) const LEVELS: usize = 256;

/// The colour at `x` in [0, 1] of the map sampled evenly by `samples`
/// (clamped; NaN maps to 0).
fn sample(samples: &[[u8; 3]], x: f64) -> RGBColor {
    let x = if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let pos = x * (samples.len() - 1) as f64;
    let i = (pos.floor() as usize).min(samples.len() - 2);
    let f = pos - i as f64;
    let a = samples[i];
    let b = samples[i + 1];
    let mix = |k: usize| (f64::from(a[k]) + f * (f64::from(b[k]) - f64::from(a[k]))).round() as u8;
    RGBColor(mix(0), mix(1), mix(2))
}

/// The viridis colour at `x` in [0, 1] (clamped; NaN maps to 0).
pub(crate) fn viridis(x: f64) -> RGBColor {
    sample(&VIRIDIS, x)
}

/// The diverging colour at `x` in [0, 1]: blue at 0, white at 0.5, red at 1
/// (clamped; NaN maps to 0).
pub(crate) fn diverging(x: f64) -> RGBColor {
    sample(&DIVERGING, x)
}

/// Which colour map a [`ColorScale`] paints with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) enum Palette {
    /// Viridis: low dark blue, high yellow.
    #[default]
    Viridis,
    /// Blue-white-red, for signed values centred on zero.
    Diverging,
}

/// A value range mapped onto the colour map, linearly or logarithmically.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ColorScale {
    /// Value at the bottom of the map.
    pub lo: f64,
    /// Value at the top of the map (`hi > lo`).
    pub hi: f64,
    /// Map log10 of the value (only when `lo > 0`).
    pub log: bool,
    /// The colour map.
    pub palette: Palette,
}

impl ColorScale {
    /// A linear scale over the finite values of `values`; a constant field gets a
    /// small symmetric range around its value, no finite value at all gives [0, 1].
    pub(crate) fn linear<'a>(values: impl IntoIterator<Item = &'a f64>) -> Self {
        let (lo, hi) = finite_range(values).unwrap_or((0.0, 1.0));
        let (lo, hi) = widen(lo, hi);
        Self {
            lo,
            hi,
            log: false,
            palette: Palette::Viridis,
        }
    }

    /// A diverging scale symmetric about zero, reaching the largest finite
    /// magnitude of `values` (zero everywhere, or no finite value, gives
    /// [-1, 1]): zero is white, negative values blue, positive ones red.
    pub(crate) fn diverging<'a>(values: impl IntoIterator<Item = &'a f64>) -> Self {
        let m = finite_range(values).map_or(0.0, |(lo, hi)| lo.abs().max(hi.abs()));
        let m = if m > 0.0 { m } else { 1.0 };
        Self {
            lo: -m,
            hi: m,
            log: false,
            palette: Palette::Diverging,
        }
    }

    /// A logarithmic scale when every finite value is > 0 and they span more than
    /// `min_ratio`, linear otherwise.
    pub(crate) fn auto<'a>(
        values: impl IntoIterator<Item = &'a f64> + Clone,
        min_ratio: f64,
    ) -> Self {
        match finite_range(values.clone()) {
            Some((lo, hi)) if lo > 0.0 && hi / lo > min_ratio => Self {
                lo,
                hi,
                log: true,
                palette: Palette::Viridis,
            },
            _ => Self::linear(values),
        }
    }

    /// Position of `v` on the map, in [0, 1].
    pub(crate) fn unit(&self, v: f64) -> f64 {
        let u = if self.log {
            (v.max(self.lo).log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        if u.is_finite() {
            u.clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// Quantised level of `v`, 0..LEVELS.
    pub(crate) fn level(&self, v: f64) -> usize {
        ((self.unit(v) * (LEVELS - 1) as f64).round() as usize).min(LEVELS - 1)
    }

    /// Colour of a quantised level.
    pub(crate) fn level_color(&self, level: usize) -> RGBColor {
        let x = level as f64 / (LEVELS - 1) as f64;
        match self.palette {
            Palette::Viridis => viridis(x),
            Palette::Diverging => diverging(x),
        }
    }

    /// Colour of `v`.
    pub(crate) fn color(&self, v: f64) -> RGBColor {
        self.level_color(self.level(v))
    }
}

/// Magnitude beyond which values are clamped when axis and colour ranges are
/// computed: wider ranges overflow to infinity and stall the axis layout.
pub(crate) const RANGE_LIMIT: f64 = 1e100;

/// Smallest and largest finite value (clamped to ±[`RANGE_LIMIT`]), `None` if there
/// is none.
pub(crate) fn finite_range<'a>(values: impl IntoIterator<Item = &'a f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .map(|v| v.clamp(-RANGE_LIMIT, RANGE_LIMIT))
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Make a range non-degenerate: equal ends get a margin of 5 % of their magnitude
/// (or 0.5 around zero).
pub(crate) fn widen(lo: f64, hi: f64) -> (f64, f64) {
    if hi > lo {
        (lo, hi)
    } else {
        let pad = if lo == 0.0 { 0.5 } else { 0.05 * lo.abs() };
        (lo - pad, hi + pad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lightness(c: RGBColor) -> f64 {
        0.2126 * f64::from(c.0) + 0.7152 * f64::from(c.1) + 0.0722 * f64::from(c.2)
    }

    #[test]
    fn viridis_ends_and_monotone_lightness() {
        assert_eq!(viridis(0.0), RGBColor(0x44, 0x01, 0x54));
        assert_eq!(viridis(1.0), RGBColor(0xfd, 0xe7, 0x25));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        let mut last = -1.0;
        for i in 0..=100 {
            let l = lightness(viridis(f64::from(i) / 100.0));
            assert!(l > last, "lightness not increasing at {i}");
            last = l;
        }
    }

    #[test]
    fn scale_maps_ends_and_clamps() {
        let s = ColorScale::linear(&[2.0, 4.0, f64::NAN]);
        assert_eq!((s.lo, s.hi, s.log), (2.0, 4.0, false));
        assert_eq!(s.level(2.0), 0);
        assert_eq!(s.level(4.0), LEVELS - 1);
        assert_eq!(s.level(100.0), LEVELS - 1);
        assert_eq!(s.level(-100.0), 0);
        assert!((s.unit(3.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn constant_and_empty_fields_get_a_range() {
        let s = ColorScale::linear(&[3.0, 3.0]);
        assert!(s.hi > s.lo && s.lo < 3.0 && s.hi > 3.0);
        let s = ColorScale::linear(&[f64::NAN]);
        assert_eq!((s.lo, s.hi), (0.0, 1.0));
        let s = ColorScale::linear(&[-f64::MAX, f64::MAX]);
        assert!((s.hi - s.lo).is_finite());
    }

    #[test]
    fn diverging_scale_is_symmetric_and_white_at_zero() {
        let s = ColorScale::diverging(&[-0.5, 2.0, f64::NAN]);
        assert_eq!((s.lo, s.hi, s.log), (-2.0, 2.0, false));
        assert_eq!(diverging(0.5), RGBColor(0xff, 0xff, 0xff));
        let white = s.color(0.0);
        assert!(white.0 > 250 && white.1 > 250 && white.2 > 250, "{white:?}");
        let (neg, pos) = (s.color(-2.0), s.color(2.0));
        assert!(neg.2 > neg.0 && pos.0 > pos.2, "{neg:?} {pos:?}");
        // Lightness falls away from the centre on both sides.
        for k in 0..50 {
            let (a, b) = (f64::from(k) / 100.0, f64::from(k + 1) / 100.0);
            assert!(lightness(diverging(a)) <= lightness(diverging(b)) + 1e-9);
            assert!(lightness(diverging(1.0 - a)) <= lightness(diverging(1.0 - b)) + 1e-9);
        }
        let zero = ColorScale::diverging(&[0.0, 0.0]);
        assert_eq!((zero.lo, zero.hi), (-1.0, 1.0));
    }

    #[test]
    fn log_scale_only_for_wide_positive_ranges() {
        let v = [1.0, 10.0, 1000.0];
        let s = ColorScale::auto(&v, 100.0);
        assert!(s.log);
        assert!((s.unit(10.0) - 1.0 / 3.0).abs() < 1e-12);
        assert!(!ColorScale::auto(&[0.0, 1000.0], 100.0).log);
        assert!(!ColorScale::auto(&[1.0, 50.0], 100.0).log);
    }
}
