//! File input and output.
//!
//! Reading: vehicle files, whose JSON errors name the field path
//! (`units[0].stroke_limits_m: …`).
//!
//! Writing: every output of every command goes through one [`OutputSet`]:
//! the files are gathered in memory (or, for a long history, streamed to a
//! [`StagedFile`] while the run goes on), then committed so that the set
//! appears complete or not at all, and nothing of an existing file is lost:
//!
//! - **files** (`OutputSet::files`): every file is first written in full to a
//!   temporary sibling `.NAME.hps-tmp.PID` (created new, synced); only when
//!   all are written is each renamed over its target, the previous target
//!   kept as a hard link `.NAME.hps-old.PID` until the whole set is in place.
//!   A failure before the renames removes every temporary and leaves the
//!   targets untouched; a failure during them puts the previous files back.
//! - **a folder** (`OutputSet::folder`, `report`): the files go into a
//!   temporary sibling folder `.NAME.hps-tmp.PID`; an existing folder is moved
//!   aside to `.NAME.hps-old.PID`, the new one is moved in, and the old one is
//!   removed. An existing folder is replaced only if it is empty or looks like
//!   an hps report (it has `index.html` and `study.json`).
//!
//! A target of the wrong kind (a regular file where a folder is expected, or
//! a folder where a file is expected) is refused before anything is written.
//!
//! **The window.** A rename sequence is not atomic as a whole. Killed
//! (SIGKILL, power loss) during the renames of a file set, some targets hold
//! the new content and the others the old, each file complete. Killed between
//! the two renames of a folder swap, the target is briefly absent and its old
//! content sits in `.NAME.hps-old.PID`. SIGINT, SIGTERM and SIGHUP are caught
//! ([`install_signal_cleanup`]): the process finishes the file operation in
//! progress, rolls back the uncommitted set (temporaries removed, moved-aside
//! content put back) and exits with 128 + the signal number.
//!
//! **Stale temporaries.** Before it writes into a folder, a run sweeps that
//! folder for `.NAME.hps-tmp.PID` and `.NAME.hps-old.PID` entries left by an
//! hps process that is gone: one whose PID is not running (checked through
//! `/proc`), or whose entry is older than [`STALE_AGE`] (PID reuse, or no
//! `/proc`). A stale `hps-old` whose target is missing is moved back (the
//! killed swap is undone); otherwise stale entries are removed. Leftovers of
//! older hps versions (`.NAME.tmpPID`, `.NAME.oldPID`) are treated the same
//! way, but only for the names the run itself writes.
//!
//! **Fault injection** (tests only): `HPS_TEST_FAULT` holds comma-separated
//! `disk-full-after=BYTES` (writes fail with "no space left" once the set has
//! written that many bytes), `delay-per-file-ms=MS` (sleep after each
//! temporary file), `delay-in-swap-ms=MS` (sleep inside the folder swap's
//! window), `fail-rename-at=I` (the rename of the I-th file of a set fails).

use std::collections::BTreeMap;
use std::ffi::OsString;
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, SystemTime};

use anyhow::{anyhow, bail, Context, Result};
use hps_model::{Vehicle, VehicleError};

/// A temporary older than this is stale even if its PID is running (the PID
/// was reused) or cannot be checked (no `/proc`). A commit takes seconds.
pub const STALE_AGE: Duration = Duration::from_secs(3600);

/// Reads and validates a vehicle file.
pub fn read_vehicle(path: &Path) -> Result<Vehicle> {
    let text = fs::read_to_string(path)
        .with_context(|| format!("cannot read vehicle file {}", path.display()))?;
    parse_vehicle(&text).with_context(|| format!("invalid vehicle file {}", path.display()))
}

/// Parses and validates vehicle JSON (hps-model's parser); a JSON error is
/// reported with the path of the field where it occurred.
pub fn parse_vehicle(text: &str) -> Result<Vehicle> {
    match Vehicle::from_json_str(text) {
        Ok(v) => Ok(v),
        Err(VehicleError::Json(msg)) => Err(anyhow!(json_error_with_path(text).unwrap_or(msg))),
        Err(e) => Err(e.into()),
    }
}

/// The JSON text every `--json` output is written as: pretty, with a final
/// line end.
pub fn json_text(value: &impl serde::Serialize) -> Result<String> {
    Ok(serde_json::to_string_pretty(value)? + "\n")
}

/// The JSON error of `text` with its field path, e.g.
/// `units[0].stroke_limits_m: too many values (trailing characters at line 65 column 22)`.
fn json_error_with_path(text: &str) -> Option<String> {
    let mut de = serde_json::Deserializer::from_str(text);
    let err = match serde_path_to_error::deserialize::<_, Vehicle>(&mut de) {
        Ok(_) => return de.end().err().map(|e| e.to_string()),
        Err(e) => e,
    };
    let path = err.path().to_string();
    let inner = err.into_inner();
    let msg = inner.to_string();
    if path.is_empty() || path == "." {
        return Some(msg);
    }
    // Inside a value, "trailing characters" means a sequence had more
    // elements than its field holds (e.g. a 3-element `stroke_limits_m`).
    Some(if msg.starts_with("trailing characters") {
        format!("{path}: too many values for this field ({msg})")
    } else {
        format!("{path}: {msg}")
    })
}

// ---------------------------------------------------------------------------
// Fault injection (tests only).

/// Test hooks of [`OutputSet::commit`] (see the module docs).
#[derive(Clone, Debug, Default)]
pub struct Faults {
    /// Writes fail with `StorageFull` once this many bytes have been written.
    pub disk_full_after: Option<u64>,
    /// Sleep after each temporary file.
    pub delay_per_file: Option<Duration>,
    /// Sleep between moving an old folder aside and moving the new one in.
    pub delay_in_swap: Option<Duration>,
    /// The rename of this file of a set (0-based) fails.
    pub fail_rename_at: Option<u64>,
}

