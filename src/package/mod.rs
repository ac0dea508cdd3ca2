//! Packaging: writes the `.fmu` archive (model description, binary, documentation, resources).
