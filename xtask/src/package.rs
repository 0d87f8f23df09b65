//! Packaging of our FMUs into `.fmu` archives.
//!
//! Layout of each archive (FMI 2.0, section 2.3):
//! ```text
//! modelDescription.xml            generated from the model's declaration
//! binaries/<platform>/<id>.<ext>  the cdylib of the `dist` profile, platform folder from the target
//! documentation/index.html        generated from the same declaration
//! resources/...                   the model's resources directory, if it has one
//! ```
//! The output is deterministic: entries in a fixed order with a fixed timestamp, so the same
//! sources give byte-identical archives (and the GUID changes only with the interface).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use fmi_export::Model;
use fmu_controller::FiscFmu;
use fmu_pid::PidFmu;
use fmu_plant::Ce150Fmu;

use crate::run::{cargo, workspace_root};

/// One FMU of ours: its model type (through functions) and where its pieces are.
struct FmuSpec {
    identifier: &'static str,
    /// Cargo package of the cdylib.
    package: &'static str,
    /// Library base name of the cdylib (`lib<name>.so`).
    library: &'static str,
    /// Resources shipped in `resources/`, relative to the workspace root.
    resources_dir: Option<&'static str>,
    model_description: fn() -> Result<String, String>,
    documentation: fn() -> String,
    /// The FMI 3.0 FMU's, from the same declaration.
    model_description3: fn() -> Result<String, String>,
    documentation3: fn() -> String,
}

fn xml_of<M: Model>() -> Result<String, String> {
    let md = fmi_export::fmi2::describe::model_description::<M>()?;
    let problems = md.check();
    if !problems.is_empty() {
        let list: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
        return Err(format!(
            "the generated model description of {} fails its own checks:\n  {}",
            M::declaration().model_identifier,
            list.join("\n  ")
        ));
    }
    Ok(md.to_xml())
}

/// The FMI 3.0 model description, refused on any problem of the FMI 3.0 check.
fn xml3_of<M: Model>() -> Result<String, String> {
    let md = fmi_export::fmi3::describe::model_description::<M>()?;
    let problems = md.check();
    if !problems.is_empty() {
        let list: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
        return Err(format!(
            "the generated FMI 3.0 model description of {} fails its own checks:\n  {}",
            M::declaration().model_identifier,
            list.join("\n  ")
        ));
    }
    Ok(md.to_xml())
}

const FMUS: [FmuSpec; 3] = [
    FmuSpec {
        identifier: "CE150",
        package: "ce150-fmu",
        library: "ce150_fmu",
        resources_dir: None,
        model_description: xml_of::<Ce150Fmu>,
        documentation: fmi_export::fmi2::describe::documentation_html::<Ce150Fmu>,
        model_description3: xml3_of::<Ce150Fmu>,
        documentation3: fmi_export::fmi3::describe::documentation_html::<Ce150Fmu>,
    },
    FmuSpec {
        identifier: "FISC",
        package: "fisc-fmu",
        library: "fisc_fmu",
        resources_dir: Some("fmu-controller/resources"),
        model_description: xml_of::<FiscFmu>,
        documentation: fmi_export::fmi2::describe::documentation_html::<FiscFmu>,
        model_description3: xml3_of::<FiscFmu>,
        documentation3: fmi_export::fmi3::describe::documentation_html::<FiscFmu>,
    },
    FmuSpec {
        identifier: "PID",
        package: "pid-fmu",
        library: "pid_fmu",
        resources_dir: Some("fmu-pid/resources"),
        model_description: xml_of::<PidFmu>,
        documentation: fmi_export::fmi2::describe::documentation_html::<PidFmu>,
        model_description3: xml3_of::<PidFmu>,
        documentation3: fmi_export::fmi3::describe::documentation_html::<PidFmu>,
    },
];

/// The FMI platform folder and shared-library extension of the target we build for.
fn platform() -> Result<(&'static str, &'static str), String> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Ok(("linux64", "so")),
        ("linux", "x86") => Ok(("linux32", "so")),
        ("windows", "x86_64") => Ok(("win64", "dll")),
        ("windows", "x86") => Ok(("win32", "dll")),
        ("macos", _) => Ok(("darwin64", "dylib")),
        (os, arch) => Err(format!("no FMI 2.0 platform folder for {os}/{arch}")),
    }
}

/// The FMI 3.0 platform tuple (`<arch>-<os>`, FMI 3.0 section 2.5.1.1) of the target.
fn platform3() -> Result<&'static str, String> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Ok("x86_64-linux"),
        ("linux", "x86") => Ok("x86-linux"),
        ("linux", "aarch64") => Ok("aarch64-linux"),
        ("windows", "x86_64") => Ok("x86_64-windows"),
        ("windows", "x86") => Ok("x86-windows"),
        ("macos", "x86_64") => Ok("x86_64-darwin"),
        ("macos", "aarch64") => Ok("aarch64-darwin"),
        (os, arch) => Err(format!("no FMI 3.0 platform tuple for {os}/{arch}")),
    }
}

