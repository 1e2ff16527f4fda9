//! riss-editor: the editor as plain Rust, with no window, GPU or renderer types, so that
//! everything a user does is tested directly.
//!
//! - [`state`]: [`EditorState`], the document and every user action on it (click, box
//!   select, keys, transform tools, edits), with the undo [`History`].
//! - [`keys`]: the one table of key bindings that the key dispatch and the Controls
//!   window both read.
//! - [`views`]: the axis and perspective views, their starting cameras, and each pane's
//!   navigation state ([`views::ViewState`]).
//! - [`selection`], [`transform_tool`], [`inspect`]: node selection, G/R/S in a view
//!   plane, the pick inspector and measuring.
//! - [`files`]: loading (a background job with a mesh-preparation hook the app supplies),
//!   recent files, settings, saving and autosave; [`session`]: the document's life (open,
//!   save, save as, export, recovery, the close guard).
//!
//! The window (crate `riss`, module `ui`) turns input into calls here and draws what this
//! holds. Errors are [`Error`]; nothing here panics on bad input.

pub mod error;
pub mod files;
pub mod history;
pub mod inspect;
pub mod keys;
pub mod selection;
pub mod session;
pub mod state;
pub mod transform_tool;
pub mod views;

pub use error::Error;
pub use history::{Document, Edit, History, Placement};
pub use session::{Polled, SaveOutcome, Session, Startup};
pub use state::{EditorState, Key, Modifiers, SelectionMode};
pub use views::{ViewKind, ViewMode};
