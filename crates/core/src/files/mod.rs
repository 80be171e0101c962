//! Files the program reads and writes, safely.
//!
//! - [`read`]: only regular files, never more than a stated size, so a FIFO,
//!   a device or a huge file gives a clear error instead of a hang or an
//!   exhausted memory.
//! - [`bounded`]: what a file may hold (items of an array, nesting depth,
//!   string length, values and tokens in all), checked before it is parsed.
//! - [`write`]: whole files or nothing (a temporary file, then a rename),
//!   never overwriting without `force`, never following a symlink.

pub mod bounded;
pub mod read;
pub mod write;
