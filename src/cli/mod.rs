//! The command line: one module per subcommand, wired in `main.rs`.
pub mod inspect;
