//! The CE150 FMU's shared library (`binaries/<platform>/CE150.so` in the `.fmu`): the FMI 2.0
//! Co-Simulation exports over [`fmu_plant::Ce150Fmu`]. Nothing else belongs here.

fmi_export::export_fmi2!(fmu_plant::Ce150Fmu);