impl Faults {
    /// The hooks named in `HPS_TEST_FAULT` (none if unset).
    pub fn from_env() -> Result<Faults> {
        let Ok(spec) = std::env::var("HPS_TEST_FAULT") else {
            return Ok(Faults::default());
        };
        let mut f = Faults::default();
        for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (key, value) = item.split_once('=').unwrap_or((item, ""));
            let n: u64 = value.parse().map_err(|_| {
                anyhow!("HPS_TEST_FAULT: `{item}`: expected KEY=NUMBER (a count of bytes or ms)")
            })?;
            match key {
                "disk-full-after" => f.disk_full_after = Some(n),
                "delay-per-file-ms" => f.delay_per_file = Some(Duration::from_millis(n)),
                "delay-in-swap-ms" => f.delay_in_swap = Some(Duration::from_millis(n)),
                "fail-rename-at" => f.fail_rename_at = Some(n),
                _ => bail!(
                    "HPS_TEST_FAULT: unknown key `{key}`: expected disk-full-after, delay-per-file-ms, delay-in-swap-ms or fail-rename-at"
                ),
            }
        }
        Ok(f)
    }
}

/// A writer that fails like a full disk once its byte budget is spent.
struct Limited<'a, W> {
    inner: W,
    left: &'a mut Option<u64>,
}

impl<W: Write> Write for Limited<'_, W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self.left {
            Some(0) if !buf.is_empty() => Err(io::Error::new(
                io::ErrorKind::StorageFull,
                "no space left on device (injected by HPS_TEST_FAULT)",
            )),
            Some(left) => {
                let n = buf.len().min(usize::try_from(*left).unwrap_or(usize::MAX));
                let n = self.inner.write(&buf[..n])?;
                *left -= n as u64;
                Ok(n)
            }
            None => self.inner.write(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

// ---------------------------------------------------------------------------
// What a commit in progress has done, so that an error, a signal or a panic
// can undo it.

#[derive(Debug)]
enum Undo {
    /// A temporary file or folder: removed.
    Temp(PathBuf),
    /// The previous content of `target`, kept at `aside` (a hard link for a
    /// file, the moved folder for a folder). Undone: put back over (or at)
    /// `target` if the new content is already there (`replaced`) or the
    /// target was moved away (`folder`); otherwise just removed.
    Aside {
        aside: PathBuf,
        target: PathBuf,
        folder: bool,
        replaced: bool,
    },
    /// Left over after a completed commit: removed either way.
    Discard(PathBuf),
    /// A file moved into place where there was none: removed on rollback,
    /// kept once the set is complete.
    NewFile(PathBuf),
    /// A folder created for the outputs: removed if still empty.
    CreatedDir(PathBuf),
}

/// Commits in progress, by commit id.
static PENDING: Mutex<Vec<(u64, Vec<Undo>)>> = Mutex::new(Vec::new());
static NEXT_ID: AtomicU64 = AtomicU64::new(1);

fn pending() -> MutexGuard<'static, Vec<(u64, Vec<Undo>)>> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

fn remove_any(p: &Path) {
    match fs::symlink_metadata(p) {
        Ok(m) if m.is_dir() => {
            fs::remove_dir_all(p).ok();
        }
        Ok(_) => {
            fs::remove_file(p).ok();
        }
        Err(_) => {}
    }
}

fn undo(entries: Vec<Undo>) {
    for u in entries.into_iter().rev() {
        match u {
            Undo::Temp(p) | Undo::Discard(p) => remove_any(&p),
            Undo::Aside {
                aside,
                target,
                folder,
                replaced,
            } => {
                if replaced || (folder && !target.exists()) {
                    fs::rename(&aside, &target).ok();
                } else {
                    remove_any(&aside);
                }
            }
            Undo::NewFile(p) => {
                fs::remove_file(&p).ok();
            }
            Undo::CreatedDir(p) => {
                fs::remove_dir(&p).ok();
            }
        }
    }
}

/// Undoes every commit in progress, for the panic hook. It does not wait:
/// if the panicking thread holds the lock itself, unwinding drops the
/// commit's transaction, which rolls it back.
pub fn try_rollback_all() {
    if let Ok(mut g) = PENDING.try_lock() {
        for (_, entries) in g.drain(..) {
            undo(entries);
        }
    }
}

/// Undoes every commit in progress, prints `message` (if any) to stderr,
/// ignoring errors, and exits with `code`. The lock is held until the end,
/// so no commit can take another step.
pub fn exit(code: i32, message: Option<&str>) -> ! {
    let mut g = pending();
    for (_, entries) in g.drain(..) {
        undo(entries);
    }
    if let Some(m) = message {
        let _ = writeln!(io::stderr().lock(), "{}", crate::out::printable(m));
    }
    std::process::exit(code)
}

/// Catches SIGINT, SIGTERM and SIGHUP: rolls back the commit in progress and
/// exits with 128 + the signal. A second signal while the first is handled
/// ends the process at once.
pub fn install_signal_cleanup() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        use std::sync::atomic::AtomicBool;
        use std::sync::Arc;
        let again = Arc::new(AtomicBool::new(false));
        for sig in [SIGINT, SIGTERM, SIGHUP] {
            signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&again))
                .ok();
        }
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
            return;
        };
        std::thread::spawn(move || {
            if let Some(sig) = signals.forever().next() {
                again.store(true, Ordering::SeqCst);
                exit(
                    128 + sig,
                    Some(&format!(
                        "hps: stopped by signal {sig}; unfinished outputs removed, existing files left as they were"
                    )),
                );
            }
        });
    }
}

