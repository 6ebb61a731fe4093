//! Length units of motion-capture files, to metres.

use std::fmt;
use std::str::FromStr;

/// A length unit: `mm`, `cm` or `m` (`--units`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Units {
    /// Millimetres, what most motion-capture systems write.
    Millimetres,
    /// Centimetres.
    Centimetres,
    /// Metres, the unit of DEMOS.csv.
    Metres,
}

impl Units {
    /// Every unit, in the order of their names in `--help`.
    pub const ALL: [Units; 3] = [Units::Millimetres, Units::Centimetres, Units::Metres];

    /// The name on the command line: `mm`, `cm` or `m`.
    pub fn name(self) -> &'static str {
        match self {
            Units::Millimetres => "mm",
            Units::Centimetres => "cm",
            Units::Metres => "m",
        }
    }

    /// Metres per unit.
    pub fn to_metres(self) -> f64 {
        match self {
            Units::Millimetres => 1e-3,
            Units::Centimetres => 1e-2,
            Units::Metres => 1.0,
        }
    }

    /// A C3D `POINT:UNITS` value (`"mm"`, `"cm"`, `"m"`, any case, padded
    /// with spaces or NULs), or `None` for anything else.
    pub fn from_c3d(text: &str) -> Option<Units> {
        text.trim_matches(|c: char| c.is_whitespace() || c == '\0')
            .to_ascii_lowercase()
            .parse()
            .ok()
    }

    /// Converts a value in this unit to metres, the way that is exact for
    /// values written in decimal: divide by 1000 or 100 rather than multiply
    /// by 0.001 or 0.01 (`1.0 mm` gives exactly the `f64` nearest 0.001 m).
    pub fn convert(self, value: f64) -> f64 {
        match self {
            Units::Millimetres => value / 1000.0,
            Units::Centimetres => value / 100.0,
            Units::Metres => value,
        }
    }
}

impl fmt::Display for Units {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Units {
    type Err = String;

    fn from_str(s: &str) -> Result<Units, String> {
        Units::ALL
            .into_iter()
            .find(|u| u.name() == s)
            .ok_or_else(|| format!("unknown unit '{s}' (expected mm, cm or m)"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_c3d_padding_is_ignored() {
        for u in Units::ALL {
            assert_eq!(u.name().parse::<Units>(), Ok(u));
        }
        assert_eq!(Units::from_c3d("mm  "), Some(Units::Millimetres));
        assert_eq!(Units::from_c3d("M\0\0\0"), Some(Units::Metres));
        assert_eq!(Units::from_c3d("in"), None);
        assert!("km".parse::<Units>().is_err());
    }

    #[test]
    fn decimal_values_convert_exactly() {
        assert_eq!(Units::Millimetres.convert(1.0), 0.001);
        assert_eq!(Units::Centimetres.convert(7.0), 0.07);
        assert_eq!(Units::Metres.convert(0.3), 0.3);
    }
}
