//! Editor logic in plain Rust (no window types), so that it is tested directly: the
//! document being edited and its undo history, view navigation, selection, the transform
//! tools, the pick inspector and measuring, files and settings.

pub mod files;
pub mod history;
pub mod inspect;
pub mod selection;
pub mod state;
pub mod transform_tool;
pub mod view;

pub use history::{Document, Edit, History, Placement};
pub use state::{EditorState, Key, Modifiers, SelectionMode};
