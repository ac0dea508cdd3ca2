//! The native C API (`include/sstruct.h`): an opaque handle over [`crate::instance::Instance`].
