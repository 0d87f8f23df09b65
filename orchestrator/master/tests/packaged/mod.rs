//! The bundled system with the packaged FMUs (`target/fmu`), shared by the tests that need them.
//! Without the FMUs a test prints "skipped"; with `ORCHESTRATOR_REQUIRE_FMUS` set it fails.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use fmi_import::Fmu;
use ssp_system::{FmuLocator, ResolvedSystem, load_system, resolve};

pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The bundled system and its two FMUs, or `None` (with a note) when they are not built.
pub fn packaged_system() -> Option<(ResolvedSystem, Vec<Fmu>)> {
    let loaded = load_system(&workspace().join("systems/ce150-fisc.ssd")).unwrap();
    let locator = FmuLocator {
        search_path: vec![workspace().join("target/fmu")],
        ..FmuLocator::default()
    };
    let paths = match locator.locate_all(&loaded.description) {
        Ok(paths) => paths,
        Err(e) => {
            if std::env::var_os("ORCHESTRATOR_REQUIRE_FMUS").is_some() {
                panic!("{e}");
            }
            eprintln!("skipped: the packaged FMUs are missing ({e}); run `cargo xtask fmus`");
            return None;
        }
    };
    let fmus: Vec<Fmu> = paths.iter().map(|p| Fmu::open(p).unwrap()).collect();
    let models: Vec<_> = fmus.iter().map(Fmu::model_description).collect();
    let system = resolve(&loaded.description, &models).unwrap();
    Some((system, fmus))
}
