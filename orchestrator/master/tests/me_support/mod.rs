//! The Model Exchange test FMUs: the real Reference FMUs of `../shared/fmus/` (Dahlquist,
//! VanDerPol, BouncingBall, Stair), and the project's probe FMUs of `tests/me_fmus/` built with
//! the system C compiler: the framework and one model file into
//! `binaries/<platform>/<Model>.<ext>`, beside the model's `modelDescription.xml`; optionally
//! packed as a `.fmu` archive, or built without the Co-Simulation functions.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

use fmi_import::{Fmu, PLATFORM};

/// (model identifier, file stem in tests/me_fmus)
pub const MODELS: [(&str, &str); 3] = [
    ("Stair", "stair"),
    ("Integrator", "integrator"),
    ("Gain", "gain"),
];

fn sources() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/me_fmus")
}

/// The FMI 2.0 Reference FMU `name` (`<repo>/../shared/fmus/Reference-FMUs-0.0.41/fmi2/`), or
/// `None` with a note saying why the calling test is skipped.
pub fn reference_fmu(name: &str, test: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/fmus/Reference-FMUs-0.0.41/fmi2")
        .join(format!("{name}.fmu"));
    if path.is_file() {
        Some(path)
    } else {
        println!(
            "note: {test} skipped: the Reference FMU {} is missing (../shared/fmus of the \
             repository)",
            path.display()
        );
        None
    }
}

/// The Reference FMU `name` extracted under `root/name`, its modelDescription.xml passed
/// through `edit`; `None` (with a note) when it is missing.
pub fn reference_dir(
    root: &Path,
    name: &str,
    test: &str,
    edit: impl Fn(&str) -> String,
) -> Option<PathBuf> {
    let fmu = reference_fmu(name, test)?;
    let dir = root.join(name);
    let mut archive = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    for index in 0..archive.len() {
        let mut entry = archive.by_index(index).unwrap();
        let Some(relative) = entry.enclosed_name() else {
            continue;
        };
        let target = dir.join(relative);
        if entry.is_dir() {
            std::fs::create_dir_all(&target).unwrap();
            continue;
        }
        std::fs::create_dir_all(target.parent().unwrap()).unwrap();
        let mut data = Vec::new();
        entry.read_to_end(&mut data).unwrap();
        if entry.name() == "modelDescription.xml" {
            data = edit(std::str::from_utf8(&data).unwrap()).into_bytes();
        }
        std::fs::write(&target, data).unwrap();
    }
    Some(dir)
}

/// The opened Reference FMU `name`, or `None` (with a note) when it is missing.
pub fn open_reference(name: &str, test: &str) -> Option<Fmu> {
    reference_fmu(name, test).map(|path| Fmu::open(&path).unwrap())
}

/// The unpacked probe FMU of `identifier` under `root` (compiled on first use).
pub fn build(root: &Path, identifier: &str) -> PathBuf {
    build_with(root, identifier, false)
}

/// [`build`] as a Model-Exchange-only FMU: the library exports no Co-Simulation function
/// (`-DMODEL_EXCHANGE_ONLY`) and the model description has no `<CoSimulation>`.
pub fn build_model_exchange_only(root: &Path, identifier: &str) -> PathBuf {
    build_with(root, identifier, true)
}

fn build_with(root: &Path, identifier: &str, model_exchange_only: bool) -> PathBuf {
    let stem = MODELS
        .iter()
        .find(|(name, _)| *name == identifier)
        .map(|(_, stem)| *stem)
        .unwrap_or_else(|| panic!("no test model {identifier}"));
    let (platform, extension) = PLATFORM.expect("a platform FMI 2.0 names");
    let dir = root.join(identifier);
    let binaries = dir.join("binaries").join(platform);
    std::fs::create_dir_all(&binaries).unwrap();
    let mut xml = std::fs::read_to_string(sources().join(format!("{stem}.xml"))).unwrap();
    if model_exchange_only {
        xml = without(&xml, "<CoSimulation", "/>");
    }
    std::fs::write(dir.join("modelDescription.xml"), xml).unwrap();
    let library = binaries.join(format!("{identifier}.{extension}"));
    let mut command = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".to_string()));
    command
        .current_dir(sources())
        .args(["-shared", "-fPIC", "-O2", "-std=c11", "-Wall"])
        .arg(format!("-DMODEL_FILE=\"{stem}.h\""));
    if model_exchange_only {
        command.arg("-DMODEL_EXCHANGE_ONLY");
    }
    let output = command
        .arg("framework.c")
        .arg("-o")
        .arg(&library)
        .arg("-lm")
        .output()
        .expect("running the C compiler (cc)");
    assert!(
        output.status.success(),
        "compiling {identifier}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    dir
}

/// `text` without the first part that starts with `start` and ends with `end` (inclusive).
pub fn without(text: &str, start: &str, end: &str) -> String {
    let (before, rest) = text.split_once(start).unwrap();
    let (_, after) = rest.split_once(end).unwrap();
    format!("{before}{after}")
}

/// The opened probe FMU of `identifier`, built under `root`.
pub fn open(root: &Path, identifier: &str) -> Fmu {
    Fmu::open_dir(&build(root, identifier)).unwrap()
}

/// `identifier` packed as `root/<identifier>.fmu`.
pub fn pack(root: &Path, identifier: &str) -> PathBuf {
    let dir = build(root, identifier);
    let archive = root.join(format!("{identifier}.fmu"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&archive).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    let (platform, extension) = PLATFORM.unwrap();
    for relative in [
        "modelDescription.xml".to_string(),
        format!("binaries/{platform}/{identifier}.{extension}"),
    ] {
        zip.start_file(relative.as_str(), options).unwrap();
        zip.write_all(&std::fs::read(dir.join(&relative)).unwrap())
            .unwrap();
    }
    zip.finish().unwrap();
    archive
}

/// A closed loop of the Gain (u = -k y, feedthrough, listed first) and the Integrator (y' = u),
/// connected both ways: under one solver y' = -k y.
pub const LOOP_SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="loop">
  <ssd:System name="loop">
    <ssd:Elements>
      <ssd:Component name="gain" source="Gain.fmu">
        <ssd:Connectors>
          <ssd:Connector name="y" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="u" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="integrator" source="Integrator.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="integrator" startConnector="y" endElement="gain" endConnector="y"/>
      <ssd:Connection startElement="gain" startConnector="u" endElement="integrator" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="2"/>
</ssd:SystemStructureDescription>
"#;
