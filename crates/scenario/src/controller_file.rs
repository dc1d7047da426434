//! What a controller file gives a scenario, and the reader it is read
//! by: the scenario names the file, the caller reads it (`dfacs-files`
//! reads `.npz`, `.json` and `.mat`), so that the scenario's tree holds no
//! file format.

use std::path::Path;

use dfacs_analysis::control::state_space::StateSpace;

/// A controller read, its names possibly missing, and what it says of its
/// flight where it says it.
pub struct ControllerFile {
    /// The controller as the file gives it.
    pub controller: StateSpace,
    /// Whether the file named its inputs and outputs.
    pub has_names: bool,
    /// Each output's authority (inf: unlimited).
    pub saturation: Option<Vec<f64>>,
    /// Samples between a command's computation and its application.
    pub computation_delay: Option<usize>,
}

/// Why a controller file is refused: the variable (or none) and the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct FileError {
    /// The variable refused (`Ac`, `input_names`); empty for the file as a whole.
    pub variable: String,
    /// What is wrong with it.
    pub message: String,
}

impl std::fmt::Display for FileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.variable.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.variable, self.message)
        }
    }
}

/// Reads the controller file at a path (`dfacs_files::read_controller`, or
/// a campaign's copy read once).
pub type ReadController<'a> = &'a dyn Fn(&Path) -> Result<ControllerFile, FileError>;
