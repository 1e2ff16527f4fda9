//! Editor logic in plain Rust (no window types), so that it is tested directly: the
//! document being edited and its undo history.

pub mod history;
pub mod selection;
pub mod view;

pub use history::{Document, Edit, History, Placement};
