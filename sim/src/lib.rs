//! Simulated shops (cameras by default; the catalog's `[domain]` makes
//! another kind): the project's data source, test bed and demo.
//!
//! Customers of the thesis's kinds walk store layouts from `configs/` and
//! talk with a clerk through a noisy recognizer. The clerk is a [`Clerk`]:
//! the simulated human demonstrators here, or a robot policy elsewhere, on
//! the same simulated clock. Output: session records with ground truth on
//! every action, and MCAP sensor logs.
//!
//! Architecture invariant: deterministic for a seed (no clocks, no
//! hash-ordered output); `truth` is written here and read only by
//! evaluation ([`Measures`], [`Judge`]).

#![cfg_attr(not(test), warn(clippy::unwrap_used))]

// Private modules, one path per item (the ripgrep crates' shape): the
// types and functions users need are re-exported here. `meaning` and
// `phrases` stay public: they are namespaces of intent names and word
// lists, read as `meaning::clerk::GREET`, `phrases::lexicon`.
mod asr;
mod clerk;
mod context;
mod customer;
mod human;
mod interpret;
mod judge;
mod mcap_out;
pub mod meaning;
mod measures;
mod params;
pub mod phrases;
mod record_out;
mod run;
mod session;
mod walk;
mod world;

pub use asr::{AsrAccuracy, nonsense_chance, recognize};
pub use clerk::{Clerk, Decision, Goal, Heard, IdleClerk, Perception, Say, Scene};
pub use human::HumanClerk;
pub use interpret::{Interpreter, same_meaning};
pub use judge::{Judge, Judged};
pub use mcap_out::{Frame, LogError, SensorLog, SpeechMsg, TruthMsg, write_mcap};
pub use measures::Measures;
pub use params::{AsrParams, SimParams, TrackerParams};
pub use run::{SimError, generate, human_clerk, human_session, human_sessions};
pub use session::{EPOCH, SessionOutput, SessionRun, Visit, run_session};
