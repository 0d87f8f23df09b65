//! Where the study finds its systems and FMUs at run time, never through a path fixed when the
//! binary was built: a copied or installed binary works next to the packaged files.
//!
//! The search path, in order:
//! 1. the folders given explicitly (`--system-dir`, and `--fmu-dir` for FMUs);
//! 2. the program's own folders ([`installed_dirs`]): for the command line, the folder of the
//!    running executable and `fmu/` beside it (in a cargo build tree, `target/release/` has
//!    `target/fmu/` beside it, where `cargo xtask fmus` packages the FMUs and systems); a
//!    program whose executable is not its own (the Python package runs in the interpreter)
//!    declares its folders instead, once, with [`set_installed_dirs`];
//! 3. the current folder.
//!
//! A controller `NAME` of the study is the system `ce150-NAME.ssp` (or `.ssd`) on that path: a
//! new controller is a new system file.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::StudyError;

/// The program's own folders, when the program declared them ([`set_installed_dirs`]).
static INSTALLED: OnceLock<Vec<PathBuf>> = OnceLock::new();

/// Declares the program's own folders (step 2 of the search path) for this process, in place of
/// the executable's: an embedding such as the Python package, whose executable is the
/// interpreter, names the folder of the data it ships. Once per process; declaring the same
/// folders again is a no-op, other folders are an error (the search path never changes under a
/// running study).
pub fn set_installed_dirs(dirs: Vec<PathBuf>) -> Result<(), StudyError> {
    let set = INSTALLED.get_or_init(|| dirs.clone());
    if *set == dirs {
        Ok(())
    } else {
        let shown: Vec<String> = set.iter().map(|d| d.display().to_string()).collect();
        Err(StudyError(format!(
            "the program's folders are already declared for this process ({})",
            shown.join(", ")
        )))
    }
}

/// The executable's folder and `fmu/` beside it: the command line's own folders.
fn executable_dirs() -> Vec<PathBuf> {
    let Some(exe_dir) = std::env::current_exe()
        .ok()
        .and_then(|exe| exe.parent().map(Path::to_path_buf))
    else {
        return Vec::new();
    };
    match exe_dir.parent().map(|build_dir| build_dir.join("fmu")) {
        Some(beside) => vec![exe_dir, beside],
        None => vec![exe_dir],
    }
}

/// Step 2 of the search path: the folders declared by [`set_installed_dirs`], else the
/// executable's folder and `fmu/` beside it.
pub fn installed_dirs() -> Vec<PathBuf> {
    match INSTALLED.get() {
        Some(dirs) => dirs.clone(),
        None => executable_dirs(),
    }
}

/// The system file name of a controller: `ce150-<name>`.
pub fn system_stem(controller: &str) -> String {
    format!("ce150-{controller}")
}

/// The folders to search, explicit ones first (see the module docs).
pub fn search_path(explicit: &[PathBuf]) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = explicit.to_vec();
    dirs.extend(installed_dirs());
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
