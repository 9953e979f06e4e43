//! Simulated camera shops: the project's data source, test bed and demo.
//!
//! Customers of the thesis's kinds walk store layouts from `configs/` and
//! talk with a clerk through a noisy recognizer. The clerk is a [`Clerk`]:
//! the simulated human demonstrators here, or a robot policy elsewhere, on
//! the same simulated clock. Output: session records with ground truth on
//! every action, and MCAP sensor logs.
//!
//! Architecture invariant: deterministic for a seed (no clocks, no
//! hash-ordered output); `truth` is written here and read only by
//! evaluation ([`measures`]).

#![warn(missing_docs)]
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

pub mod asr;
pub mod clerk;
pub mod context;
pub mod customer;
pub mod human;
pub mod interpret;
pub mod judge;
pub mod mcap_out;
pub mod meaning;
pub mod measures;
pub mod params;
pub mod phrases;
pub mod record_out;
pub mod run;
pub mod session;
pub mod walk;
pub mod world;

pub use clerk::{Clerk, Decision, Goal, Heard, IdleClerk, Perception, Say, Scene};
pub use human::HumanClerk;
pub use interpret::Interpreter;
pub use measures::Measures;
pub use params::{AsrParams, SimParams, TrackerParams};
pub use run::{SimError, generate};
pub use session::{SessionOutput, SessionRun, Visit, run_session};
