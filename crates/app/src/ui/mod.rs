//! The editor window (eframe with the wgpu renderer). Only this module names egui,
//! eframe and wgpu's surface side; everything it shows and changes is
//! [`riss_editor::EditorState`], which is tested without a window.

pub mod app;
pub mod drawing_dialog;
pub mod gpu;
pub mod panels;
pub mod viewports;

pub use app::{RissApp, Startup, run};
