//! The files of the DFACS tools, besides the scenario: what a run folder
//! holds (the time history as CSV and `.npz`, `run.json` and the other JSON
//! records, the closed loop's controller, residual, compliance, noise
//! budget and loop shapes), the linear models of `dfacs linearize` (JSON,
//! `.npz`, `.mat` and the MATLAB helper), the controller files a scenario
//! flies (`.npz`, `.json`, `.mat`), the validation's records, and the
//! `dfacs rhs` JSON request and answer.
//!
//! Every file is written whole or not at all (through a partial file
//! renamed when complete, [`write_atomic`]); a run folder is locked by its
//! run and never mixes two runs' files ([`RunFolder`]). It computes nothing
//! itself, but for the `dfacs rhs` evaluation it answers: the numbers come
//! from `dfacs-core` and `dfacs-analysis`, the scenario from
//! `dfacs-scenario`. It draws no figure (`dfacs-plots` does).

#![warn(missing_docs)]

mod atomic;
mod closed_loop;
mod controller_file;
mod controller_mat;
mod controller_value;
mod frequency_domain;
mod linear;
mod mat_text;
mod npz;
mod record;
mod rhs_json;
mod run_folder;
mod table;
mod validation;

pub use atomic::{check_writable, partial_path, write_atomic, write_json};
pub use closed_loop::{
    ComplianceFile, ControllerSummary, LoopRecord, MeasurementRecord, compliance_document,
    write_compliance, write_controller as write_controller_json, write_log as write_residual,
    write_spectra,
};
pub use controller_file::{
    parse as parse_controller, parse_at as parse_controller_at, read as read_controller,
    read_bytes as read_controller_bytes, write_npz as write_controller_npz,
};
pub use controller_value::MAX_CONTROLLER_BYTES;
pub use frequency_domain::{
    BudgetFile, budget_document, write_budget_json, write_budget_npz, write_loops,
};
pub use linear::{
    DFACS_SS_M, NpzContents, Sensing, npz_contents, write_dfacs_ss,
    write_json as write_linear_json, write_mat as write_linear_mat, write_npz as write_linear_npz,
};
pub use record::{FileNote, ModelHash, Status, Work, model_hash, run_warnings};
pub use rhs_json::{
    Evaluation, MAX_REQUEST_BYTES, QUATERNION_NORMS, QUATERNION_WARNING, RequestError,
    evaluate as evaluate_rhs, fixed as rhs_fixed, quaternions as rhs_quaternions, time as rhs_time,
};
pub use run_folder::{FolderError, INCOMPLETE, RunFolder};
pub use table::{Table, columns};
pub use validation::{
    convergence_table, table as validation_table, write_json as write_validation_json,
};
