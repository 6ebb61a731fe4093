//! The repository stands on its own: no file of it may point at documents
//! that are not in it (the working notes it was built from). `cargo xtask ci`
//! runs [`check`]; the tests run it on the repository too.
//!
//! Instead of such a reference, link docs/cli.md (the command line),
//! docs/method.md (the method, with the paper's bibliographic reference) or
//! `docs/<crate>.md`.

use std::path::{Path, PathBuf};

/// The top-level folders and files that are searched (everything the
/// repository holds except `target/` and `.git/`).
pub const SEARCHED: &[&str] = &[
    "crates",
    "xtask",
    "docs",
    "fixtures",
    "bench",
    ".ci",
    ".cargo",
    "README.md",
    "Cargo.toml",
    "clippy.toml",
    "rust-toolchain.toml",
];

/// Text that names a document outside the repository. Spelled in two pieces
/// so that this file does not match itself.
pub fn forbidden() -> Vec<String> {
    [
        ("../sha", "red"),
        ("shared/to", "ols"),
        ("shared/fix", "tures"),
        ("CONT", "RACT.md"),
        ("CONT", "RACT"),
        ("DESI", "GN.md"),
        ("PAP", "ER.md"),
        ("RUST-", "NOTES"),
    ]
    .iter()
    .map(|(a, b)| format!("{a}{b}"))
    .collect()
}

/// One line that names an outside document.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Finding {
    /// The file, relative to the searched root.
    pub file: PathBuf,
    /// Line number, from 1.
    pub line: usize,
    /// The text found.
    pub text: String,
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}:{}: names `{}`, which is not in the repository (link docs/cli.md, docs/method.md or docs/<crate>.md instead)",
            self.file.display(),
            self.line,
            self.text
        )
    }
}

/// The lines of `text` that name an outside document.
pub fn scan_text(file: &Path, text: &str) -> Vec<Finding> {
    let patterns = forbidden();
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if let Some(p) = patterns.iter().find(|p| line.contains(p.as_str())) {
            found.push(Finding {
                file: file.to_path_buf(),
                line: n + 1,
                text: p.clone(),
            });
        }
    }
    found
}

fn walk(root: &Path, rel: &Path, found: &mut Vec<Finding>) -> Result<(), String> {
    let path = root.join(rel);
    let meta = std::fs::symlink_metadata(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    if meta.is_dir() {
        let name = rel.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name == "target" || name == ".git" {
            return Ok(());
        }
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?
            .filter_map(Result::ok)
            .map(|e| rel.join(e.file_name()))
            .collect();
        entries.sort();
        for e in entries {
            walk(root, &e, found)?;
        }
    } else if meta.is_file() {
        let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        // Binary files (CBOR models, images) hold no references.
        if let Ok(text) = std::str::from_utf8(&bytes) {
            found.extend(scan_text(rel, text));
        }
    }
    Ok(())
}

/// Every line under `root` (the [`SEARCHED`] entries that exist) that names
/// an outside document.
pub fn scan(root: &Path) -> Result<Vec<Finding>, String> {
    let mut found = Vec::new();
    for entry in SEARCHED {
        if root.join(entry).exists() {
            walk(root, Path::new(entry), &mut found)?;
        }
    }
    Ok(found)
}

/// [`scan`] of the workspace; an error listing every finding.
pub fn check(root: &Path) -> Result<(), String> {
    let found = scan(root)?;
    if found.is_empty() {
        return Ok(());
    }
    let lines: Vec<String> = found.iter().map(ToString::to_string).collect();
    Err(format!(
        "{} reference(s) to documents outside the repository:\n{}",
        found.len(),
        lines.join("\n")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_each_pattern_with_its_line() {
        for p in forbidden() {
            let text = format!("first line\nsee {p} for more\n");
            let found = scan_text(Path::new("a.md"), &text);
            assert_eq!(found.len(), 1, "{p}");
            assert_eq!(found[0].line, 2);
            assert!(found[0].to_string().starts_with("a.md:2: names"));
        }
        assert!(scan_text(Path::new("a.md"), "see docs/cli.md\n").is_empty());
    }

    #[test]
    fn scan_walks_folders_and_skips_target() {
        let dir = std::env::temp_dir().join(format!("xtask-refs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let docs = dir.join("docs");
        let hidden = dir.join("crates/a/target");
        std::fs::create_dir_all(&docs).expect("temp dir");
        std::fs::create_dir_all(&hidden).expect("temp dir");
        let bad = format!("x\ny {}\n", forbidden()[3]);
        std::fs::write(docs.join("page.md"), &bad).expect("write");
        std::fs::write(hidden.join("out.md"), &bad).expect("write");
        std::fs::write(dir.join("README.md"), "fine\n").expect("write");
        let found = scan(&dir).expect("scan");
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].file, Path::new("docs/page.md"));
        assert_eq!(found[0].line, 2);
    }

    #[test]
    fn the_repository_names_no_outside_document() {
        let root = crate::tasks::workspace_root();
        if let Err(e) = check(&root) {
            panic!("{e}");
        }
    }
}
