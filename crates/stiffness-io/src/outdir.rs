//! Output folders written as a unit (docs/limits.md, "Output folders").
//!
//! A folder-writing command (`learn`, `demo`, `gains`) opens an [`OutDir`]
//! once its inputs are validated, writes every file into a temporary folder
//! beside the target (same file system: `.NAME.stiffness-PID.tmp`), and
//! [`OutDir::commit`]s: `summary.json` gets a `manifest` (name, size and
//! SHA-256 of every other file) and is written last, then the files are moved
//! into place.
//!
//! - A missing target is created by renaming the temporary folder: it appears
//!   whole, at once.
//! - An existing target first loses the files a previous run of the same
//!   command wrote (the command's fixed set of names, [`FolderKind::owned`]),
//!   `summary.json` first; then the new files are moved in, `summary.json`
//!   last. Files the command does not write are never touched: they are
//!   listed by [`OutDir::foreign`] so that the caller can warn.
//! - A folder whose `summary.json` is missing, or whose manifest does not
//!   match its files ([`verify`]), is the remains of an interrupted run.
//! - A failed run (an error, a panic) removes the temporary folder and every
//!   folder it created for the target (`a/b/c` included) when dropped; on
//!   SIGINT/SIGTERM [`crate::cleanup`] does the same.
//! - One run at a time: [`OutDir::begin`] takes an advisory lock on
//!   `.NAME.stiffness.lock` beside the target and holds it until the
//!   [`OutDir`] is dropped, which removes the file; a second run into the
//!   same folder fails at once ([`busy_message`]). A run that opened the
//!   file just before its holder removed it sees that the path no longer
//!   names what it locked, and opens it again. Holding the lock, `begin`
//!   removes the temporary folders (`.NAME.stiffness-PID.tmp`) of earlier
//!   runs into the same target: their runs are gone (a killed process
//!   releases its lock; its lock file, left by SIGKILL, is reused).
//!
//! ```
//! use stiffness_io::outdir::{OutDir, FolderKind, verify};
//!
//! const KIND: FolderKind = FolderKind { command: "example", owned: &["a.csv", "figures/*", "summary.json"] };
//! let target = std::env::temp_dir().join(format!("outdir-doc-{}", std::process::id()));
//! let mut dir = OutDir::begin(&target, &KIND).unwrap();
//! dir.write("a.csv", b"t,s\n0,1\n").unwrap();
//! dir.write("figures/f.svg", b"<svg/>").unwrap();
//! let mut summary = serde_json::json!({"demos": 3});
//! dir.commit(&mut summary).unwrap();
//! assert_eq!(summary["manifest"].as_array().unwrap().len(), 2);
//! assert_eq!(verify(&target).unwrap().len(), 2);
//! # std::fs::remove_dir_all(&target).unwrap();
//! ```

use std::fmt::Write as _;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde_json::{Value, json};
use sha2::{Digest, Sha256};

use crate::Error;
use crate::cleanup::{self, Kind, Token};
use crate::output::check_json_finite;

/// Name of the summary file, written last.
pub const SUMMARY: &str = "summary.json";

/// What a command writes into its folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FolderKind {
    /// The command's name (for messages).
    pub command: &'static str,
    /// The names it writes: exact relative paths (`model.cbor`), or
    /// `dir/*` for any file directly in `dir`. Must include `summary.json`.
    pub owned: &'static [&'static str],
}

/// `learn`'s folder.
pub const LEARN: FolderKind = FolderKind {
    command: "learn",
    owned: &[
        "model.cbor",
        "model.json",
        "stiffness.csv",
        "report.html",
        "figures/*",
        SUMMARY,
    ],
};

/// `demo`'s folder: the recordings and `learn`'s files.
pub const DEMO: FolderKind = FolderKind {
    command: "demo",
    owned: &[
        "demos.csv",
        "model.cbor",
        "model.json",
        "stiffness.csv",
        "report.html",
        "figures/*",
        SUMMARY,
    ],
};

/// `gains`' folder.
pub const GAINS: FolderKind = FolderKind {
    command: "gains",
    owned: &[
        "t.npy",
        "s.npy",
        "kp_t.npy",
        "kv_t.npy",
        "kp_s.npy",
        "kv_s.npy",
        "gains.csv",
        SUMMARY,
    ],
};

