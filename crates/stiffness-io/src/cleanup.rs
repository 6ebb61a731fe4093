//! What an interrupted run leaves: nothing it had started.
//!
//! Every temporary file, temporary folder and folder a run creates is
//! registered here while it exists, and every change the run makes on disk
//! happens while holding [`lock`]. On SIGINT or SIGTERM a handler thread takes
//! the same lock (so it never interrupts a write or the move of an output
//! folder into place half-way), removes everything registered (temporary files,
//! temporary folders, then the folders the run created, deepest first, when
//! empty), prints one `error:` line and exits with 130 (SIGINT) or 143
//! (SIGTERM). Outputs already moved into place are whole and stay.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// What a registered path is, which says how it is removed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A temporary file: removed.
    TempFile,
    /// A temporary folder: removed with everything in it.
    TempDir,
    /// A folder the run created for its output: removed only when empty.
    CreatedDir,
}

/// A registration, to be released once the path is no longer the run's to
/// remove (renamed into place, or removed by its owner).
#[derive(Debug, PartialEq, Eq)]
#[must_use = "a registration must be released once the path is dealt with"]
pub struct Token(u64);

/// The paths registered for removal on a signal.
#[derive(Debug)]
pub struct Registry {
    next: u64,
    entries: Vec<(u64, Kind, PathBuf)>,
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry {
    next: 0,
    entries: Vec::new(),
});

/// The lock under which a run changes anything on disk; a signal's cleanup
/// waits for it.
pub fn lock() -> MutexGuard<'static, Registry> {
    REGISTRY
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

impl Registry {
    /// Registers `path` for removal on a signal (do it before creating it).
    pub fn register(&mut self, kind: Kind, path: &Path) -> Token {
        self.next += 1;
        self.entries.push((self.next, kind, path.to_path_buf()));
        Token(self.next)
    }

    /// Forgets a registration (the path is dealt with).
    pub fn release(&mut self, token: Token) {
        self.entries.retain(|(id, _, _)| *id != token.0);
    }

    /// Removes the path of a registration now, and forgets it.
    pub fn remove(&mut self, token: Token) {
        if let Some(pos) = self.entries.iter().position(|(id, _, _)| *id == token.0) {
            let (_, kind, path) = self.entries.remove(pos);
            remove_path(kind, &path);
        }
    }

    /// Number of registered paths.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether nothing is registered.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Removes every registered path: temporary files and folders first, then
    /// created folders, the latest (deepest) first.
    pub fn remove_all(&mut self) {
        let entries = std::mem::take(&mut self.entries);
        for (_, kind, path) in entries.iter().filter(|e| e.1 != Kind::CreatedDir) {
            remove_path(*kind, path);
        }
        for (_, kind, path) in entries.iter().rev().filter(|e| e.1 == Kind::CreatedDir) {
            remove_path(*kind, path);
        }
    }
}

fn remove_path(kind: Kind, path: &Path) {
    // Best effort: the path may already be gone.
    let _ = match kind {
        Kind::TempFile => std::fs::remove_file(path),
        Kind::TempDir => std::fs::remove_dir_all(path),
        Kind::CreatedDir => std::fs::remove_dir(path),
    };
}

/// Creates the missing folders of `dir` (like `create_dir_all`), registering
/// each one it creates as [`Kind::CreatedDir`]; returns their tokens,
/// outermost first. On an error the folders it created are removed again.
pub fn create_dirs(reg: &mut Registry, dir: &Path) -> std::io::Result<Vec<Token>> {
    let mut missing = Vec::new();
    let mut cur = Some(dir);
    while let Some(p) = cur {
        if p.as_os_str().is_empty() || p.exists() {
            break;
        }
        missing.push(p.to_path_buf());
        cur = p.parent();
    }
    let mut tokens = Vec::new();
    for p in missing.iter().rev() {
        let token = reg.register(Kind::CreatedDir, p);
        if let Err(e) = std::fs::create_dir(p) {
            // Another process may have created it meanwhile: that is fine.
            if e.kind() == std::io::ErrorKind::AlreadyExists && p.is_dir() {
                reg.release(token);
                continue;
            }
            reg.release(token);
            for t in tokens.into_iter().rev() {
                reg.remove(t);
            }
            return Err(e);
        }
        tokens.push(token);
    }
    Ok(tokens)
}

/// Installs the SIGINT / SIGTERM handler thread (once; later calls do
/// nothing). Without signal support it does nothing.
pub fn install_signal_handlers() {
    #[cfg(unix)]
    {
        use std::sync::Once;
        static ONCE: Once = Once::new();
        ONCE.call_once(|| {
            use signal_hook::consts::{SIGINT, SIGTERM};
            let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
                return;
            };
            let spawned = std::thread::Builder::new()
                .name("signals".into())
                .spawn(move || {
                    if let Some(sig) = signals.forever().next() {
                        let mut reg = lock();
                        reg.remove_all();
                        let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
                        eprintln!(
                            "error: interrupted by {name}: the run's temporary files are removed"
                        );
                        std::process::exit(128 + sig);
                    }
                });
            // Without the thread, signals keep their default action (the
            // process ends; temporary names start with a dot and end in .tmp).
            drop(spawned);
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("stiffness-cleanup-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn remove_all_removes_temp_paths_and_empty_created_folders() {
        let d = scratch("all");
        let mut reg = Registry {
            next: 0,
            entries: Vec::new(),
        };
        let nested = d.join("a/b/c");
        let tokens = create_dirs(&mut reg, &nested).unwrap();
        assert_eq!(tokens.len(), 3);
        let tmp = d.join("a/b/.x.tmp");
        let _f = reg.register(Kind::TempFile, &tmp);
        std::fs::write(&tmp, b"x").unwrap();
        let tdir = nested.join(".out.tmp");
        let _t = reg.register(Kind::TempDir, &tdir);
        std::fs::create_dir_all(tdir.join("figures")).unwrap();
        std::fs::write(tdir.join("figures/a.svg"), b"<svg/>").unwrap();
        reg.remove_all();
        assert!(reg.is_empty());
        assert!(!d.join("a").exists(), "created folders left behind");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn created_folders_holding_other_files_stay() {
        let d = scratch("keep");
        let mut reg = Registry {
            next: 0,
            entries: Vec::new(),
        };
        let tokens = create_dirs(&mut reg, &d.join("a/b")).unwrap();
        std::fs::write(d.join("a/someone-elses.txt"), b"x").unwrap();
        reg.remove_all();
        assert!(d.join("a/someone-elses.txt").exists());
        assert!(!d.join("a/b").exists());
        drop(tokens);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn released_paths_are_not_removed() {
        let d = scratch("release");
        let mut reg = Registry {
            next: 0,
            entries: Vec::new(),
        };
        let p = d.join("kept.txt");
        let t = reg.register(Kind::TempFile, &p);
        std::fs::write(&p, b"x").unwrap();
        reg.release(t);
        reg.remove_all();
        assert!(p.exists());
        assert!(create_dirs(&mut reg, &d).unwrap().is_empty());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
