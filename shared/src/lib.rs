//! placeholder
pub mod deictic;
