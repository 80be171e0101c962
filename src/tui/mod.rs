//! The console runtime.