fn library_file_name(library: &str, ext: &str) -> String {
    match ext {
        "dll" => format!("{library}.dll"),
        _ => format!("lib{library}.{ext}"),
    }
}

/// `cargo xtask describe CE150|FISC|PID`.
pub fn describe(identifier: Option<&str>) -> Result<(), String> {
    let spec = FMUS
        .iter()
        .find(|s| Some(s.identifier) == identifier)
        .ok_or_else(|| format!("describe takes one of {}", identifiers().join(", ")))?;
    print!("{}", (spec.model_description)()?);
    Ok(())
}

/// The identifiers of our FMUs, in packaging order.
pub fn identifiers() -> Vec<&'static str> {
    FMUS.iter().map(|spec| spec.identifier).collect()
}

/// `cargo xtask fmus`: builds and packages every FMU, FMI 2.0 in `target/fmu/` and FMI 3.0 in
/// `target/fmu/fmi3/`; returns the FMI 2.0 archive paths.
pub fn fmus() -> Result<Vec<PathBuf>, String> {
    let root = workspace_root();
    // The profile of what ships (Cargo.toml, `[profile.dist]`).
    let mut args = vec!["build", "--profile", "dist"];
    for spec in &FMUS {
        args.extend(["-p", spec.package]);
    }
    cargo(&args)?;
    let (platform, ext) = platform()?;
    let out_dir = root.join("target").join("fmu");
    let mut written = Vec::new();
    for spec in &FMUS {
        let (xml, documentation) = ((spec.model_description)()?, (spec.documentation)());
        written.push(package(
            &root,
            &out_dir,
            spec,
            platform,
            ext,
            xml,
            documentation,
        )?);
    }
    written.extend(write_ssps(&root, &out_dir)?);
    // `target/fmu/fmi3/`: the FMI 3.0 FMUs (the same libraries, which export both standards,
    // under `binaries/<arch>-<os>/`) and the study systems over them (the same `.ssd`s: the FMI
    // 3.0 FMUs keep the FMI 2.0 names). Written beside, not returned: what the callers ship
    // (the Python wheel) stays FMI 2.0.
    let out_dir3 = out_dir.join("fmi3");
    for spec in &FMUS {
        let (xml, documentation) = ((spec.model_description3)()?, (spec.documentation3)());
        package(
            &root,
            &out_dir3,
            spec,
            platform3()?,
            ext,
            xml,
            documentation,
        )?;
    }
    write_ssps(&root, &out_dir3)?;
    Ok(written)
}

/// `out_dir/<identifier>.fmu` of `spec`: `xml`, the `dist` library under
/// `binaries/<platform>/`, `documentation`, the resources.
fn package(
    root: &Path,
    out_dir: &Path,
    spec: &FmuSpec,
    platform: &str,
    ext: &str,
    xml: String,
    documentation: String,
) -> Result<PathBuf, String> {
    fs::create_dir_all(out_dir).map_err(|e| format!("creating {}: {e}", out_dir.display()))?;
    let library = root
        .join("target")
        .join("dist")
        .join(library_file_name(spec.library, ext));
    let binary = fs::read(&library).map_err(|e| format!("reading {}: {e}", library.display()))?;
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".to_string(), xml.into_bytes()),
        (
            format!("binaries/{platform}/{}.{ext}", spec.identifier),
            binary,
        ),
        (
            "documentation/index.html".to_string(),
            documentation.into_bytes(),
        ),
    ];
    if let Some(dir) = spec.resources_dir {
        entries.extend(resource_entries(&root.join(dir))?);
    }
    let path = out_dir.join(format!("{}.fmu", spec.identifier));
    write_zip(&path, &entries)?;
    println!("xtask: wrote {}", path.display());
    Ok(path)
}

/// The systems of the study, `systems/ce150-*.ssd`, sorted.
pub fn study_systems(root: &Path) -> Result<Vec<PathBuf>, String> {
    let dir = root.join("systems");
    let read = fs::read_dir(&dir).map_err(|e| format!("reading {}: {e}", dir.display()))?;
    let mut systems = Vec::new();
    for entry in read {
        let path = entry
            .map_err(|e| format!("reading {}: {e}", dir.display()))?
            .path();
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        if name.starts_with("ce150-") && name.ends_with(".ssd") {
            systems.push(path);
        }
    }
    systems.sort();
    Ok(systems)
}