/// One commit's log of undo steps, registered in [`PENDING`].
struct Txn {
    id: u64,
}

impl Txn {
    fn new() -> Txn {
        let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
        pending().push((id, Vec::new()));
        Txn { id }
    }

    /// Runs one file operation under the lock, with this commit's log.
    fn step<T>(&self, f: impl FnOnce(&mut Vec<Undo>) -> Result<T>) -> Result<T> {
        let mut g = pending();
        let log = match g.iter_mut().find(|(id, _)| *id == self.id) {
            Some((_, log)) => log,
            None => bail!("output commit was rolled back"),
        };
        f(log)
    }

    /// Moves `other`'s undo steps into this commit's log, under one lock.
    fn adopt(&self, other: &Txn) -> Result<()> {
        let mut g = pending();
        let moved = match g.iter().position(|(id, _)| *id == other.id) {
            Some(i) => g.remove(i).1,
            None => bail!("output commit was rolled back"),
        };
        match g.iter_mut().find(|(id, _)| *id == self.id) {
            Some((_, log)) => {
                log.extend(moved);
                Ok(())
            }
            None => {
                undo(moved);
                bail!("output commit was rolled back")
            }
        }
    }

    fn take(&self) -> Vec<Undo> {
        let mut g = pending();
        match g.iter().position(|(id, _)| *id == self.id) {
            Some(i) => g.remove(i).1,
            None => Vec::new(),
        }
    }

    /// Undoes everything this commit did.
    fn rollback(&self) {
        let mut g = pending();
        if let Some(i) = g.iter().position(|(id, _)| *id == self.id) {
            undo(g.remove(i).1);
        }
    }

    /// The set is in place: whatever was kept aside is removed.
    fn finish(&self) {
        let mut g = pending();
        if let Some((_, log)) = g.iter_mut().find(|(id, _)| *id == self.id) {
            for u in log.iter_mut() {
                if let Undo::Aside { aside, .. } = u {
                    *u = Undo::Discard(std::mem::take(aside));
                }
            }
            for u in log.drain(..) {
                if let Undo::Discard(p) = u {
                    remove_any(&p);
                }
            }
        }
        drop(g);
        self.take();
    }
}

impl Drop for Txn {
    fn drop(&mut self) {
        // Normally empty by now (finished or rolled back).
        self.rollback();
    }
}

// ---------------------------------------------------------------------------
// Names of temporaries.

const TMP: &str = "hps-tmp";
const OLD: &str = "hps-old";

fn sibling(target: &Path, kind: &str, pid: u32) -> Result<PathBuf> {
    let name = target
        .file_name()
        .ok_or_else(|| anyhow!("{}: expected a path that ends in a name", target.display()))?;
    let mut s = OsString::from(".");
    s.push(name);
    s.push(format!(".{kind}.{pid}"));
    Ok(parent_of(target).join(s))
}

fn parent_of(p: &Path) -> PathBuf {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

#[derive(Debug, PartialEq)]
enum TempKind {
    Tmp,
    Old,
}

/// `(.NAME.hps-tmp.PID | .NAME.hps-old.PID)` → `(NAME, kind, pid)`.
fn parse_temp(file_name: &str) -> Option<(&str, TempKind, u32)> {
    let rest = file_name.strip_prefix('.')?;
    let (head, pid) = rest.rsplit_once('.')?;
    let pid: u32 = pid
        .parse()
        .ok()
        .filter(|_| pid.bytes().all(|b| b.is_ascii_digit()))?;
    let (name, kind) = head.rsplit_once('.')?;
    let kind = match kind {
        TMP => TempKind::Tmp,
        OLD => TempKind::Old,
        _ => return None,
    };
    (!name.is_empty()).then_some((name, kind, pid))
}

/// Older hps versions' `.NAME.tmpPID` / `.NAME.oldPID`, for a known NAME.
fn parse_legacy<'a>(file_name: &'a str, names: &[String]) -> Option<(&'a str, TempKind, u32)> {
    let rest = file_name.strip_prefix('.')?;
    for (tag, kind) in [(".tmp", TempKind::Tmp), (".old", TempKind::Old)] {
        if let Some(i) = rest.rfind(tag) {
            let (name, pid) = (&rest[..i], &rest[i + tag.len()..]);
            if !pid.is_empty()
                && pid.bytes().all(|b| b.is_ascii_digit())
                && names.iter().any(|n| n == name)
            {
                return Some((name, kind, pid.parse().ok()?));
            }
        }
    }
    None
}

fn pid_alive(pid: u32) -> Option<bool> {
    if pid == std::process::id() {
        return Some(true);
    }
    Path::new("/proc/self")
        .exists()
        .then(|| Path::new(&format!("/proc/{pid}")).exists())
}

fn older_than(p: &Path, age: Duration) -> bool {
    fs::symlink_metadata(p)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| SystemTime::now().duration_since(t).ok())
        .is_some_and(|d| d > age)
}

fn registered(g: &[(u64, Vec<Undo>)], p: &Path) -> bool {
    g.iter().flat_map(|(_, log)| log).any(|u| match u {
        Undo::Temp(q) | Undo::Discard(q) | Undo::CreatedDir(q) | Undo::NewFile(q) => q == p,
        Undo::Aside { aside, .. } => aside == p,
    })
}

