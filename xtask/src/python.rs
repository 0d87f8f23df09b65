//! The Python side: a venv under `tests/.venv` with pinned FMPy, NumPy, SciPy, pytest,
//! pythonfmu, ecospy, maturin, pandas and Dask (`tests/requirements.txt`), created on first use
//! and refreshed when the requirements change; and the wheel of the Python package, built with
//! the FMUs and systems of `cargo xtask fmus` as its package data.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::run::{run, workspace_root};

pub struct Venv {
    dir: PathBuf,
}

impl Venv {
    pub fn python(&self) -> PathBuf {
        self.dir.join("bin").join("python")
    }
}

/// Creates (or reuses) the venv and installs the pinned requirements.
pub fn ensure_venv() -> Result<Venv, String> {
    let root = workspace_root();
    let dir = root.join("tests").join(".venv");
    let requirements = root.join("tests").join("requirements.txt");
    let wanted = fs::read_to_string(&requirements)
        .map_err(|e| format!("reading {}: {e}", requirements.display()))?;
    let stamp = dir.join(".installed-requirements");
    let venv = Venv { dir: dir.clone() };
    if fs::read_to_string(&stamp).ok().as_deref() == Some(wanted.as_str()) && venv.python().exists()
    {
        // The system packages are checked on every run (a few `sh -c` tests), not only when
        // the venv is made: a tool added to ../shared/tools since then may need one.
        ensure_system_libraries()?;
        return Ok(venv);
    }
    if !venv.python().exists() {
        let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".to_string());
        run(Command::new(python).arg("-m").arg("venv").arg(&dir))?;
    }
    run(Command::new(venv.python())
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "-r",
        ])
        .arg(&requirements))?;
    ensure_system_libraries()?;
    fs::write(&stamp, wanted).map_err(|e| format!("writing {}: {e}", stamp.display()))?;
    Ok(venv)
}

/// What the Python tests need from the system, each with the Debian package that provides it:
/// ecospy's native library links against oneTBB (`libtbb12`); the browser test of the report
/// opens it in headless Chromium (`chromium`).
const SYSTEM_PACKAGES: [(&str, &str); 2] = [
    ("ldconfig -p | grep -q 'libtbb.so.12'", "libtbb12"),
    ("command -v chromium >/dev/null", "chromium"),
];

/// The prebuilt OMSimulator 2.1.3 of `../shared/tools` (tests/test_ssp_interop.py runs it when it
/// is there) links against ICU 72 (`libicu72`).
const OMSIMULATOR: &str = "../shared/tools/OMSimulator-2.1.3/OMSimulator";
const OMSIMULATOR_PACKAGE: (&str, &str) = ("ldconfig -p | grep -q 'libicuuc.so.72'", "libicu72");

/// Installs the missing system packages when we may (root with apt-get, as on CI); otherwise
/// says what to install.
fn ensure_system_libraries() -> Result<(), String> {
    let omsimulator = workspace_root().join(OMSIMULATOR).exists();
    let missing: Vec<&str> = SYSTEM_PACKAGES
        .iter()
        .chain(omsimulator.then_some(&OMSIMULATOR_PACKAGE))
        .filter(|(check, _)| {
            !Command::new("sh")
                .args(["-c", check])
                .status()
                .is_ok_and(|s| s.success())
        })
        .map(|(_, package)| *package)
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    let is_root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.stdout.starts_with(b"0"));
    if is_root && Path::new("/usr/bin/apt-get").exists() {
        run(Command::new("sh").args([
            "-c",
            &format!(
                "apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq {}",
                missing.join(" ")
            ),
        ]))
    } else {
        Err(format!(
            "the Python tests need the Debian packages {0} (apt-get install {0})",
            missing.join(" ")
        ))
    }
}

/// Environment a test needs to load pythonfmu-built FMUs (they embed the venv's Python).
pub fn add_runtime_env(command: &mut Command, venv: &Venv) {
    command.env("VIRTUAL_ENV", &venv.dir);
    let path = std::env::var("PATH").unwrap_or_default();
    command.env("PATH", format!("{}:{path}", venv.dir.join("bin").display()));
}

