//! Files and settings: loading a scene on a worker thread with progress ([`load`]), the
//! scene sources of the command line and the default scene ([`source`]), the recent-files
//! list ([`recent`]), the settings kept between runs ([`settings`]), and saving,
//! exporting and autosave ([`save`]).
//!
//! Nothing here blocks the UI thread on the disk except the explicit save and export
//! calls (which the user waits for anyway), and nothing panics on bad input.

pub mod drawing;
pub mod load;
pub mod recent;
pub mod save;
pub mod settings;
pub mod source;

pub use drawing::{
    DRAWING_FORMATS, DrawingError, DrawingRequest, DrawingViews, check_drawing_path, drawing_bytes,
    perspective_drawing_camera, suggested_drawing_path, write_drawing,
};
pub use load::{
    LoadFailure, LoadJob, LoadPoll, LoadProgress, LoadStage, LoadedDocument, MeshPrepare,
    NoPrepare, READ_CHUNK,
};
pub use recent::{MAX_RECENT_FILES, RecentFiles};
pub use save::{
    AUTOSAVE_INTERVAL, AutosaveSession, EXPORT_FORMATS, ExportEncoding, export_path, export_scene,
    recovery_offer, save_glb, saves_everything, suggested_save_path,
};
pub use settings::{
    DEFAULT_VIEW_KINDS, EditorSettings, MAX_INSPECTOR_PRECISION, SettingsError, ViewSettings,
};
pub use source::{DEFAULT_SCENE_GLTF, DEFAULT_SCENE_NAME, LoadedScene, SceneSource, load_scene};

/// Small files and scenes the tests of this module share.
#[cfg(test)]
mod test_support {
    use std::path::{Path, PathBuf};
    use std::time::{Duration, Instant};

    use riss_scene::Scene;

    use super::load::{LoadFailure, LoadJob, LoadPoll, LoadedDocument, MeshPrepare};

    /// Two triangles (a quad) and one more, in two groups.
    pub(crate) const OBJ: &str = "o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n\
                       o tri\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 5 6 7\n";

    /// Writes `text` to `dir/name`.
    pub(crate) fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    /// Polls `job` until it is done (at most 30 s).
    pub(crate) fn finish<P: MeshPrepare>(
        mut job: LoadJob<P>,
    ) -> Result<LoadedDocument<P::Prepared>, LoadFailure> {
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            match job.poll() {
                LoadPoll::Done(result) => return result,
                LoadPoll::Running(_) => {
                    assert!(Instant::now() < deadline, "load did not finish");
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
        }
    }

    /// [`OBJ`] as a scene.
    pub(crate) fn scene() -> Scene {
        let imported =
            riss_scene::import::obj::import_obj_bytes(Path::new("t.obj"), OBJ.as_bytes(), None)
                .unwrap();
        Scene::from_imported(imported).unwrap()
    }
}