/// Sweeps `dir` for stale temporaries (see the module docs); `names` are the
/// names this run writes there (for older versions' leftovers).
/// Returns what it did, one line each.
pub fn sweep_stale(dir: &Path, names: &[String]) -> Vec<String> {
    let mut done = Vec::new();
    let Ok(entries) = fs::read_dir(dir) else {
        return done;
    };
    let mut found: Vec<(PathBuf, PathBuf, TempKind)> = Vec::new();
    for e in entries.flatten() {
        let file_name = e.file_name();
        let Some(s) = file_name.to_str() else {
            continue;
        };
        let Some((name, kind, pid)) = parse_temp(s).or_else(|| parse_legacy(s, names)) else {
            continue;
        };
        let path = e.path();
        let own = pid == std::process::id();
        let stale = own || pid_alive(pid) == Some(false) || older_than(&path, STALE_AGE);
        if stale {
            found.push((path, dir.join(name), kind));
        }
    }
    // Old content first (back to a missing target), then temporaries.
    found.sort_by_key(|(_, _, k)| *k != TempKind::Old);
    let g = pending();
    for (path, target, kind) in found {
        if registered(&g, &path) {
            continue; // a commit of this process in progress
        }
        if kind == TempKind::Old && fs::symlink_metadata(&target).is_err() {
            if fs::rename(&path, &target).is_ok() {
                done.push(format!(
                    "restored {} from {} (left by an interrupted run)",
                    target.display(),
                    path.display()
                ));
            }
        } else {
            remove_any(&path);
            done.push(format!(
                "removed {} (left by an interrupted run)",
                path.display()
            ));
        }
    }
    done
}

// ---------------------------------------------------------------------------
// The output set.

enum Target {
    Files,
    Folder(PathBuf),
}

/// What one file of a set holds.
enum Content {
    /// The bytes, written at commit.
    Bytes(Vec<u8>),
    /// Already written, as a temporary beside the target.
    Staged(StagedFile),
}

/// A file streamed while a run goes on (a long history), straight into the
/// temporary `.NAME.hps-tmp.PID` beside its target `NAME`, so its content
/// never has to be held in memory. It becomes part of an [`OutputSet`] with
/// [`OutputSet::add_staged`] (under `NAME` or another name in the same
/// folder) and appears only when the set is committed; dropped, or on a
/// signal, the temporary (and any folder created for it) is removed.
pub struct StagedFile {
    tmp: PathBuf,
    file: io::BufWriter<fs::File>,
    /// Bytes left before an injected "disk full" (`HPS_TEST_FAULT`).
    left: Option<u64>,
    /// Bytes written so far (they count against the set's fault budget too).
    written: u64,
    txn: Txn,
}

impl StagedFile {
    /// Starts the file that will become `target` (refused if `target` is a
    /// folder; missing parent folders are created, stale temporaries swept).
    pub fn create(target: &Path) -> Result<StagedFile> {
        check_file_target(target)?;
        let name = target
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| anyhow!("{}: expected a file name", target.display()))?
            .to_string();
        let txn = Txn::new();
        let dir = parent_of(target);
        create_dirs(&txn, &dir)?;
        sweep_stale(&dir, &[name]);
        let tmp = sibling(target, TMP, std::process::id())?;
        let file = txn.step(|log| {
            remove_any(&tmp);
            let f = fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&tmp)
                .with_context(|| format!("cannot create {}", tmp.display()))?;
            log.push(Undo::Temp(tmp.clone()));
            Ok(f)
        })?;
        Ok(StagedFile {
            tmp,
            file: io::BufWriter::with_capacity(1 << 16, file),
            left: Faults::from_env()?.disk_full_after,
            written: 0,
            txn,
        })
    }

    /// Flushes and syncs the content (errors of a full disk show here).
    fn finish(&mut self) -> Result<()> {
        self.file
            .flush()
            .and_then(|_| self.file.get_ref().sync_all())
            .with_context(|| format!("cannot write {}", self.tmp.display()))
    }
}

impl Write for StagedFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = Limited {
            inner: &mut self.file,
            left: &mut self.left,
        }
        .write(buf)?;
        self.written += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

/// Outputs gathered in memory and committed as a set (see the module docs).
pub struct OutputSet {
    target: Target,
    /// Paths (absolute or relative to the working folder for `Files`,
    /// relative to the folder for `Folder`) and contents.
    entries: BTreeMap<PathBuf, Content>,
}

impl OutputSet {
    /// Files at their own paths, written into existing or new folders.
    pub fn files() -> OutputSet {
        OutputSet {
            target: Target::Files,
            entries: BTreeMap::new(),
        }
    }

    /// A folder replaced as a whole; entries are relative to it.
    pub fn folder(dir: &Path) -> OutputSet {
        OutputSet {
            target: Target::Folder(dir.to_path_buf()),
            entries: BTreeMap::new(),
        }
    }

    /// Adds one file. The same path twice is an error (one would overwrite
    /// the other).
    pub fn add(&mut self, path: impl Into<PathBuf>, data: impl Into<Vec<u8>>) -> Result<()> {
        self.insert(path.into(), Content::Bytes(data.into()))
    }

    /// Adds a file already streamed to `staged` (a file set only), to appear
    /// at `path`, which must be in the folder `staged` was created for.
    pub fn add_staged(&mut self, path: impl Into<PathBuf>, staged: StagedFile) -> Result<()> {
        let path = path.into();
        if let Target::Folder(_) = self.target {
            bail!(
                "{}: a streamed file cannot go into a folder set",
                path.display()
            );
        }
        if parent_of(&path) != parent_of(&staged.tmp) {
            bail!(
                "{}: expected a name in the folder of {}",
                path.display(),
                staged.tmp.display()
            );
        }
        self.insert(path, Content::Staged(staged))
    }

