//! `cargo xtask ci`'s step "one feature set": the members CI builds on their
//! own (xtask through `cargo run -p xtask`, the Python wheel through
//! maturin's `cargo rustc -p stiffness-py`) must resolve every dependency
//! with the features `cargo test --workspace` gives it, or Cargo compiles
//! that dependency, and everything above it, once more. They get those
//! features from crates/workspace-hack; this check compares the feature
//! sets `cargo tree` reports and names what the hack is missing.

use std::collections::BTreeSet;
use std::process::Command;

use crate::tasks::{cargo, workspace_root};

/// The members built on their own, each checked against the workspace.
pub const SEPARATE_BUILDS: [&str; 2] = ["xtask", "stiffness-py"];

/// One compiled unit as `cargo tree` prints it: name, version, features.
type Unit = (String, String, String);

/// Parses `cargo tree --prefix none -f '{p} [{f}]'` output: one unit per
/// line, `NAME vVERSION [(PATH)] [(*)] [FEATURES]`.
pub fn parse_units(tree: &str) -> BTreeSet<Unit> {
    tree.lines()
        .filter_map(|line| {
            let line = line.trim();
            let (head, features) = line.rsplit_once(" [")?;
            let features = features.strip_suffix(']')?;
            let mut words = head.split_whitespace();
            let name = words.next()?;
            let version = words.next()?.strip_prefix('v')?;
            Some((name.to_string(), version.to_string(), features.to_string()))
        })
        .collect()
}

fn tree(args: &[&str]) -> Result<BTreeSet<Unit>, String> {
    let out = Command::new(cargo())
        .arg("tree")
        .args(args)
        .args(["--prefix", "none", "-f", "{p} [{f}]"])
        .current_dir(workspace_root())
        .output()
        .map_err(|e| format!("cannot run cargo tree: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "`cargo tree {}` failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(parse_units(&String::from_utf8_lossy(&out.stdout)))
}

/// The units of `member` whose features the workspace build does not have,
/// each with the workspace's feature sets of that package.
pub fn missing(workspace: &BTreeSet<Unit>, member: &BTreeSet<Unit>) -> Vec<(Unit, Vec<String>)> {
    member
        .difference(workspace)
        .map(|unit| {
            let theirs = workspace
                .iter()
                .filter(|w| w.0 == unit.0 && w.1 == unit.1)
                .map(|w| w.2.clone())
                .collect();
            (unit.clone(), theirs)
        })
        .collect()
}

/// The check: Ok when every separately built member resolves its
/// dependencies as the workspace's test build does.
pub fn check() -> Result<(), String> {
    let workspace = tree(&["--workspace", "-e", "normal,build,dev"])?;
    let mut problems = Vec::new();
    for member in SEPARATE_BUILDS {
        let own = tree(&["-p", member, "-e", "normal,build"])?;
        for ((name, version, features), theirs) in missing(&workspace, &own) {
            problems.push(format!(
                "  {member}: {name} {version} gets [{features}], the workspace [{}]",
                theirs.join("] or [")
            ));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "members built on their own resolve dependencies with other features than \
             `cargo test --workspace`, so CI would compile them twice; add these features \
             to crates/workspace-hack/Cargo.toml:\n{}",
            problems.join("\n")
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WORKSPACE: &str = "\
nalgebra v0.35.0 [alloc,macros,std]
nalgebra v0.35.0 [alloc,macros,std] (*)
ts-grid v0.1.0 (/repo/crates/ts-grid) [default,serde]
unicode-ident v1.0.27 []
";

    #[test]
    fn parses_names_versions_and_features() {
        let units = parse_units(WORKSPACE);
        assert_eq!(units.len(), 3);
        assert!(units.contains(&("ts-grid".into(), "0.1.0".into(), "default,serde".into())));
        assert!(units.contains(&("unicode-ident".into(), "1.0.27".into(), String::new())));
    }

    #[test]
    fn names_a_unit_with_fewer_features() {
        let member = parse_units("nalgebra v0.35.0 [std]\nunicode-ident v1.0.27 []\n");
        let found = missing(&parse_units(WORKSPACE), &member);
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].0.0, "nalgebra");
        assert_eq!(found[0].1, vec!["alloc,macros,std".to_string()]);
    }

    #[test]
    fn the_same_sets_miss_nothing() {
        let units = parse_units(WORKSPACE);
        assert!(missing(&units, &units).is_empty());
    }
}
