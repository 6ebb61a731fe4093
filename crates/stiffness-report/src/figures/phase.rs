//! The phases of the task that the figures name: exploration (before the
//! believed end of the exploration), approach, and the final hold (t ≥ 0.8, the
//! window of the summary's `tip_error_final`).

/// Start of the final phase, normalised time.
pub(crate) const FINAL_PHASE: f64 = 0.8;

/// The name of the phase at normalised time `t` (`explore_end` as in the input).
pub(crate) fn phase_name(t: f64, explore_end: Option<f64>) -> &'static str {
    let e = explore_end.filter(|e| e.is_finite() && *e < FINAL_PHASE);
    if t >= 1.0 - 1e-9 {
        "end of the task"
    } else if t >= FINAL_PHASE {
        "final hold"
    } else {
        match e {
            Some(e) if t < e => "exploration",
            Some(_) => "approach",
            None => "before the final hold",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phases_follow_the_exploration_end() {
        assert_eq!(phase_name(0.1, Some(0.45)), "exploration");
        assert_eq!(phase_name(0.5, Some(0.45)), "approach");
        assert_eq!(phase_name(0.85, Some(0.45)), "final hold");
        assert_eq!(phase_name(1.0, Some(0.45)), "end of the task");
        assert_eq!(phase_name(0.5, None), "before the final hold");
        assert_eq!(phase_name(0.5, Some(f64::NAN)), "before the final hold");
    }
}
