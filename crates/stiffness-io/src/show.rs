//! Numbers and user text as they appear in messages.

/// A number in the shorter of its plain and exponent forms (both read back
/// to the same `f64`): `0.5`, `1e300` rather than three hundred digits.
pub use stiffness_learn::show;

/// User text as echoed in a message, at most [`MAX_ECHO`] characters of it
/// (`1111...1111 (100000 characters)`).
pub use stiffness_learn::{MAX_ECHO, shorten};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_text_stay_short() {
        assert_eq!(show(0.25), "0.25");
        assert_eq!(show(1e308), "1e308");
        assert_eq!(show(-4.4e-160), "-4.4e-160");
        assert_eq!(shorten("abc"), "abc");
        let long = "7".repeat(100_000);
        let s = shorten(&long);
        assert!(s.len() < 100 && s.ends_with("(100000 characters)"), "{s}");
        // never cut inside a character
        assert!(shorten(&"é".repeat(100)).starts_with('é'));
    }

    proptest::proptest! {
        #[test]
        fn shown_numbers_read_back(bits in proptest::num::u64::ANY) {
            let v = f64::from_bits(bits);
            if v.is_finite() {
                proptest::prop_assert_eq!(show(v).parse::<f64>().unwrap(), v);
                let exp = format!("{v:e}");
                proptest::prop_assert!(show(v).len() <= exp.len() + 4);
            }
        }
    }
}