    fn insert(&mut self, path: PathBuf, content: Content) -> Result<()> {
        if let Target::Folder(_) = self.target {
            if path.is_absolute()
                || path
                    .components()
                    .any(|c| !matches!(c, std::path::Component::Normal(_)))
            {
                bail!(
                    "{}: expected a plain path inside the output folder",
                    path.display()
                );
            }
        }
        if self.entries.insert(path.clone(), content).is_some() {
            bail!(
                "{}: two outputs of this run have the same name",
                path.display()
            );
        }
        Ok(())
    }

    /// Number of files in the set.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the set has no file.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Commits the set with the fault hooks of `HPS_TEST_FAULT`.
    pub fn commit(self) -> Result<()> {
        let faults = Faults::from_env()?;
        self.commit_with(&faults)
    }

    /// Commits the set: all of it appears, or none of it and every target is
    /// as it was.
    pub fn commit_with(mut self, faults: &Faults) -> Result<()> {
        let txn = Txn::new();
        let mut budget = faults.disk_full_after;
        let r = match &self.target {
            Target::Files => self.commit_files(&txn, &mut budget, faults),
            Target::Folder(dir) => self.commit_folder(dir, &txn, &mut budget, faults),
        };
        match r {
            Ok(()) => {
                txn.finish();
                Ok(())
            }
            Err(e) => {
                txn.rollback();
                Err(e)
            }
        }
    }

    fn commit_files(&mut self, txn: &Txn, budget: &mut Option<u64>, faults: &Faults) -> Result<()> {
        // Sweep, and refuse a target of the wrong kind, before writing anything.
        let mut dirs: BTreeMap<PathBuf, Vec<String>> = BTreeMap::new();
        for path in self.entries.keys() {
            let name = path
                .file_name()
                .and_then(|n| n.to_str())
                .ok_or_else(|| anyhow!("{}: expected a file name", path.display()))?;
            dirs.entry(parent_of(path))
                .or_default()
                .push(name.to_string());
            check_file_target(path)?;
        }
        for (dir, names) in &dirs {
            create_dirs(txn, dir)?;
            sweep_stale(dir, names);
        }
        let pid = std::process::id();
        // The injected disk fills with what the streamed files already hold.
        let streamed: u64 = self
            .entries
            .values()
            .map(|c| match c {
                Content::Staged(f) => f.written,
                Content::Bytes(_) => 0,
            })
            .sum();
        if let Some(b) = budget {
            *b = b.saturating_sub(streamed);
        }
        let mut temps = Vec::new();
        for (path, content) in &mut self.entries {
            let tmp = match content {
                Content::Bytes(data) => {
                    let tmp = sibling(path, TMP, pid)?;
                    write_temp_file(txn, &tmp, data, budget)
                        .with_context(|| format!("cannot write {}", path.display()))?;
                    tmp
                }
                Content::Staged(staged) => {
                    // From now on this commit owns the temporary (moved under
                    // one lock, so a signal always finds it in one log).
                    txn.adopt(&staged.txn)?;
                    staged
                        .finish()
                        .with_context(|| format!("cannot write {}", path.display()))?;
                    staged.tmp.clone()
                }
            };
            temps.push((tmp, path));
            if let Some(d) = faults.delay_per_file {
                std::thread::sleep(d);
            }
        }
        for (i, (tmp, path)) in temps.iter().enumerate() {
            if faults.fail_rename_at == Some(i as u64) {
                bail!(
                    "cannot move {} into place: rename failure injected by HPS_TEST_FAULT",
                    path.display()
                );
            }
            let old = sibling(path, OLD, pid)?;
            txn.step(|log| {
                let existed = fs::symlink_metadata(path).is_ok();
                if existed {
                    remove_any(&old);
                    // Keep the previous file until the whole set is in place;
                    // without hard links (some file systems) it is replaced
                    // directly, still atomically.
                    if fs::hard_link(path, &old).is_ok() {
                        log.push(Undo::Aside {
                            aside: old.clone(),
                            target: path.to_path_buf(),
                            folder: false,
                            replaced: false,
                        });
                    }
                }
                fs::rename(tmp, path)
                    .with_context(|| format!("cannot move {} into place", path.display()))?;
                log.retain(|u| !matches!(u, Undo::Temp(p) if p == tmp));
                for u in log.iter_mut() {
                    if let Undo::Aside {
                        aside, replaced, ..
                    } = u
                    {
                        if *aside == old {
                            *replaced = true;
                        }
                    }
                }
                if !existed {
                    log.push(Undo::NewFile(path.to_path_buf()));
                }
                Ok(())
            })?;
        }
        Ok(())
    }

