//! The shop agent: the robot's decision loop ([`brain`]) and its closed
//! loop with the simulated shop ([`closed_loop`]).

pub mod brain;
pub mod closed_loop;
