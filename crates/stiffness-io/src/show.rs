//! Numbers and user text as they appear in messages.

/// A number in the shorter of its plain and exponent forms (both read back
/// to the same `f64`): `0.5`, `1e300` rather than three hundred digits.
pub use stiffness_learn::show;

/// Most characters of user text echoed in a message.
pub const MAX_ECHO: usize = 60;

/// User text as echoed in a message: whole when at most [`MAX_ECHO`]
/// characters, else its start and how long it is
/// (`1111...1111 (100000 characters)`), so that one bad value cannot make
/// an error line of any length.
pub fn shorten(text: &str) -> String {
    let n = text.chars().count();
    if n <= MAX_ECHO {
        return text.to_string();
    }
    let head: String = text.chars().take(MAX_ECHO).collect();
    format!("{head}... ({n} characters)")
}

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
