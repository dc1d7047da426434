//! What the controller-file targets share: the bytes read as a controller
//! file of one format, and a controller they give flown by the shipped
//! closed-loop scenario's `[controller]` (its dimensions and names checked
//! against the scenario's signals), all giving a result or an error.

use std::cell::RefCell;
use std::path::Path;
use std::sync::OnceLock;

use dfacs_scenario::{ControllerFile, FileError, Scenario};

thread_local! {
    /// This input's bytes and extension, for [`read`] (a `fn`, which the
    /// scenario's reader must be, captures nothing).
    static INPUT: RefCell<(Vec<u8>, &'static str)> = const { RefCell::new((Vec::new(), "")) };
}

/// The scenario's reader: this input, whatever the path.
fn read(_: &Path) -> Result<ControllerFile, FileError> {
    INPUT.with(|input| {
        let (bytes, extension) = &*input.borrow();
        dfacs_files::parse_controller(bytes, extension)
    })
}

/// The shipped closed-loop scenario flying the file `fuzz.EXTENSION`,
/// parsed once (a target reads one extension).
fn scenario(extension: &str) -> &'static Option<Scenario> {
    static SCENARIO: OnceLock<Option<Scenario>> = OnceLock::new();
    SCENARIO.get_or_init(|| parse_scenario(extension))
}

fn parse_scenario(extension: &str) -> Option<Scenario> {
    let shipped = include_str!("../../scenarios/taiji-closed-loop.toml");
    let start = shipped.find("[controller]")?;
    let end = shipped.find("# What the controller measures")?;
    let table = format!("[controller]\ntype = \"state-space\"\nfile = \"fuzz.{extension}\"\n\n");
    let text = format!("{}{table}{}", &shipped[..start], &shipped[end..]);
    Scenario::parse(&text, "fuzz scenario").ok()
}

/// Reads `bytes` as a controller file of `extension`; where that gives a
/// controller, resolves the scenario flying it.
pub fn check(bytes: &[u8], extension: &'static str) {
    if dfacs_files::parse_controller(bytes, extension).is_err() {
        return;
    }
    INPUT.with(|input| *input.borrow_mut() = (bytes.to_vec(), extension));
    if let Some(scenario) = scenario(extension) {
        let _ = scenario.resolve("fuzz scenario", Path::new(""), &read);
    }
}
