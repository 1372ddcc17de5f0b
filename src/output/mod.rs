//! Run outputs: plots.

mod font;
pub mod plot;
