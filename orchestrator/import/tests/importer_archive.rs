//! The importer's archive handling and its error paths: each broken FMU must give one clear
//! message naming the file and the problem (built here with the zip crate, no FMU tool needed).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::Write;
use std::path::{Path, PathBuf};

use fmi_import::{Fmu, ImportError, PLATFORM};
use zip::write::SimpleFileOptions;

/// A minimal, valid FMI 2.0 Co-Simulation model description with identifier `M`.
const CO_SIMULATION_XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{1234}">
  <CoSimulation modelIdentifier="M"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="0" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs><InitialUnknowns><Unknown index="1"/></InitialUnknowns></ModelStructure>
</fmiModelDescription>
"#;

/// The same model, Model Exchange only.
const MODEL_EXCHANGE_XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{1234}">
  <ModelExchange modelIdentifier="M"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="0" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs><InitialUnknowns><Unknown index="1"/></InitialUnknowns></ModelStructure>
</fmiModelDescription>
"#;

enum Entry<'a> {
    File(&'a str, &'a [u8]),
    Symlink(&'a str, &'a str),
}

/// Writes a zip with `entries` to a fresh temporary directory; returns (dir guard, path).
fn write_zip(entries: &[Entry<'_>]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("test.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let options = SimpleFileOptions::default();
    for entry in entries {
        match entry {
            Entry::File(name, data) => {
                zip.start_file(*name, options).unwrap();
                zip.write_all(data).unwrap();
            }
            Entry::Symlink(name, target) => zip.add_symlink(*name, *target, options).unwrap(),
        }
    }
    zip.finish().unwrap();
    (dir, path)
}

fn open_error(path: &Path) -> (ImportError, String) {
    let error = Fmu::open(path).expect_err("the FMU must be refused");
    let message = error.to_string();
    (error, message)
}

fn binary_entry() -> String {
    let (platform, extension) = PLATFORM.unwrap();
    format!("binaries/{platform}/M.{extension}")
}

#[test]
fn parent_directory_entries_are_refused_and_nothing_escapes() {
    let marker = format!("escaped-{}.txt", std::process::id());
    let name = format!("../../{marker}");
    let (dir, path) = write_zip(&[
        Entry::File("modelDescription.xml", CO_SIMULATION_XML.as_bytes()),
        Entry::File(&name, b"evil"),
    ]);
    let (error, message) = open_error(&path);
    assert!(
        matches!(error, ImportError::UnsafeEntry { .. }),
        "{error:?}"
    );
    assert!(message.contains(&format!("\"{name}\"")), "{message}");
    assert!(message.contains("'..'"), "{message}");
    assert!(message.contains("test.fmu"), "{message}");
    // Nothing was extracted, so nothing landed two levels above any extraction directory.
    let temp = std::env::temp_dir();
    assert!(!temp.join(&marker).exists());
    assert!(!temp.parent().unwrap_or(&temp).join(&marker).exists());
    assert!(!dir.path().join(&marker).exists());
}

#[test]
fn backslash_parent_directory_entries_are_refused() {
    let (_dir, path) = write_zip(&[
        Entry::File("modelDescription.xml", CO_SIMULATION_XML.as_bytes()),
        Entry::File("resources\\..\\..\\evil.txt", b"evil"),
    ]);
    let (error, message) = open_error(&path);
    assert!(
        matches!(error, ImportError::UnsafeEntry { .. }),
        "{error:?}"
    );
    assert!(message.contains("'..'"), "{message}");
}

#[test]
fn absolute_entries_are_refused() {
    let absolute = format!("/tmp/absolute-{}.txt", std::process::id());
    let (_dir, path) = write_zip(&[
        Entry::File("modelDescription.xml", CO_SIMULATION_XML.as_bytes()),
        Entry::File(&absolute, b"evil"),
    ]);
    let (error, message) = open_error(&path);
    assert!(
        matches!(error, ImportError::UnsafeEntry { .. }),
        "{error:?}"
    );
    assert!(message.contains("is an absolute path"), "{message}");
    assert!(!Path::new(&absolute).exists());
}

#[test]
fn symbolic_links_are_refused() {
    let (_dir, path) = write_zip(&[
        Entry::File("modelDescription.xml", CO_SIMULATION_XML.as_bytes()),
        Entry::Symlink("resources/link", "/etc"),
    ]);
    let (error, message) = open_error(&path);
    assert!(
        matches!(error, ImportError::UnsafeEntry { .. }),
        "{error:?}"
    );
    assert!(
        message.contains("\"resources/link\" is a symbolic link"),
        "{message}"
    );
}

#[test]
fn a_file_that_is_not_a_zip_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("garbage.fmu");
    std::fs::write(
        &path,
        b"this is not a zip archive at all, just text\n".repeat(20),
    )
    .unwrap();
    let (error, message) = open_error(&path);
    assert!(matches!(error, ImportError::NotAZip { .. }), "{error:?}");
    assert!(
        message.starts_with(&format!("{}: not a readable FMU", path.display())),
        "{message}"
    );
}

