//! Validation suite.

/// One check.
pub struct Check {
    /// Passed.
    pub passed: bool,
}

/// Runs the suite.
pub fn run_suite(_full: bool, _out: &mut dyn std::io::Write) -> Vec<Check> {
    Vec::new()
}
