//! Where the study finds its systems and FMUs at run time, never through a path fixed when the
//! binary was built: a copied or installed binary works next to the packaged files.
//!
//! The search path, in order:
//! 1. the folders given explicitly (`--system-dir`, and `--fmu-dir` for FMUs);
//! 2. the folder of the running executable;
//! 3. `fmu/` beside the executable's folder (in a cargo build tree, `target/release/` has
//!    `target/fmu/` beside it, where `cargo xtask fmus` packages the FMUs and systems);
//! 4. the current folder.
//!
//! A controller `NAME` of the study is the system `ce150-NAME.ssp` (or `.ssd`) on that path: a
//! new controller is a new system file.

use std::path::{Path, PathBuf};

use crate::StudyError;

/// The system file name of a controller: `ce150-<name>`.
pub fn system_stem(controller: &str) -> String {
    format!("ce150-{controller}")
}

/// The folders to search, explicit ones first (see the module docs).
pub fn search_path(explicit: &[PathBuf]) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = explicit.to_vec();
    if let Some(exe_dir) = std::env::current_exe()
        .ok()
        .and_then(|exe| exe.parent().map(Path::to_path_buf))
    {
        if let Some(build_dir) = exe_dir.parent() {
            dirs.push(exe_dir.clone());
            dirs.push(build_dir.join("fmu"));
        } else {
            dirs.push(exe_dir);
        }
    }
    dirs.push(PathBuf::from("."));
    dirs
}

/// A controller name is a plain name, never a path.
fn is_plain_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// The system of controller `name` on `dirs`: `ce150-<name>.ssp`, else `.ssd`.
pub fn find_system(controller: &str, dirs: &[PathBuf]) -> Result<PathBuf, StudyError> {
    if !is_plain_name(controller) {
        return Err(StudyError(format!(
            "\"{controller}\" is not a controller name (letters, digits, - and _)"
        )));
    }
    let stem = system_stem(controller);
    for dir in dirs {
        for extension in ["ssp", "ssd"] {
            let candidate = dir.join(format!("{stem}.{extension}"));
            if candidate.is_file() {
                return Ok(candidate);
            }
        }
    }
    let shown: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
    Err(StudyError(format!(
        "no system {stem}.ssp or {stem}.ssd for the controller \"{controller}\" in {} \
         (run `cargo xtask fmus`, or give --system-dir or --system)",
        shown.join(", ")
    )))
}

/// The controllers whose systems are on `dirs` (`ce150-NAME.ssp` or `.ssd`), sorted by name.
pub fn controllers(dirs: &[PathBuf]) -> Vec<String> {
    let mut names: Vec<String> = dirs
        .iter()
        .filter_map(|dir| std::fs::read_dir(dir).ok())
        .flat_map(|entries| entries.filter_map(Result::ok))
        .filter_map(|entry| {
            let name = entry.file_name().into_string().ok()?;
            let stem = name
                .strip_suffix(".ssp")
                .or_else(|| name.strip_suffix(".ssd"))?;
            let controller = stem.strip_prefix("ce150-")?;
            is_plain_name(controller).then(|| controller.to_string())
        })
        .collect();
    names.sort();
    names.dedup();
    names
}
