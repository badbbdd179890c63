//! File input and output: reading vehicle files, and atomic writes (a
//! temporary file in the same folder, then a rename) so that a failed run
//! never leaves a partial output behind.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use hps_model::Vehicle;

/// Reads and validates a vehicle file.
pub fn read_vehicle(path: &Path) -> Result<Vehicle> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read vehicle file {}", path.display()))?;
    Vehicle::from_json_str(&text)
        .with_context(|| format!("invalid vehicle file {}", path.display()))
}

/// Writes `contents` to `path` atomically.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create folder {}", dir.display()))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp: PathBuf = dir.join(format!(".{name}.tmp{}", std::process::id()));
    std::fs::write(&tmp, contents).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot move {} into place", path.display()))?;
    Ok(())
}

/// Writes several files into `dir` so that either all appear or none: they
/// go into a fresh temporary sibling folder, which then replaces `dir` (an
/// existing `dir` is moved aside and removed only after the swap).
pub fn write_folder_atomic(
    dir: &Path,
    files: &std::collections::BTreeMap<String, Vec<u8>>,
) -> Result<()> {
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent)
        .with_context(|| format!("cannot create folder {}", parent.display()))?;
    let base = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = parent.join(format!(".{base}.tmp{}", std::process::id()));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).ok();
    }
    let written = (|| -> Result<()> {
        for (name, data) in files {
            let p = tmp.join(name);
            if let Some(sub) = p.parent() {
                std::fs::create_dir_all(sub)
                    .with_context(|| format!("cannot create {}", sub.display()))?;
            }
            std::fs::write(&p, data).with_context(|| format!("cannot write {}", p.display()))?;
        }
        Ok(())
    })();
    if let Err(e) = written {
        std::fs::remove_dir_all(&tmp).ok();
        return Err(e);
    }
    let old = parent.join(format!(".{base}.old{}", std::process::id()));
    if dir.exists() {
        std::fs::rename(dir, &old)
            .with_context(|| format!("cannot move the old {} aside", dir.display()))?;
    }
    std::fs::rename(&tmp, dir)
        .with_context(|| format!("cannot move the new {} into place", dir.display()))?;
    if old.exists() {
        std::fs::remove_dir_all(&old).ok();
    }
    Ok(())
}
