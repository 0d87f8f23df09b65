//! The PID FMU's shared library (`binaries/<platform>/PID.so` in the `.fmu`): the FMI 2.0
//! and FMI 3.0 exports over [`fmu_pid::PidFmu`]. Nothing else belongs here.

fmi_export::export_fmi2!(fmu_pid::PidFmu);
fmi_export::export_fmi3!(fmu_pid::PidFmu);
