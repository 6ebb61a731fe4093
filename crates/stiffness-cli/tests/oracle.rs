//! The contract acceptance suite (fixtures/oracle) through the built binary:
//! `cargo test -p stiffness-cli` runs every case and fails listing each
//! failing one. Same runner as `cargo xtask regress`.

use std::path::Path;

#[test]
fn oracle_cases() {
    let bin = Path::new(env!("CARGO_BIN_EXE_stiffness"));
    let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/oracle");
    let results = xtask::cases::run_all(bin, &cases, "");
    let failed: Vec<String> = results
        .iter()
        .filter(|r| !r.passed())
        .map(|r| r.line())
        .collect();
    assert!(
        !results.is_empty(),
        "no oracle cases found in {}",
        cases.display()
    );
    assert!(
        failed.is_empty(),
        "{} of {} oracle cases failed:\n{}",
        failed.len(),
        results.len(),
        failed.join("\n")
    );
}
