//! The editor's error type.

use std::path::PathBuf;

/// Why loading, saving or exporting a document failed. Every message is complete on its
/// own: it names the file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scene file could not be imported; the message names the file.
    #[error(transparent)]
    Import(#[from] riss_scene::import::ImportError),
    /// The imported data could not be turned into a scene graph.
    #[error("{}: cannot build the scene: {source}", path.display())]
    BuildScene {
        /// The scene file (or the default scene's name).
        path: PathBuf,
        /// What riss-scene refused.
        source: riss_scene::SceneError,
    },
    /// Saving or exporting failed; the target file is unchanged.
    #[error(transparent)]
    Persist(#[from] riss_scene::persist::PersistError),
}
