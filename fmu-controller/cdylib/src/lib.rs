//! The FISC FMU's shared library (`binaries/<platform>/FISC.so` in the `.fmu`): the FMI 2.0
//! and FMI 3.0 exports over [`fmu_controller::FiscFmu`]. Nothing else belongs here.

fmi_export::export_fmi2!(fmu_controller::FiscFmu);
fmi_export::export_fmi3!(fmu_controller::FiscFmu);
