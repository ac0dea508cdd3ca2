//! The FMI 2.0 Co-Simulation glue: C types, exported `fmi2*` functions, the instance state
//! machine, FMU-state serialisation.