/// Builds the third-party test FMUs with pythonfmu into `target/pythonfmu`; returns the folder.
pub fn build_pythonfmu_fmus(venv: &Venv) -> Result<PathBuf, String> {
    let root = workspace_root();
    let out = root.join("target").join("pythonfmu");
    let script = root.join("orchestrator/import/tests/data/pythonfmu/build.sh");
    if !script.exists() {
        return Err(format!("{} is missing", script.display()));
    }
    let mut command = Command::new("bash");
    command.arg(&script).arg(venv.python()).arg(&out);
    add_runtime_env(&mut command, venv);
    run(&mut command)?;
    Ok(out)
}

/// Runs pytest over `tests/`, with the pythonfmu-built FMUs in `pythonfmu_dir` and the wheel
/// the fresh-venv test installs (`tests/test_python_wheel.py`).
pub fn pytest(venv: &Venv, pythonfmu_dir: Option<&Path>, wheel: &Path) -> Result<(), String> {
    let mut command = Command::new(venv.python());
    command.args(["-m", "pytest", "tests", "-q", "-p", "no:cacheprovider"]);
    add_runtime_env(&mut command, venv);
    if let Some(dir) = pythonfmu_dir {
        command.env("ORCHESTRATOR_TEST_PYTHONFMU_DIR", dir);
    }
    command.env("ORCHESTRATOR_TEST_WHEEL", wheel);
    run(&mut command)
}

/// The Python package's data folder: what `cargo xtask fmus` packaged, copied in before each
/// wheel build (generated, ignored by git).
const PACKAGE_DATA: &str = "orchestrator/python/python/ce150_orchestrator/data";

/// Refills the package's data folder with `packaged` (the archives `package::fmus` wrote, each
/// at its path below `target/fmu/`, so `target/fmu/fmi3/X.fmu` becomes `data/fmi3/X.fmu`), so
/// the wheel carries exactly what the packaging step lists.
fn stage_package_data(packaged: &[PathBuf]) -> Result<(), String> {
    let root = workspace_root();
    let data = root.join(PACKAGE_DATA);
    let fmu_dir = root.join("target").join("fmu");
    if data.exists() {
        fs::remove_dir_all(&data).map_err(|e| format!("removing {}: {e}", data.display()))?;
    }
    for file in packaged {
        let relative = match file.strip_prefix(&fmu_dir) {
            Ok(relative) => relative.to_path_buf(),
            Err(_) => PathBuf::from(
                file.file_name()
                    .ok_or_else(|| format!("{}: no file name", file.display()))?,
            ),
        };
        let target = data.join(relative);
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent)
                .map_err(|e| format!("creating {}: {e}", parent.display()))?;
        }
        fs::copy(file, &target)
            .map_err(|e| format!("copying {} to {}: {e}", file.display(), target.display()))?;
    }
    Ok(())
}

/// Builds the wheel of the Python package (`orchestrator/python`, PyO3 abi3) with the venv's
/// maturin into `target/wheels/`, carrying `packaged` (the output of `package::fmus`) as package
/// data; returns the wheel's path.
pub fn build_wheel(venv: &Venv, packaged: &[PathBuf]) -> Result<PathBuf, String> {
    stage_package_data(packaged)?;
    let root = workspace_root();
    let out = root.join("target").join("wheels");
    let _ = fs::remove_dir_all(&out);
    let maturin = venv.dir.join("bin").join("maturin");
    // `run` works in the workspace root: name the package's manifest (its pyproject.toml is
    // found beside it).
    run(Command::new(&maturin)
        .args(["build", "--release", "--quiet", "--manifest-path"])
        .arg(root.join("orchestrator").join("python").join("Cargo.toml"))
        .arg("--out")
        .arg(&out))?;
    fs::read_dir(&out)
        .map_err(|e| format!("reading {}: {e}", out.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "whl"))
        .ok_or_else(|| format!("maturin wrote no wheel into {}", out.display()))
}

/// `cargo xtask wheel`: packages the FMUs and systems, builds the wheel that carries them and
/// prints its path (for `pip install`).
pub fn wheel() -> Result<(), String> {
    let packaged = crate::package::fmus()?;
    let venv = ensure_venv()?;
    let wheel = build_wheel(&venv, &packaged)?;
    println!("xtask: wrote {}", wheel.display());
    Ok(())
}

/// Installs `wheel` into the venv, replacing an older build (its dependencies are the venv's
/// pinned ones).
pub fn install_wheel(venv: &Venv, wheel: &Path) -> Result<(), String> {
    run(Command::new(venv.python())
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "--force-reinstall",
            "--no-deps",
        ])
        .arg(wheel))
}
