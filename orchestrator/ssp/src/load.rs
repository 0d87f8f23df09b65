//! Loading a system from an `.ssd` file or an `.ssp` archive, and finding its FMUs.
//!
//! An `.ssp` is a zip with `SystemStructure.ssd` at its root and the FMUs and parameter files
//! under `resources/`. It is extracted into a private temporary directory that lives as long as
//! the [`LoadedSystem`] (the FMU paths point into it), by the importer's one extraction path
//! ([`fmi_import::archive`]) with its limits: entries whose names would escape that directory,
//! archives that unpack to more than 4 GiB and entries that inflate past their declared size are
//! refused, and the directory is removed again.
//!
//! **Finding FMUs.** A component's `source` (e.g. `resources/CE150.fmu`) is resolved against the
//! SSD's directory, as SSP prescribes; inside an `.ssp` that is where the FMU is. So that the same
//! `.ssd` also runs from a source tree, where the FMUs are built elsewhere (`target/fmu/`), a
//! [`FmuLocator`] adds, in this order of precedence:
//! 1. an override per component name (`plant` -> `/path/to/CE150.fmu`);
//! 2. the source relative to the SSD's directory, if that file exists;
//! 3. the source's file name (`CE150.fmu`) in each directory of the search path, in order.

use std::path::{Path, PathBuf};

use fmi_import::archive::{self, ExtractionDir};

use super::error::{Location, SystemError, SystemErrorKind};
use super::ssd::{SystemDescription, parse_ssd, read_ssd, resolve_uri};
use super::xml;

/// The name of the default SSD inside an `.ssp`.
pub const SSP_DEFAULT_SSD: &str = "SystemStructure.ssd";

/// A system read from disk. Keep it alive while its FMUs are in use: for an `.ssp` it owns the
/// directory they were extracted to.
#[derive(Debug)]
pub struct LoadedSystem {
    pub description: SystemDescription,
    /// The extraction directory of an `.ssp` (removed on drop), `None` for an `.ssd`.
    extracted: Option<ExtractionDir>,
}

impl LoadedSystem {
    /// Where an `.ssp` was extracted, `None` for an `.ssd`.
    pub fn extracted_dir(&self) -> Option<&Path> {
        self.extracted.as_ref().map(|d| d.path())
    }
}

/// Reads an `.ssd` file or an `.ssp` archive (recognised by its zip signature, whatever its
/// extension).
pub fn load_system(path: &Path) -> Result<LoadedSystem, SystemError> {
    if archive::is_zip(path).map_err(|e| io_error(path, e))? {
        let extracted = archive::extract_to_temp(path, "orchestrator-ssp-").map_err(|e| {
            SystemError::new(
                Location::file(path),
                SystemErrorKind::Archive(e.to_string()),
            )
        })?;
        let ssd_path = extracted.path().join(SSP_DEFAULT_SSD);
        if !ssd_path.is_file() {
            return Err(SystemError::new(
                Location::file(path),
                SystemErrorKind::Archive(format!("no {SSP_DEFAULT_SSD} at the archive's root")),
            ));
        }
        let text = xml::read_text(&ssd_path)?;
        // Messages name the file inside the archive; sources resolve in the extracted tree.
        let shown = path.join(SSP_DEFAULT_SSD);
        let description = parse_ssd(&text, &shown, extracted.path())?;
        Ok(LoadedSystem {
            description,
            extracted: Some(extracted),
        })
    } else {
        Ok(LoadedSystem {
            description: read_ssd(path)?,
            extracted: None,
        })
    }
}

fn io_error(path: &Path, source: std::io::Error) -> SystemError {
    SystemError::new(
        Location::file(path),
        SystemErrorKind::Io {
            path: path.to_path_buf(),
            source,
        },
    )
}

/// How to find each component's FMU (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct FmuLocator {
    /// Component name -> FMU path; wins over everything else.
    pub overrides: Vec<(String, PathBuf)>,
    /// Directories where an FMU is looked up by the file name of its `source`.
    pub search_path: Vec<PathBuf>,
}

impl FmuLocator {
    /// The FMU file of `component` of `system`.
    pub fn locate(
        &self,
        system: &SystemDescription,
        component: usize,
    ) -> Result<PathBuf, SystemError> {
        let Some(entry) = system.components.get(component) else {
            return Err(SystemError::new(
                Location::file(&system.file),
                SystemErrorKind::UnknownComponent {
                    name: format!("#{component}"),
                    known: system.components.iter().map(|c| c.name.clone()).collect(),
                },
            ));
        };
        if let Some((_, path)) = self.overrides.iter().find(|(name, _)| *name == entry.name) {
            return Ok(path.clone());
        }
        let mut looked_in = Vec::new();
        if let Some(source) = &entry.source {
            if let Some(path) = resolve_uri(&system.base_dir, source) {
                // Whatever is there (a FIFO, a directory) is taken: opening it says what is wrong
                // with it, which is clearer than "not found".
                if path.exists() {
                    return Ok(path);
                }
                looked_in.push(path);
            }
            if let Some(file_name) = Path::new(source).file_name() {
                for directory in &self.search_path {
                    let candidate = directory.join(file_name);
                    if candidate.is_file() {
                        return Ok(candidate);
                    }
                    looked_in.push(candidate);
                }
            }
        }
        Err(SystemError::new(
            Location::at(&system.file, entry.line, &entry.element),
            SystemErrorKind::FmuNotFound {
                component: entry.name.clone(),
                source: entry.source.clone(),
                looked_in,
            },
        ))
    }

    /// The FMU files of all components, in component order. An override for a component the
    /// system does not have is refused (a misspelt name would otherwise be ignored).
    pub fn locate_all(&self, system: &SystemDescription) -> Result<Vec<PathBuf>, SystemError> {
        if let Some((name, _)) = self
            .overrides
            .iter()
            .find(|(name, _)| system.component_index(name).is_none())
        {
            return Err(SystemError::new(
                Location::file(&system.file),
                SystemErrorKind::UnknownOverride {
                    name: name.clone(),
                    known: system.components.iter().map(|c| c.name.clone()).collect(),
                },
            ));
        }
        (0..system.components.len())
            .map(|index| self.locate(system, index))
            .collect()
    }
}