impl FolderKind {
    /// Whether `name` (relative, `/`-separated) is one of the command's files.
    pub fn owns(&self, name: &str) -> bool {
        self.owned.iter().any(|pat| match pat.strip_suffix("/*") {
            Some(dir) => name
                .strip_prefix(dir)
                .and_then(|r| r.strip_prefix('/'))
                .is_some_and(|f| !f.is_empty() && !f.contains('/')),
            None => name == *pat,
        })
    }
}

/// One file of a manifest.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ManifestEntry {
    /// Relative path, `/`-separated.
    pub file: String,
    /// Size in bytes.
    pub bytes: u64,
    /// SHA-256 of the contents, lowercase hex.
    pub sha256: String,
}

impl ManifestEntry {
    fn of(file: &str, bytes: &[u8]) -> Self {
        Self {
            file: file.to_string(),
            bytes: bytes.len() as u64,
            sha256: sha256_hex(bytes),
        }
    }

    fn to_json(&self) -> Value {
        json!({"file": self.file, "bytes": self.bytes, "sha256": self.sha256})
    }
}

/// SHA-256 of `bytes`, lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    let mut s = String::with_capacity(64);
    for b in digest.iter() {
        let _ = write!(s, "{b:02x}");
    }
    s
}

/// An output folder being written (see the module docs).
#[derive(Debug)]
pub struct OutDir {
    kind: FolderKind,
    target: PathBuf,
    temp: PathBuf,
    temp_token: Option<Token>,
    created: Vec<Token>,
    /// The lock file, removed when the run ends (before the lock is
    /// released: `_lock` is dropped after `drop` ran).
    lock_token: Option<Token>,
    manifest: Vec<ManifestEntry>,
    foreign: Vec<String>,
    /// Held for the whole run; released when dropped.
    _lock: fs::File,
}

/// The error line of a run that finds `target` locked by another run.
pub fn busy_message(target: &Path, lock: &Path) -> String {
    format!(
        "--out {}: another stiffness run is writing into this folder (it holds {}); \
         wait for it to finish or choose another --out",
        target.display(),
        lock.display()
    )
}

