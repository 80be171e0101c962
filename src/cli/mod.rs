//! The command line: one module per subcommand, wired in `main.rs`.

pub mod algo;
pub mod compare;
pub mod export;
pub mod fly;
pub mod grid;
pub mod inspect;
pub mod plan;
pub mod sweep;