    fn commit_folder(
        &self,
        dir: &Path,
        txn: &Txn,
        budget: &mut Option<u64>,
        faults: &Faults,
    ) -> Result<()> {
        let dir = resolve_folder(dir)?;
        let parent = parent_of(&dir);
        let name = dir
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| anyhow!("{}: expected a folder name", dir.display()))?
            .to_string();
        check_folder_target(&dir)?;
        create_dirs(txn, &parent)?;
        sweep_stale(&parent, std::slice::from_ref(&name));
        let pid = std::process::id();
        let tmp = sibling(&dir, TMP, pid)?;
        txn.step(|log| {
            log.push(Undo::Temp(tmp.clone()));
            fs::create_dir(&tmp).with_context(|| format!("cannot create {}", tmp.display()))
        })?;
        for (rel, content) in &self.entries {
            let Content::Bytes(data) = content else {
                bail!(
                    "{}: a streamed file cannot go into a folder set",
                    rel.display()
                );
            };
            let p = tmp.join(rel);
            txn.step(|_| {
                if let Some(sub) = p.parent() {
                    fs::create_dir_all(sub)
                        .with_context(|| format!("cannot create {}", sub.display()))?;
                }
                Ok(())
            })?;
            write_in_temp_folder(txn, &p, data, budget)
                .with_context(|| format!("cannot write {}", dir.join(rel).display()))?;
            if let Some(d) = faults.delay_per_file {
                std::thread::sleep(d);
            }
        }
        let old = sibling(&dir, OLD, pid)?;
        let moved = txn.step(|log| {
            if fs::symlink_metadata(&dir).is_err() {
                return Ok(false);
            }
            remove_any(&old);
            log.push(Undo::Aside {
                aside: old.clone(),
                target: dir.clone(),
                folder: true,
                replaced: false,
            });
            fs::rename(&dir, &old)
                .with_context(|| format!("cannot move the old {} aside", dir.display()))?;
            Ok(true)
        })?;
        if moved {
            if let Some(d) = faults.delay_in_swap {
                std::thread::sleep(d);
            }
        }
        txn.step(|log| {
            fs::rename(&tmp, &dir)
                .with_context(|| format!("cannot move the new {} into place", dir.display()))?;
            log.retain(|u| !matches!(u, Undo::Temp(p) if *p == tmp));
            for u in log.iter_mut() {
                if let Undo::Aside { replaced, .. } = u {
                    *replaced = true;
                }
            }
            Ok(())
        })?;
        Ok(())
    }
}

/// `--out .` or `--out ..` name no folder: use the absolute path instead.
fn resolve_folder(dir: &Path) -> Result<PathBuf> {
    if dir.file_name().is_some() {
        return Ok(dir.to_path_buf());
    }
    let abs = fs::canonicalize(dir)
        .with_context(|| format!("cannot resolve the folder {}", dir.display()))?;
    if abs.file_name().is_none() {
        bail!(
            "cannot replace {} ({}) as a whole: expected a folder below it",
            dir.display(),
            abs.display()
        );
    }
    Ok(abs)
}

/// Refuses a file target that exists as a folder (replacing it would
/// destroy the folder), before anything is written.
pub fn check_file_target(path: &Path) -> Result<()> {
    let Ok(m) = fs::symlink_metadata(path) else {
        return Ok(());
    };
    let kind = m.file_type();
    if kind.is_dir() {
        bail!(
            "cannot write {}: it is a folder, expected a file (or a path that does not exist)",
            path.display()
        );
    }
    if !kind.is_file() {
        // Renaming the new file over it would replace the link, device or
        // FIFO itself (as root, even /dev/null).
        bail!(
            "cannot write {}: it is a {}, not a regular file; hps replaces only regular files (give the file's own path, or a new one); it was left as it is",
            path.display(),
            special_kind(&kind)
        );
    }
    Ok(())
}

/// What a non-regular, non-folder directory entry is, in words.
fn special_kind(kind: &fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_symlink() {
        "symbolic link"
    } else if kind.is_char_device() || kind.is_block_device() {
        "device"
    } else if kind.is_fifo() {
        "FIFO"
    } else if kind.is_socket() {
        "socket"
    } else {
        "special file"
    }
}

/// Refuses a folder target that exists as a file, a link or a special
/// file, or as a folder that is neither empty nor an hps report (which
/// replacing would destroy).
pub fn check_folder_target(dir: &Path) -> Result<()> {
    if let Ok(m) = fs::symlink_metadata(dir) {
        let kind = m.file_type();
        if kind.is_file() {
            bail!(
                "cannot write the folder {}: it is an existing file, expected a folder (or a path that does not exist); the file was left as it is",
                dir.display()
            );
        }
        if !kind.is_dir() {
            bail!(
                "cannot write the folder {}: it is a {}, expected a folder (or a path that does not exist); it was left as it is",
                dir.display(),
                special_kind(&kind)
            );
        }
        if let Err(why) = replaceable(dir) {
            bail!(
                "cannot replace the folder {}: it is not empty and {why}; choose another --out or remove it yourself",
                dir.display()
            );
        }
    }
    Ok(())
}

/// The kinds of file an hps report writes: a folder holding anything else
/// holds a user's file, which replacing the folder would destroy.
const REPORT_EXTENSIONS: [&str; 4] = ["csv", "html", "json", "svg"];

/// An existing folder may be replaced if it is empty or is an hps report:
/// an `index.html`, a `study.json` whose `tool` is hps, and nothing but
/// folders and the kinds of file a report writes. `Err` says why not.
fn replaceable(dir: &Path) -> std::result::Result<(), String> {
    if fs::read_dir(dir).is_ok_and(|mut r| r.next().is_none()) {
        return Ok(());
    }
    let study = fs::read_to_string(dir.join("study.json")).ok();
    let by_hps = study
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v.get("tool")?.as_str().map(|t| t.starts_with("hps ")))
        .unwrap_or(false);
    if !(dir.join("index.html").is_file() && by_hps) {
        return Err(
            "does not look like an hps report (no index.html and study.json written by hps)".into(),
        );
    }
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries = fs::read_dir(&d).map_err(|e| format!("cannot be read ({e})"))?;
        for entry in entries {
            let entry = entry.map_err(|e| format!("cannot be read ({e})"))?;
            let path = entry.path();
            let kind = entry
                .file_type()
                .map_err(|e| format!("cannot be read ({e})"))?;
            if kind.is_dir() {
                stack.push(path);
                continue;
            }
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
            if !kind.is_file() || !REPORT_EXTENSIONS.contains(&ext) {
                return Err(format!(
                    "holds {}, which no hps report writes (it would be lost)",
                    path.display()
                ));
            }
        }
    }
    Ok(())
}

