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
