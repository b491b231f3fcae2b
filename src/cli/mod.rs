//! The command line's larger commands, one module each.

pub(crate) mod sweep;