/// Creates `dir` and its missing ancestors, logging each for removal.
fn create_dirs(txn: &Txn, dir: &Path) -> Result<()> {
    let mut missing = Vec::new();
    let mut d = Some(dir);
    while let Some(p) = d.filter(|p| !p.as_os_str().is_empty()) {
        match fs::metadata(p) {
            Ok(m) if m.is_dir() => break,
            Ok(_) => bail!(
                "cannot write into {}: {} is a file, expected a folder",
                dir.display(),
                p.display()
            ),
            Err(_) => missing.push(p.to_path_buf()),
        }
        d = p.parent();
    }
    for p in missing.into_iter().rev() {
        txn.step(|log| {
            fs::create_dir(&p).with_context(|| format!("cannot create folder {}", p.display()))?;
            log.push(Undo::CreatedDir(p.clone()));
            Ok(())
        })?;
    }
    Ok(())
}

/// Writes `data` to a new file at `tmp`, logged as a temporary, synced.
fn write_temp_file(txn: &Txn, tmp: &Path, data: &[u8], budget: &mut Option<u64>) -> Result<()> {
    txn.step(|log| {
        remove_any(tmp);
        log.push(Undo::Temp(tmp.to_path_buf()));
        write_new(tmp, data, budget)
    })
}

/// Writes a file inside the temporary folder (removed with it).
fn write_in_temp_folder(txn: &Txn, p: &Path, data: &[u8], budget: &mut Option<u64>) -> Result<()> {
    txn.step(|_| write_new(p, data, budget))
}

fn write_new(p: &Path, data: &[u8], budget: &mut Option<u64>) -> Result<()> {
    let file = fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(p)
        .with_context(|| format!("cannot create {}", p.display()))?;
    let mut w = Limited {
        inner: io::BufWriter::new(&file),
        left: budget,
    };
    w.write_all(data)
        .and_then(|_| w.flush())
        .with_context(|| format!("cannot write {}", p.display()))?;
    drop(w);
    // Errors of delayed allocation (a full disk on some file systems) show here.
    file.sync_all()
        .with_context(|| format!("cannot write {}", p.display()))?;
    Ok(())
}

