//! The FISC FMU's shared library (`binaries/<platform>/FISC.so` in the `.fmu`): the FMI 2.0
//! Co-Simulation exports over [`fmu_controller::FiscFmu`]. Nothing else belongs here.

fmi_export::export_fmi2!(fmu_controller::FiscFmu);
