//! `--components K | auto | auto:MIN-MAX`, shared by `gmm fit` and `learn`:
//! a fixed number of mixture components, or a range in which the lowest BIC
//! chooses K (docs/cli.md).

use crate::CliError;
use crate::limits::Limit;

/// Range of K that `--components auto` tries (stiffness-learn's default range).
pub const AUTO_RANGE: (usize, usize) = (
    stiffness_learn::DEFAULT_COMPONENT_RANGE.min,
    stiffness_learn::DEFAULT_COMPONENT_RANGE.max,
);

/// What `--components` asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Components {
    /// Exactly K.
    Fixed(usize),
    /// Every K in MIN..=MAX, the lowest BIC wins.
    Auto {
        /// Fewest components.
        min: usize,
        /// Most components.
        max: usize,
    },
}

impl Components {
    /// The largest K it fits.
    pub fn max(self) -> usize {
        match self {
            Self::Fixed(k) | Self::Auto { max: k, .. } => k,
        }
    }
}

/// Parses `K`, `auto` or `auto:MIN-MAX`; K (or MAX) within `limit`.
pub fn parse_components(text: &str, limit: &Limit) -> Result<Components, CliError> {
    let bad = |why: &str| CliError::input(format!("--components {text}: {why}"));
    let c = match text.strip_prefix("auto") {
        Some("") => Components::Auto {
            min: AUTO_RANGE.0,
            max: AUTO_RANGE.1,
        },
        Some(range) => {
            let parsed = range.strip_prefix(':').and_then(|r| {
                let (a, b) = r.split_once('-')?;
                Some((
                    a.trim().parse::<usize>().ok()?,
                    b.trim().parse::<usize>().ok()?,
                ))
            });
            let Some((min, max)) = parsed else {
                return Err(bad(
                    "expected auto:MIN-MAX with whole numbers, e.g. auto:5-40",
                ));
            };
            if min == 0 {
                return Err(bad("MIN must be at least 1"));
            }
            if min > max {
                return Err(bad("the range is reversed: MIN must not exceed MAX"));
            }
            Components::Auto { min, max }
        }
        None => match text.parse::<usize>() {
            Ok(0) => return Err(CliError::input("--components must be at least 1")),
            Ok(k) => Components::Fixed(k),
            Err(_) => return Err(bad("expected a whole number K, auto or auto:MIN-MAX")),
        },
    };
    limit.check_int(c.max())?;
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits;

    #[test]
    fn fixed_auto_and_ranges_parse_and_bad_ones_are_refused() {
        let l = &limits::LEARN_COMPONENTS;
        assert_eq!(parse_components("7", l).unwrap(), Components::Fixed(7));
        assert_eq!(
            parse_components("auto", l).unwrap(),
            Components::Auto { min: 5, max: 40 }
        );
        assert_eq!(
            parse_components("auto:2-9", l).unwrap(),
            Components::Auto { min: 2, max: 9 }
        );
        for (bad, why) in [
            ("0", "at least 1"),
            ("auto:0-3", "MIN must be at least 1"),
            ("auto:9-2", "reversed"),
            ("auto:3", "auto:MIN-MAX"),
            ("auto:a-b", "auto:MIN-MAX"),
            ("many", "whole number"),
            ("auto:1-5000", "out of range"),
        ] {
            let e = parse_components(bad, l).unwrap_err().to_string();
            assert!(e.contains("--components") && e.contains(why), "{bad}: {e}");
        }
    }
}