/// Writes one file through an [`OutputSet`].
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let mut set = OutputSet::files();
    set.add(path, contents)?;
    set.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("hps-io-{}-{name}", std::process::id()));
        fs::remove_dir_all(&d).ok();
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(d)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    fn full_after(n: u64) -> Faults {
        Faults {
            disk_full_after: Some(n),
            ..Faults::default()
        }
    }

    #[test]
    fn a_full_disk_in_a_file_set_leaves_the_old_files_and_no_temporaries() {
        let d = scratch("files-full");
        fs::write(d.join("a.csv"), "old a").unwrap();
        fs::write(d.join("b.csv"), "old b").unwrap();
        let mut set = OutputSet::files();
        for n in ["a.csv", "b.csv", "c.svg"] {
            set.add(d.join(n), vec![b'x'; 1000]).unwrap();
        }
        // Fails in the middle of the second file.
        let e = set.commit_with(&full_after(1500)).unwrap_err();
        assert!(format!("{e:#}").contains("no space left"), "{e:#}");
        assert_eq!(names(&d), ["a.csv", "b.csv"]);
        assert_eq!(fs::read(d.join("a.csv")).unwrap(), b"old a");
        assert_eq!(fs::read(d.join("b.csv")).unwrap(), b"old b");
        // Fails on the very last byte.
        let mut set = OutputSet::files();
        for n in ["a.csv", "b.csv", "c.svg"] {
            set.add(d.join(n), vec![b'x'; 1000]).unwrap();
        }
        assert!(set.commit_with(&full_after(2999)).is_err());
        assert_eq!(names(&d), ["a.csv", "b.csv"]);
        // Enough room: all three, nothing else.
        let mut set = OutputSet::files();
        for n in ["a.csv", "b.csv", "c.svg"] {
            set.add(d.join(n), vec![b'y'; 1000]).unwrap();
        }
        set.commit_with(&full_after(3000)).unwrap();
        assert_eq!(names(&d), ["a.csv", "b.csv", "c.svg"]);
        assert_eq!(fs::read(d.join("b.csv")).unwrap(), vec![b'y'; 1000]);
    }

    #[test]
    fn a_failed_rename_puts_back_the_files_already_replaced() {
        let d = scratch("rename");
        fs::write(d.join("a.csv"), "old a").unwrap();
        fs::write(d.join("c.csv"), "old c").unwrap();
        let mut set = OutputSet::files();
        for n in ["a.csv", "b.svg", "c.csv"] {
            set.add(d.join(n), "new").unwrap();
        }
        let f = Faults {
            fail_rename_at: Some(2),
            ..Faults::default()
        };
        assert!(set.commit_with(&f).is_err());
        // a.csv was replaced and b.svg created before c.csv failed: both undone.
        assert_eq!(names(&d), ["a.csv", "c.csv"]);
        assert_eq!(fs::read(d.join("a.csv")).unwrap(), b"old a");
        assert_eq!(fs::read(d.join("c.csv")).unwrap(), b"old c");
    }

    #[test]
    fn a_full_disk_in_a_folder_keeps_the_old_folder() {
        let d = scratch("folder-full");
        let out = d.join("report");
        fs::create_dir_all(&out).unwrap();
        fs::write(out.join("index.html"), "old").unwrap();
        fs::write(out.join("study.json"), "{}").unwrap();
        let mut set = OutputSet::folder(&out);
        set.add("index.html", vec![b'n'; 100]).unwrap();
        set.add("tables/t.csv", vec![b'n'; 100]).unwrap();
        assert!(set.commit_with(&full_after(150)).is_err());
        assert_eq!(names(&d), ["report"]);
        assert_eq!(names(&out), ["index.html", "study.json"]);
        assert_eq!(fs::read(out.join("index.html")).unwrap(), b"old");
    }

    #[test]
    fn a_missing_folder_created_for_a_failed_set_is_removed() {
        let d = scratch("created");
        let mut set = OutputSet::files();
        set.add(d.join("new/deeper/a.csv"), vec![1; 10]).unwrap();
        assert!(set.commit_with(&full_after(5)).is_err());
        assert!(names(&d).is_empty(), "{:?}", names(&d));
    }

    #[test]
    fn targets_of_the_wrong_kind_are_refused_untouched() {
        let d = scratch("kind");
        fs::write(d.join("report"), "my notes").unwrap();
        let mut set = OutputSet::folder(&d.join("report"));
        set.add("index.html", "x").unwrap();
        let e = format!("{:#}", set.commit_with(&Faults::default()).unwrap_err());
        assert!(e.contains("is an existing file"), "{e}");
        assert_eq!(fs::read(d.join("report")).unwrap(), b"my notes");
        fs::create_dir(d.join("t2.csv")).unwrap();
        let mut set = OutputSet::files();
        set.add(d.join("t2.csv"), "x").unwrap();
        let e = format!("{:#}", set.commit_with(&Faults::default()).unwrap_err());
        assert!(e.contains("is a folder"), "{e}");
        assert_eq!(names(&d), ["report", "t2.csv"]);
        // A folder that is no report is not replaced either.
        fs::create_dir(d.join("docs")).unwrap();
        fs::write(d.join("docs/thesis.tex"), "years").unwrap();
        let mut set = OutputSet::folder(&d.join("docs"));
        set.add("index.html", "x").unwrap();
        let e = format!("{:#}", set.commit_with(&Faults::default()).unwrap_err());
        assert!(e.contains("does not look like an hps report"), "{e}");
        assert_eq!(fs::read(d.join("docs/thesis.tex")).unwrap(), b"years");
        assert_eq!(names(&d), ["docs", "report", "t2.csv"]);
    }

    #[test]
    fn a_duplicate_output_name_is_an_error() {
        let mut set = OutputSet::files();
        set.add("x/a.csv", "1").unwrap();
        assert!(set.add("x/a.csv", "2").is_err());
        let mut set = OutputSet::folder(Path::new("r"));
        assert!(set.add("../escape.csv", "1").is_err());
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_swept() {
        let d = scratch("sweep");
        // A PID that is not running: a child that has exited.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        child.wait().unwrap();
        let dead = child.id();
        fs::create_dir(d.join(format!(".report.hps-tmp.{dead}"))).unwrap();
        fs::create_dir(d.join(format!(".report.hps-old.{dead}"))).unwrap();
        fs::write(d.join(format!(".report.hps-old.{dead}/index.html")), "old").unwrap();
        fs::write(d.join(format!(".a.csv.hps-tmp.{dead}")), "half").unwrap();
        fs::write(d.join(format!(".b.csv.tmp{dead}")), "legacy").unwrap();
        fs::write(d.join(format!(".c.csv.tmp{dead}")), "not ours").unwrap();
        fs::write(d.join(".notes.old7"), "user backup").unwrap();
        let done = sweep_stale(&d, &["b.csv".to_string()]);
        assert_eq!(done.len(), 4, "{done:?}");
        // The interrupted swap is undone; legacy leftovers of other names
        // and look-alike user files stay.
        assert_eq!(
            names(&d),
            [
                format!(".c.csv.tmp{dead}"),
                ".notes.old7".to_string(),
                "report".to_string()
            ]
        );
        assert_eq!(fs::read(d.join("report/index.html")).unwrap(), b"old");
    }

    #[test]
    fn temporary_names_parse() {
        assert_eq!(
            parse_temp(".bump.csv.hps-tmp.123"),
            Some(("bump.csv", TempKind::Tmp, 123))
        );
        assert_eq!(
            parse_temp(".saglam2016.hps-old.9"),
            Some(("saglam2016", TempKind::Old, 9))
        );
        assert_eq!(parse_temp(".x.hps-tmp.12a"), None);
        assert_eq!(parse_temp(".hps-tmp.12"), None);
        assert_eq!(parse_temp("x.hps-tmp.12"), None);
        assert_eq!(
            parse_legacy(".t2.csv.tmp44", &["t2.csv".into()]),
            Some(("t2.csv", TempKind::Tmp, 44))
        );
        assert_eq!(parse_legacy(".t2.csv.tmp44", &["t3.csv".into()]), None);
    }

    #[test]
    fn vehicle_json_errors_name_the_field() {
        let text = include_str!("../../../fixtures/saglam2016.json");
        let i = text
            .find("\"stroke_limits_m\"")
            .expect("fixture has stroke limits");
        let j = i + text[i..].find(']').unwrap();
        let three = format!(
            "{}\"stroke_limits_m\": [-0.1, 0.1, 0.2{}",
            &text[..i],
            &text[j..]
        );
        let e = format!("{:#}", parse_vehicle(&three).unwrap_err());
        assert!(e.contains("units[0].stroke_limits_m"), "{e}");
        let wrong = text.replacen(
            "\"polytropic_index\": 1.4",
            "\"polytropic_index\": \"1.4\"",
            1,
        );
        let e = format!("{:#}", parse_vehicle(&wrong).unwrap_err());
        assert!(e.contains("units[0].polytropic_index"), "{e}");
    }
}
