//! Scenario files for umv studies: the plant, the reference, the events, the metrics
//! tables, the controllers to compare and the Monte Carlo sweep, as TOML (unknown fields
//! rejected), and what `umv identify` fits from a log ([`IdentifySpec`]).
//!
//! A scenario is plain data: it carries the library's own settings types
//! (`umv_control::UModelSettings`, `FuzzySettings`, `umv_plant::UsvPaperParams`, …) and
//! adds a spec type only where a file says something a library type cannot (a controller's
//! name, where its parameters start, ranges for a sweep). It knows nothing of how a vehicle
//! or a controller is built: [`Scenario::validate`] checks every field that the types alone
//! do not, spec by spec, and every error names the file, the dotted field path, the line
//! and column where the parser knows them, and the offending value. Building what a
//! scenario describes is `umv_sim`'s.
//!
//! ```
//! let text = std::fs::read_to_string(concat!(
//!     env!("CARGO_MANIFEST_DIR"),
//!     "/../../scenarios/usv_paper.toml"
//! ))
//! .expect("the shipped scenario");
//! let scenario = umv_scenario::Scenario::from_toml(&text, "usv_paper.toml")?;
//! assert_eq!(scenario.tracked(), 2);
//! # Ok::<(), umv_scenario::ScenarioError>(())
//! ```

mod budget;
mod controller;
mod error;
mod event;
mod field;
mod identify;
mod parse;
mod plant;
mod reference;
mod scenario;
mod sweep;
mod table;

pub use budget::EffortBudget;
pub use controller::{
    BaselineSpec, CommandInterface, ControllerSpec, Initialisation, MAX_SAMPLES,
    MAX_SOLVER_ITERATIONS, TuningRecord, UModelSpec,
};
pub use error::{ScenarioError, short};
pub use event::{EventSpec, IndexInterval, Interval};
pub use field::FieldError;
pub use identify::{DEFAULT_HELD_OUT_FRACTION, IdentifySpec, LogColumns};
pub use plant::{
    AttitudeHold, BilinearSpec, HeadingHold, MAX_SUBSTEPS, PlantSpec, RovSpec, Usv3DofSpec,
    UsvPaperSpec, VehicleSpec,
};
pub use reference::{ChannelSchedule, Interpolation, ReferenceSpec, Unit};
pub use scenario::Scenario;
pub use sweep::{
    FaultSpec, NO_FAULT, RovUncertaintySpec, SuccessCriterion, SweepSpec, UncertaintySpec,
    UsvPaperUncertaintySpec,
};
pub use table::{Cells, ClaimSpec, TableSpec};
