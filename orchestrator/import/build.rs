//! Compiles the C shim of the importer's FMI callbacks (`csrc/fmi2_logger.c`): the FMI 2.0 logger
//! is a variadic C function, which stable Rust cannot define.
fn main() {
    println!("cargo::rerun-if-changed=csrc/fmi2_logger.c");
    cc::Build::new()
        .file("csrc/fmi2_logger.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("orchestrator_fmi2_callbacks");
}