/// Opens (creating it if needed) and locks the lock file of a target.
///
/// The file is removed when its run ends, so a run may open a lock file that
/// its holder unlinks a moment later; locking an unlinked file would let two
/// runs in. After locking, the path must still name the locked file, else
/// the open is retried (a few times: each retry means another run came and
/// went).
fn take_lock(target: &Path, lock: &Path) -> Result<fs::File, Error> {
    for _ in 0..8 {
        let file = fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(lock)
            .map_err(|e| io_error("create the lock file", lock, &e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(fs::TryLockError::WouldBlock) => {
                return Err(Error::other(busy_message(target, lock)));
            }
            Err(fs::TryLockError::Error(e)) => return Err(io_error("lock", lock, &e)),
        }
        if same_file(&file, lock) {
            return Ok(file);
        }
    }
    Err(Error::other(busy_message(target, lock)))
}

/// Whether `path` still names the open `file`.
#[cfg(unix)]
fn same_file(file: &fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Whether `path` still names the open `file` (elsewhere a file that is open
/// cannot be removed, so it does).
#[cfg(not(unix))]
fn same_file(_file: &fs::File, path: &Path) -> bool {
    path.exists()
}

/// Removes the temporary folders `.NAME.stiffness-PID.tmp` in `parent` (the
/// caller holds the target's lock, so their runs are gone); best effort.
fn remove_stale_temps(parent: &Path, name: &str) {
    let dir = if parent.as_os_str().is_empty() {
        Path::new(".")
    } else {
        parent
    };
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let prefix = format!(".{name}.stiffness-");
    for entry in entries.flatten().take(MAX_LISTED) {
        let file_name = entry.file_name();
        let Some(pid) = file_name
            .to_str()
            .and_then(|f| f.strip_prefix(&prefix))
            .and_then(|f| f.strip_suffix(".tmp"))
        else {
            continue;
        };
        if !pid.is_empty()
            && pid.bytes().all(|b| b.is_ascii_digit())
            && entry.file_type().is_ok_and(|t| t.is_dir())
        {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

fn io_error(what: &str, path: &Path, e: &std::io::Error) -> Error {
    Error::other(format!("cannot {what} {}: {e}", path.display()))
}

impl OutDir {
    /// Prepares writing `target` for the command `kind`: checks that it is a
    /// folder or absent (bad usage otherwise), creates its missing parent
    /// folders and the temporary folder beside it, and lists the files of
    /// an existing target that the command does not write.
    pub fn begin(target: &Path, kind: &FolderKind) -> Result<Self, Error> {
        if target.as_os_str().is_empty() {
            return Err(Error::input("--out: the folder name is empty"));
        }
        if target.exists() && !target.is_dir() {
            return Err(Error::input(format!(
                "--out {}: exists and is not a folder",
                target.display()
            )));
        }
        // The temporary folder sits beside the target: resolve `.` and `..`
        // of an existing target to find its parent and name.
        let resolved = if target.exists() {
            fs::canonicalize(target).map_err(|e| io_error("read", target, &e))?
        } else {
            target.to_path_buf()
        };
        let name = resolved
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| {
                Error::input(format!(
                    "--out {}: give a folder with a name (not a root or '..')",
                    target.display()
                ))
            })?;
        let parent = resolved.parent().map(Path::to_path_buf).unwrap_or_default();
        let foreign = if target.is_dir() {
            foreign_files(target, kind)
        } else {
            Vec::new()
        };
        let mut reg = cleanup::lock();
        let created = if parent.as_os_str().is_empty() {
            Vec::new()
        } else {
            cleanup::create_dirs(&mut reg, &parent).map_err(|e| {
                Error::other(format!(
                    "cannot create the folder {}: {e}",
                    parent.display()
                ))
            })?
        };
        let lock_path = parent.join(format!(".{name}.stiffness.lock"));
        let lock = match take_lock(target, &lock_path) {
            Ok(lock) => lock,
            Err(e) => {
                for t in created.into_iter().rev() {
                    reg.remove(t);
                }
                return Err(e);
            }
        };
        // Registered only once held: a refused run leaves the other run's
        // lock file alone. Removed when the run ends, committed or not.
        let lock_token = reg.register(Kind::TempFile, &lock_path);
        remove_stale_temps(&parent, &name);
        let temp = parent.join(format!(".{name}.stiffness-{}.tmp", std::process::id()));
        let temp_token = reg.register(Kind::TempDir, &temp);
        if let Err(e) = fs::create_dir(&temp) {
            reg.remove(temp_token);
            reg.remove(lock_token);
            for t in created.into_iter().rev() {
                reg.remove(t);
            }
            return Err(io_error("create the folder", &temp, &e));
        }
        drop(reg);
        Ok(Self {
            kind: *kind,
            target: target.to_path_buf(),
            temp,
            temp_token: Some(temp_token),
            created,
            lock_token: Some(lock_token),
            manifest: Vec::new(),
            foreign,
            _lock: lock,
        })
    }

    /// The target folder.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Files already in the target that this command does not write (left
    /// alone), relative and sorted.
    pub fn foreign(&self) -> &[String] {
        &self.foreign
    }

    /// The warning for [`OutDir::foreign`] files, if any: `DIR already holds
    /// files learn does not write: a.txt, b.csv; left alone`.
    pub fn foreign_warning(&self) -> Option<String> {
        if self.foreign.is_empty() {
            return None;
        }
        const SHOWN: usize = 10;
        let mut list = self
            .foreign
            .iter()
            .take(SHOWN)
            .cloned()
            .collect::<Vec<_>>()
            .join(", ");
        if self.foreign.len() > SHOWN {
            let _ = write!(list, " and {} more", self.foreign.len() - SHOWN);
        }
        Some(format!(
            "{} already holds files {} does not write: {list}; left alone",
            self.target.display(),
            self.kind.command
        ))
    }

    /// The manifest so far (the files written, in order).
    pub fn manifest(&self) -> &[ManifestEntry] {
        &self.manifest
    }

    /// Writes one file (a relative `/`-separated name the command owns, not
    /// `summary.json`) into the temporary folder.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), Error> {
        let valid = !name.is_empty()
            && !name.starts_with('/')
            && name
                .split('/')
                .all(|c| !c.is_empty() && c != "." && c != "..");
        if !valid || name == SUMMARY || !self.kind.owns(name) {
            return Err(Error::other(format!(
                "internal error: {} does not write a file named '{name}'",
                self.kind.command
            )));
        }
        if self.manifest.iter().any(|m| m.file == name) {
            return Err(Error::other(format!(
                "internal error: {name} written twice"
            )));
        }
        let path = self.temp.join(name);
        let _reg = cleanup::lock();
        write_file(&path, bytes)?;
        self.manifest.push(ManifestEntry::of(name, bytes));
        Ok(())
    }

    /// Adds the `manifest` to `summary`, checks that it holds only finite
    /// numbers, writes it as `summary.json` last and moves the folder into
    /// place (see the module docs).
    pub fn commit(mut self, summary: &mut Value) -> Result<(), Error> {
        let Value::Object(map) = summary else {
            return Err(Error::other(
                "internal error: the summary is not a JSON object",
            ));
        };
        map.insert(
            "manifest".into(),
            Value::Array(self.manifest.iter().map(ManifestEntry::to_json).collect()),
        );
        let place = self.target.join(SUMMARY).display().to_string();
        check_json_finite(&place, summary)?;
        let text = serde_json::to_string_pretty(summary)
            .map_err(|e| Error::other(format!("cannot format {place}: {e}")))?;
        let mut reg = cleanup::lock();
        write_file(&self.temp.join(SUMMARY), text.as_bytes())?;
        if !self.target.exists() {
            match fs::rename(&self.temp, &self.target) {
                Ok(()) => {
                    self.release_all(&mut reg);
                    return Ok(());
                }
                // Created meanwhile by someone else: merge into it below.
                Err(_) if self.target.is_dir() => {}
                Err(e) => return Err(io_error("create the folder", &self.target, &e)),
            }
        }
        self.merge_into_existing()?;
        if let Some(t) = self.temp_token.take() {
            reg.remove(t);
        }
        self.release_all(&mut reg);
        Ok(())
    }

    /// Replaces the command's old files in the existing target by the new
    /// ones; `summary.json` goes first and comes back last.
    fn merge_into_existing(&self) -> Result<(), Error> {
        let mut old = owned_files(&self.target, &self.kind);
        old.sort_by_key(|f| f != SUMMARY);
        for f in &old {
            let p = self.target.join(f);
            fs::remove_file(&p).map_err(|e| io_error("remove the old file", &p, &e))?;
        }
        // Folders emptied by the removal (e.g. figures/) go too; the new run
        // creates them again when it writes there.
        for f in &old {
            if let Some((dir, _)) = f.rsplit_once('/') {
                let _ = fs::remove_dir(self.target.join(dir));
            }
        }
        for m in self
            .manifest
            .iter()
            .map(|m| m.file.as_str())
            .chain([SUMMARY])
        {
            let (from, to) = (self.temp.join(m), self.target.join(m));
            if let Some(parent) = to.parent() {
                fs::create_dir_all(parent)
                    .map_err(|e| io_error("create the folder", parent, &e))?;
            }
            fs::rename(&from, &to).map_err(|e| io_error("move into place", &to, &e))?;
        }
        Ok(())
    }

    fn release_all(&mut self, reg: &mut cleanup::Registry) {
        if let Some(t) = self.temp_token.take() {
            reg.release(t);
        }
        for t in self.created.drain(..) {
            reg.release(t);
        }
    }
}

impl Drop for OutDir {
    /// A run that did not commit leaves nothing: the temporary folder and the
    /// folders created for the target are removed. Committed or not, the
    /// lock file goes (then the lock is released).
    fn drop(&mut self) {
        let mut reg = cleanup::lock();
        if let Some(t) = self.temp_token.take() {
            reg.remove(t);
        }
        if let Some(t) = self.lock_token.take() {
            reg.remove(t);
        }
        for t in self.created.drain(..).rev() {
            reg.remove(t);
        }
    }
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    if let Some(parent) = path.parent() {
        fs::create_dir_all(parent).map_err(|e| io_error("create the folder", parent, &e))?;
    }
    let mut f = fs::File::create(path).map_err(|e| io_error("write", path, &e))?;
    f.write_all(bytes)
        .and_then(|()| f.sync_all())
        .map_err(|e| io_error("write", path, &e))
}

/// Most entries looked at when listing a folder (a bound on the work for a
/// target such as a home folder).
const MAX_LISTED: usize = 100_000;

/// Every file under `dir`, relative and `/`-separated, sorted (folders are
/// descended into; at most [`MAX_LISTED`] entries).
fn list_files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![(dir.to_path_buf(), String::new())];
    let mut seen = 0usize;
    while let Some((path, rel)) = stack.pop() {
        let Ok(rd) = fs::read_dir(&path) else {
            continue;
        };
        for e in rd.filter_map(Result::ok) {
            seen += 1;
            if seen > MAX_LISTED {
                break;
            }
            let name = e.file_name().to_string_lossy().into_owned();
            let r = if rel.is_empty() {
                name
            } else {
                format!("{rel}/{name}")
            };
            match e.file_type() {
                Ok(t) if t.is_dir() => stack.push((e.path(), r)),
                _ => out.push(r),
            }
        }
    }
    out.sort();
    out
}

fn owned_files(dir: &Path, kind: &FolderKind) -> Vec<String> {
    list_files(dir)
        .into_iter()
        .filter(|f| kind.owns(f))
        .collect()
}

fn foreign_files(dir: &Path, kind: &FolderKind) -> Vec<String> {
    list_files(dir)
        .into_iter()
        .filter(|f| !kind.owns(f))
        .collect()
}

/// Checks a finished folder: `summary.json` exists and parses, and every file
/// of its manifest exists with that size and SHA-256. Returns the manifest;
/// the error says what is missing or different (an interrupted run, or files
/// changed since).
pub fn verify(dir: &Path) -> Result<Vec<ManifestEntry>, String> {
    let path = dir.join(SUMMARY);
    let text = fs::read_to_string(&path).map_err(|e| {
        format!(
            "{}: no readable summary.json ({e}): an interrupted or unfinished run",
            dir.display()
        )
    })?;
    let summary: Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: not JSON: {e}", path.display()))?;
    let list = summary
        .get("manifest")
        .and_then(Value::as_array)
        .ok_or_else(|| format!("{}: no manifest", path.display()))?;
    let mut out = Vec::with_capacity(list.len());
    for item in list {
        let file = item.get("file").and_then(Value::as_str);
        let bytes = item.get("bytes").and_then(Value::as_u64);
        let sha = item.get("sha256").and_then(Value::as_str);
        let (Some(file), Some(bytes), Some(sha)) = (file, bytes, sha) else {
            return Err(format!(
                "{}: malformed manifest entry {item}",
                path.display()
            ));
        };
        let data = fs::read(dir.join(file))
            .map_err(|e| format!("{}: manifest file {file}: {e}", dir.display()))?;
        let got = ManifestEntry::of(file, &data);
        if got.bytes != bytes || got.sha256 != sha {
            return Err(format!(
                "{}: {file} does not match the manifest ({} bytes, sha256 {}; manifest: {bytes} bytes, {sha})",
                dir.display(),
                got.bytes,
                got.sha256
            ));
        }
        out.push(got);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const KIND: FolderKind = FolderKind {
        command: "learn",
        owned: &["model.cbor", "stiffness.csv", "figures/*", SUMMARY],
    };

    fn scratch(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("stiffness-outdir-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(dir: &Path) -> Vec<String> {
        list_files(dir)
    }

    #[test]
    fn a_second_run_into_the_same_folder_fails_at_once_and_the_first_is_whole() {
        let d = scratch("busy");
        let target = d.join("out");
        let mut first = OutDir::begin(&target, &KIND).unwrap();
        let err = OutDir::begin(&target, &KIND).unwrap_err();
        assert!(!err.is_input());
        assert!(
            err.to_string()
                .contains("another stiffness run is writing into this folder"),
            "{err}"
        );
        first.write("model.cbor", b"m").unwrap();
        let mut summary = json!({});
        first.commit(&mut summary).unwrap();
        assert_eq!(verify(&target).unwrap().len(), 1);
        // The lock went with the first run, and its file too.
        assert!(!d.join(".out.stiffness.lock").exists());
        let again = OutDir::begin(&target, &KIND).unwrap();
        assert!(
            d.join(".out.stiffness.lock").is_file(),
            "held while it runs"
        );
        drop(again);
        assert_eq!(names(&d), ["out/model.cbor", "out/summary.json"]);
    }

    #[test]
    fn a_locked_folder_in_a_new_parent_leaves_no_debris_when_refused() {
        let d = scratch("busy-new");
        let target = d.join("new/out");
        let first = OutDir::begin(&target, &KIND).unwrap();
        assert!(OutDir::begin(&target, &KIND).is_err());
        drop(first);
        assert!(names(&d).is_empty(), "{:?}", names(&d));
        assert!(!d.join("new").exists());
    }

    #[test]
    fn a_lock_file_removed_by_its_run_is_not_locked_by_the_next() {
        let d = scratch("unlinked");
        let target = d.join("out");
        let lock = d.join(".out.stiffness.lock");
        // A lock file a killed run left (SIGKILL removes nothing) is reused.
        fs::write(&lock, b"").unwrap();
        let first = OutDir::begin(&target, &KIND).unwrap();
        // What a second run sees between opening the file and locking it,
        // if the first run ended meanwhile: the path names another file.
        let opened = fs::File::open(&lock).unwrap();
        drop(first);
        assert!(!lock.exists());
        assert!(opened.try_lock().is_ok(), "the unlinked file is free");
        assert!(!same_file(&opened, &lock));
        let second = OutDir::begin(&target, &KIND).unwrap();
        assert!(same_file(&fs::File::open(&lock).unwrap(), &lock));
        assert!(
            OutDir::begin(&target, &KIND).is_err(),
            "the path's file is held"
        );
        drop(second);
    }

    #[test]
    fn temporary_folders_of_dead_runs_are_removed_by_the_next_run() {
        let d = scratch("stale");
        let stale = d.join(".out.stiffness-4000001.tmp");
        fs::create_dir_all(stale.join("figures")).unwrap();
        fs::write(stale.join("figures/a.svg"), b"<svg/>").unwrap();
        // Not ours to touch: another target's, and a name with no PID.
        let other = d.join(".other.stiffness-4000002.tmp");
        let odd = d.join(".out.stiffness-x.tmp");
        fs::create_dir_all(&other).unwrap();
        fs::create_dir_all(&odd).unwrap();
        let mut dir = OutDir::begin(&d.join("out"), &KIND).unwrap();
        assert!(!stale.exists());
        assert!(other.is_dir() && odd.is_dir());
        dir.write("model.cbor", b"m").unwrap();
        dir.commit(&mut json!({})).unwrap();
    }

    #[test]
    fn patterns_match_exact_names_and_one_folder_level() {
        assert!(KIND.owns("model.cbor"));
        assert!(KIND.owns("figures/a.svg"));
        assert!(!KIND.owns("figures"));
        assert!(!KIND.owns("figures/"));
        assert!(!KIND.owns("figures/x/a.svg"));
        assert!(!KIND.owns("notes.txt"));
        assert!(!KIND.owns("figuresx/a.svg"));
    }

    #[test]
    fn fresh_folder_appears_whole_with_a_matching_manifest() {
        let d = scratch("fresh");
        let target = d.join("a/b/out");
        let mut dir = OutDir::begin(&target, &KIND).unwrap();
        assert!(!target.exists(), "the target appears only on commit");
        dir.write("model.cbor", b"\x01\x02").unwrap();
        dir.write("figures/k.svg", b"<svg/>").unwrap();
        let mut summary = json!({"links": 20});
        dir.commit(&mut summary).unwrap();
        assert_eq!(
            names(&target),
            vec!["figures/k.svg", "model.cbor", "summary.json"]
        );
        let manifest = verify(&target).unwrap();
        assert_eq!(manifest.len(), 2);
        assert_eq!(manifest[0].file, "model.cbor");
        assert_eq!(manifest[0].bytes, 2);
        // SHA-256 of the bytes 01 02, computed independently.
        assert_eq!(
            manifest[0].sha256,
            "a12871fee210fb8619291eaea194581cbd2531e4b23759d225f6806923f63222"
        );
        assert_eq!(summary["manifest"][1]["file"], "figures/k.svg");
        let on_disk: Value =
            serde_json::from_str(&fs::read_to_string(target.join(SUMMARY)).unwrap()).unwrap();
        assert_eq!(on_disk, summary);
        // Nothing else beside the target.
        assert_eq!(
            names(&d.join("a/b")),
            vec!["out/figures/k.svg", "out/model.cbor", "out/summary.json"]
        );
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn old_run_is_replaced_and_foreign_files_are_left_alone() {
        let d = scratch("old");
        let target = d.join("out");
        let mut first = OutDir::begin(&target, &KIND).unwrap();
        first.write("model.cbor", b"old model").unwrap();
        first.write("stiffness.csv", b"old").unwrap();
        first.write("figures/old.svg", b"<svg/>").unwrap();
        first.commit(&mut json!({})).unwrap();
        fs::write(target.join("notes.txt"), b"mine").unwrap();
        fs::create_dir_all(target.join("extra")).unwrap();
        fs::write(target.join("extra/data.bin"), b"mine too").unwrap();

        let mut second = OutDir::begin(&target, &KIND).unwrap();
        assert_eq!(second.foreign(), ["extra/data.bin", "notes.txt"]);
        let w = second.foreign_warning().unwrap();
        assert!(
            w.ends_with(
                "already holds files learn does not write: extra/data.bin, notes.txt; left alone"
            ),
            "{w}"
        );
        second.write("model.cbor", b"new model").unwrap();
        second.write("figures/new.svg", b"<svg></svg>").unwrap();
        second.commit(&mut json!({"run": 2})).unwrap();
        assert_eq!(
            names(&target),
            vec![
                "extra/data.bin",
                "figures/new.svg",
                "model.cbor",
                "notes.txt",
                "summary.json"
            ],
            "old stiffness.csv and figures/old.svg must be gone"
        );
        assert_eq!(fs::read(target.join("model.cbor")).unwrap(), b"new model");
        assert_eq!(fs::read(target.join("notes.txt")).unwrap(), b"mine");
        assert_eq!(verify(&target).unwrap().len(), 2);
        assert!(
            names(&d).iter().all(|n| n.starts_with("out/")),
            "{:?}",
            names(&d)
        );
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn failure_midway_leaves_nothing_it_created() {
        let d = scratch("fail");
        let target = d.join("a/b/c");
        {
            let mut dir = OutDir::begin(&target, &KIND).unwrap();
            dir.write("model.cbor", b"x").unwrap();
            assert!(dir.write("../escape", b"x").is_err());
            assert!(dir.write("summary.json", b"x").is_err());
            assert!(dir.write("other.txt", b"x").is_err());
            // dropped without commit: the run failed
        }
        assert!(
            names(&d).is_empty() && !d.join("a").exists(),
            "{:?}",
            names(&d)
        );
        // An existing target keeps its old, complete run when the new one fails.
        let target = d.join("out");
        let mut first = OutDir::begin(&target, &KIND).unwrap();
        first.write("model.cbor", b"old").unwrap();
        first.commit(&mut json!({})).unwrap();
        {
            let mut second = OutDir::begin(&target, &KIND).unwrap();
            second.write("model.cbor", b"new").unwrap();
        }
        assert_eq!(fs::read(target.join("model.cbor")).unwrap(), b"old");
        assert!(verify(&target).is_ok());
        assert_eq!(names(&d), vec!["out/model.cbor", "out/summary.json"]);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn non_finite_summary_is_refused_and_leaves_nothing() {
        let d = scratch("nan");
        let target = d.join("out");
        let mut dir = OutDir::begin(&target, &KIND).unwrap();
        dir.write("model.cbor", b"x").unwrap();
        let e = dir
            .commit(&mut json!({"kp_t_contrast_distal": f64::NAN}))
            .unwrap_err();
        assert!(e.to_string().contains("kp_t_contrast_distal"), "{e}");
        assert!(names(&d).is_empty(), "{:?}", names(&d));
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn interrupted_or_changed_folders_are_recognised() {
        let d = scratch("verify");
        let target = d.join("out");
        let mut dir = OutDir::begin(&target, &KIND).unwrap();
        dir.write("stiffness.csv", b"t,s\n").unwrap();
        dir.commit(&mut json!({})).unwrap();
        assert!(verify(&target).is_ok());
        fs::write(target.join("stiffness.csv"), b"t,s,x\n").unwrap();
        assert!(verify(&target).unwrap_err().contains("does not match"));
        fs::remove_file(target.join(SUMMARY)).unwrap();
        assert!(verify(&target).unwrap_err().contains("interrupted"));
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_file_as_target_is_bad_usage() {
        let d = scratch("file");
        let f = d.join("x");
        fs::write(&f, b"x").unwrap();
        let e = OutDir::begin(&f, &KIND).unwrap_err();
        assert!(e.is_input());
        fs::remove_dir_all(&d).unwrap();
    }
}