/// `target/fmu/<system>.ssp` for every study system: its `.ssd` as `SystemStructure.ssd` and the
/// FMUs its components name under `resources/` (where the `.ssd`'s `source`s point), so that the
/// archive runs on its own.
fn write_ssps(root: &Path, out_dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut written = Vec::new();
    for ssd in study_systems(root)? {
        let description = ssp_system::read_ssd(&ssd).map_err(|e| e.to_string())?;
        let mut entries = vec![(
            "SystemStructure.ssd".to_string(),
            fs::read(&ssd).map_err(|e| format!("reading {}: {e}", ssd.display()))?,
        )];
        for component in &description.components {
            let Some(source) = &component.source else {
                continue;
            };
            let Some(file) = source.strip_prefix("resources/") else {
                return Err(format!(
                    "{}: component {} has source {source}, not resources/NAME.fmu",
                    ssd.display(),
                    component.name
                ));
            };
            if entries.iter().any(|(name, _)| name == source) {
                continue;
            }
            let fmu = out_dir.join(file);
            let bytes = fs::read(&fmu).map_err(|e| format!("reading {}: {e}", fmu.display()))?;
            entries.push((source.clone(), bytes));
        }
        let stem = ssd
            .file_stem()
            .and_then(|s| s.to_str())
            .ok_or_else(|| format!("{}: no file name", ssd.display()))?;
        let path = out_dir.join(format!("{stem}.ssp"));
        write_zip(&path, &entries)?;
        println!("xtask: wrote {}", path.display());
        written.push(path);
    }
    Ok(written)
}

/// Every file under `dir`, as `resources/<relative path>`, sorted.
fn resource_entries(dir: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut files = Vec::new();
    let read = fs::read_dir(dir).map_err(|e| format!("reading {}: {e}", dir.display()))?;
    for entry in read {
        let entry = entry.map_err(|e| format!("reading {}: {e}", dir.display()))?;
        let path = entry.path();
        if path.is_file() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let bytes = fs::read(&path).map_err(|e| format!("reading {}: {e}", path.display()))?;
            files.push((format!("resources/{name}"), bytes));
        }
    }
    files.sort();
    Ok(files)
}

fn write_zip(path: &Path, entries: &[(String, Vec<u8>)]) -> Result<(), String> {
    use zip::write::SimpleFileOptions;
    let file = fs::File::create(path).map_err(|e| format!("creating {}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    // A fixed timestamp (the zip epoch) makes the archive reproducible.
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default())
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| format!("{}: adding {name}: {e}", path.display()))?;
        zip.write_all(bytes)
            .map_err(|e| format!("{}: writing {name}: {e}", path.display()))?;
    }
    zip.finish()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same entries give byte-identical archives (fixed timestamps and order).
    #[test]
    fn archives_are_reproducible() {
        let dir = tempfile::tempdir().unwrap();
        let entries = vec![
            (
                "modelDescription.xml".to_string(),
                b"<fmiModelDescription/>".to_vec(),
            ),
            ("binaries/linux64/X.so".to_string(), vec![7u8; 4096]),
        ];
        let (a, b) = (dir.path().join("a.fmu"), dir.path().join("b.fmu"));
        write_zip(&a, &entries).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1100));
        write_zip(&b, &entries).unwrap();
        assert_eq!(fs::read(&a).unwrap(), fs::read(&b).unwrap());
    }

    /// The generated model descriptions pass our own checks and name the right identifiers.
    #[test]
    fn generated_model_descriptions_are_valid() {
        for spec in &FMUS {
            let xml = (spec.model_description)().unwrap();
            let md = model_description::ModelDescription::from_xml(&xml).unwrap();
            assert_eq!(md.co_simulation.unwrap().model_identifier, spec.identifier);
        }
        assert_eq!(identifiers(), ["CE150", "FISC", "PID"]);
    }

    /// The FMI 3.0 model descriptions pass the FMI 3.0 check (xml3_of refuses any problem), read
    /// back to what was written, and keep every FMI 2.0 name.
    #[test]
    fn generated_fmi3_model_descriptions_are_valid() {
        for spec in &FMUS {
            let xml = (spec.model_description3)().unwrap();
            let md3 = model_description::fmi3::ModelDescription::from_xml(&xml).unwrap();
            assert_eq!(md3.to_xml(), xml);
            let cs = md3.co_simulation.as_ref().unwrap();
            assert_eq!(cs.interface.model_identifier, spec.identifier);
            let md2 =
                model_description::ModelDescription::from_xml(&(spec.model_description)().unwrap())
                    .unwrap();
            assert_eq!(md3.model_exchange.is_some(), md2.model_exchange.is_some());
            for v in &md2.model_variables {
                assert!(md3.variable_by_name(&v.name).is_some(), "{}", v.name);
            }
            assert_eq!(md3.model_variables.len(), md2.model_variables.len() + 1);
        }
    }

    /// Every study system is packed, and every FMU its components name is one we package.
    #[test]
    fn every_study_system_names_only_packaged_fmus() {
        let systems = study_systems(&workspace_root()).unwrap();
        let names: Vec<String> = systems
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["ce150-fisc.ssd", "ce150-pid.ssd"]);
        for ssd in &systems {
            let description = ssp_system::read_ssd(ssd).unwrap();
            for component in &description.components {
                let source = component.source.as_deref().unwrap();
                let identifier = source
                    .strip_prefix("resources/")
                    .and_then(|s| s.strip_suffix(".fmu"))
                    .unwrap();
                assert!(identifiers().contains(&identifier), "{source}");
            }
        }
    }
}