#[test]
fn a_truncated_zip_is_a_clear_error() {
    let big = vec![b'x'; 64 * 1024];
    let (_dir, path) = write_zip(&[
        Entry::File("modelDescription.xml", CO_SIMULATION_XML.as_bytes()),
        Entry::File("resources/big.bin", &big),
    ]);
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let (error, message) = open_error(&path);
    assert!(matches!(error, ImportError::NotAZip { .. }), "{error:?}");
    assert!(message.contains("not a readable FMU"), "{message}");
}

#[test]
fn a_corrupt_entry_is_reported_with_its_name() {
    // Flip bytes inside the stored (uncompressed) data of one entry: its CRC no longer matches.
    let payload = b"0123456789abcdef".repeat(64);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("crc.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let stored = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("modelDescription.xml", stored).unwrap();
    zip.write_all(CO_SIMULATION_XML.as_bytes()).unwrap();
    zip.start_file("resources/data.bin", stored).unwrap();
    zip.write_all(&payload).unwrap();
    zip.finish().unwrap();
    let mut bytes = std::fs::read(&path).unwrap();
    let at = bytes
        .windows(16)
        .position(|w| w == b"0123456789abcdef")
        .unwrap()
        + 100;
    bytes[at] ^= 0xff;
    std::fs::write(&path, &bytes).unwrap();
    let (_error, message) = open_error(&path);
    assert!(message.contains("resources/data.bin"), "{message}");
}

#[test]
fn a_missing_model_description_is_a_clear_error() {
    let (_dir, path) = write_zip(&[Entry::File("resources/readme.txt", b"hello")]);
    let (error, message) = open_error(&path);
    assert!(
        matches!(error, ImportError::MissingModelDescription { .. }),
        "{error:?}"
    );
    assert_eq!(
        message,
        format!(
            "{}: no modelDescription.xml at the root of the FMU",
            path.display()
        )
    );
}

#[test]
fn a_model_description_that_is_not_xml_is_a_clear_error() {
    let (_dir, path) = write_zip(&[Entry::File("modelDescription.xml", b"{\"json\": true}")]);
    let (error, message) = open_error(&path);
    assert!(
        matches!(error, ImportError::ModelDescription { .. }),
        "{error:?}"
    );
    assert!(
        message.starts_with(&format!("{}: modelDescription.xml", path.display())),
        "{message}"
    );
    assert!(message.contains("XML"), "{message}");
}

#[test]
fn a_model_description_that_is_not_utf8_is_a_clear_error() {
    let (_dir, path) = write_zip(&[Entry::File("modelDescription.xml", b"<a>\xff\xfe</a>")]);
    let (_error, message) = open_error(&path);
    assert!(
        message.contains("modelDescription.xml is not UTF-8"),
        "{message}"
    );
}

/// A Model-Exchange-only FMU is opened (issue 15 item 4): its binary is looked for under the
/// Model Exchange model identifier. Here there is none, so that is the error.
#[test]
fn a_model_exchange_only_fmu_looks_for_its_binary_by_its_model_exchange_identifier() {
    let (_dir, path) = write_zip(&[Entry::File(
        "modelDescription.xml",
        MODEL_EXCHANGE_XML.as_bytes(),
    )]);
    let (error, message) = open_error(&path);
    assert!(
        matches!(error, ImportError::MissingBinary { .. }),
        "{message}"
    );
    if let Some((platform, extension)) = fmi_import::PLATFORM {
        assert!(
            message.contains(&format!("binaries/{platform}/M.{extension}")),
            "{message}"
        );
    }
}

#[test]
fn an_fmu_without_an_interface_is_refused_by_name() {
    let xml = MODEL_EXCHANGE_XML.replace(r#"<ModelExchange modelIdentifier="M"/>"#, "");
    let (_dir, path) = write_zip(&[Entry::File("modelDescription.xml", xml.as_bytes())]);
    let options = fmi_import::FmuOptions {
        check_model_description: false,
    };
    let error = Fmu::open_with(&path, options).err().unwrap();
    assert!(matches!(error, ImportError::NoInterface { .. }));
    assert_eq!(
        error.to_string(),
        format!(
            "{}: the model description has neither <CoSimulation> nor <ModelExchange>: there \
             is nothing to run",
            path.display()
        )
    );
}

#[test]
fn a_missing_binary_names_the_path_and_the_platforms_present() {
    let (_dir, path) = write_zip(&[
        Entry::File("modelDescription.xml", CO_SIMULATION_XML.as_bytes()),
        Entry::File("binaries/win32/M.dll", b"MZ"),
        Entry::File("binaries/zz99/M.bin", b"??"),
    ]);
    let (error, message) = open_error(&path);
    assert!(
        matches!(error, ImportError::MissingBinary { .. }),
        "{error:?}"
    );
    assert!(
        message.contains(&format!("{} not found", binary_entry())),
        "{message}"
    );
    assert!(
        message.contains("the FMU has binaries for: win32, zz99"),
        "{message}"
    );
}

#[test]
fn a_binary_under_another_name_is_listed() {
    let (platform, extension) = PLATFORM.unwrap();
    let other = format!("binaries/{platform}/Other.{extension}");
    let (_dir, path) = write_zip(&[
        Entry::File("modelDescription.xml", CO_SIMULATION_XML.as_bytes()),
        Entry::File(&other, b"not really"),
    ]);
    let (_error, message) = open_error(&path);
    assert!(
        message.contains(&format!("that directory has: Other.{extension}")),
        "{message}"
    );
    assert!(
        message.contains(&format!("the FMU has binaries for: {platform}")),
        "{message}"
    );
}

#[test]
fn a_source_only_fmu_says_so() {
    let (_dir, path) = write_zip(&[
        Entry::File("modelDescription.xml", CO_SIMULATION_XML.as_bytes()),
        Entry::File("sources/M.c", b"int x;"),
    ]);
    let (_error, message) = open_error(&path);
    assert!(message.contains("no binaries at all"), "{message}");
}

#[test]
fn a_binary_that_is_not_a_library_is_a_load_error() {
    let entry = binary_entry();
    let (_dir, path) = write_zip(&[
        Entry::File("modelDescription.xml", CO_SIMULATION_XML.as_bytes()),
        Entry::File(&entry, b"definitely not ELF"),
    ]);
    let (error, message) = open_error(&path);
    assert!(
        matches!(error, ImportError::LoadLibrary { .. }),
        "{error:?}"
    );
    assert!(message.starts_with("cannot load "), "{message}");
    assert!(message.contains(&entry), "{message}");
}

#[cfg(target_os = "linux")]
#[test]
fn a_library_without_fmi_functions_names_the_missing_function() {
    // A real shared library that exports no fmi2* symbol: the C math library.
    let libm = [
        "/lib/x86_64-linux-gnu/libm.so.6",
        "/usr/lib/x86_64-linux-gnu/libm.so.6",
        "/lib64/libm.so.6",
    ]
    .into_iter()
    .find(|p| Path::new(p).is_file());
    let Some(libm) = libm else {
        eprintln!("skipped: no libm.so.6 found");
        return;
    };
    let bytes = std::fs::read(libm).unwrap();
    let entry = binary_entry();
    let (_dir, path) = write_zip(&[
        Entry::File("modelDescription.xml", CO_SIMULATION_XML.as_bytes()),
        Entry::File(&entry, &bytes),
    ]);
    let (error, message) = open_error(&path);
    assert!(matches!(
        error,
        ImportError::MissingFunction {
            function: "fmi2GetTypesPlatform",
            ..
        }
    ));
    assert!(
        message.contains("does not export the FMI 2.0 function fmi2GetTypesPlatform"),
        "{message}"
    );
    assert!(message.contains(&entry), "{message}");
}

#[test]
fn open_dir_reads_an_extracted_fmu_in_place() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("modelDescription.xml"), MODEL_EXCHANGE_XML).unwrap();
    let error = Fmu::open_dir(dir.path()).expect_err("model exchange");
    assert!(error.to_string().contains("binaries/"), "{error}");
    // Nothing was removed: the directory is the caller's.
    assert!(dir.path().join("modelDescription.xml").is_file());

    let missing = dir.path().join("no-such-fmu");
    let error = Fmu::open_dir(&missing).expect_err("missing");
    assert!(error.to_string().contains("no-such-fmu"), "{error}");
}

#[test]
fn a_missing_fmu_file_is_an_io_error_naming_it() {
    let (error, message) = open_error(Path::new("/nonexistent/Plant.fmu"));
    assert!(matches!(error, ImportError::Io { .. }), "{error:?}");
    assert!(
        message.starts_with("/nonexistent/Plant.fmu: opening: "),
        "{message}"
    );
}
