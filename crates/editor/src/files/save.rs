//! Saving, exporting and autosave.

use std::path::{Path, PathBuf};
use std::time::Duration;

use riss_scene::Scene;
use riss_scene::persist::autosave::{
    AutosaveStatus, Autosaver, RecoveryOffer, check_recovery, recovery_path,
};
use riss_scene::persist::{FileStamp, ObjSpace, PersistError};

use crate::Error;

/// Saves the document as glTF (`.glb`, or `.gltf` with the buffer embedded), the formats
/// that keep everything (hierarchy, names, exact transforms); OBJ, STL and PLY go
/// through [`export_scene`].
///
/// `expected_stamp` is the file as it was opened or last saved: if the file on disk
/// differs, nothing is written and the error is [`PersistError::ChangedOnDisk`], unless
/// `overwrite_changed` (the user confirmed replacing it). Returns the new stamp, to pass
/// to the next save.
pub fn save_glb(
    scene: &Scene,
    path: &Path,
    expected_stamp: Option<&FileStamp>,
    overwrite_changed: bool,
) -> Result<Option<FileStamp>, Error> {
    if !saves_everything(path) {
        return Err(PersistError::UnsupportedFormat {
            path: path.to_path_buf(),
        }
        .into());
    }
    let expected = if overwrite_changed {
        None
    } else {
        expected_stamp
    };
    Ok(riss_scene::persist::save_scene(scene, path, expected)?)
}

/// The encoding of an STL or PLY export.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ExportEncoding {
    /// Binary STL, little-endian binary PLY: what tools expect and the smallest.
    #[default]
    Binary,
    /// ASCII STL or PLY text.
    Ascii,
}

/// Exports the scene in the format its extension names (`.obj` with an MTL beside it,
/// `.stl`, `.ply`), crash-safely, in world or local coordinates; `encoding` applies to STL
/// and PLY. An export replaces the target without the changed-on-disk check (the file
/// dialog asked already). Any other extension is [`PersistError::UnsupportedFormat`]: the
/// formats that keep the hierarchy (`.glb`, `.gltf`) are saved, not exported.
pub fn export_scene(
    scene: &Scene,
    path: &Path,
    space: ObjSpace,
    encoding: ExportEncoding,
) -> Result<(), Error> {
    use riss_scene::persist::ply::{PlyEncoding, export_ply};
    use riss_scene::persist::stl::{StlEncoding, export_stl};
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let ascii = encoding == ExportEncoding::Ascii;
    match extension.as_deref() {
        Some("obj") => riss_scene::persist::obj::export_obj(scene, path, space)?,
        Some("stl") => {
            let encoding = if ascii {
                StlEncoding::Ascii
            } else {
                StlEncoding::Binary
            };
            export_stl(scene, path, space, encoding)?;
        }
        Some("ply") => {
            let encoding = if ascii {
                PlyEncoding::Ascii
            } else {
                PlyEncoding::BinaryLittleEndian
            };
            export_ply(scene, path, space, encoding)?;
        }
        _ => {
            return Err(PersistError::UnsupportedFormat {
                path: path.to_path_buf(),
            }
            .into());
        }
    }
    Ok(())
}

/// The extensions [`export_scene`] writes, for file dialogs: (label, extensions).
pub const EXPORT_FORMATS: &[(&str, &[&str])] = &[
    ("Wavefront OBJ", &["obj"]),
    ("STL (binary)", &["stl"]),
    ("PLY (binary)", &["ply"]),
];

/// The path an export writes: the one given, or with `.obj` when it has no extension
/// (a file dialog that was given no extension).
pub fn export_path(chosen: &Path) -> PathBuf {
    if chosen.extension().is_none() {
        chosen.with_extension("obj")
    } else {
        chosen.to_path_buf()
    }
}

/// Where "save" proposes to write: a `.glb`/`.gltf` document saves in place; any other
/// opened file (an OBJ) suggests its stem with `.glb`, since OBJ would lose the
/// hierarchy; an untitled scene suggests `untitled.glb`.
pub fn suggested_save_path(opened: Option<&Path>) -> PathBuf {
    match opened {
        None => PathBuf::from("untitled.glb"),
        Some(path) if path.file_name().is_none() => PathBuf::from("untitled.glb"),
        Some(path) if saves_everything(path) => path.to_path_buf(),
        Some(path) => path.with_extension("glb"),
    }
}

/// Whether a file of this name keeps the whole document (hierarchy, exact transforms,
/// visibility): `.glb` and `.gltf`, case-insensitive. Only such files are saved over.
pub fn saves_everything(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("glb") || e.eq_ignore_ascii_case("gltf"))
}

/// How often autosave writes at most, by default.
pub const AUTOSAVE_INTERVAL: Duration = Duration::from_secs(30);

/// Autosave for the open document: recovery snapshots written in the background next to
/// the document (or in `untitled_folder` for an unsaved scene). After "save as" under a
/// new name, start a new session for the new path.
pub struct AutosaveSession {
    autosaver: Autosaver,
}

impl std::fmt::Debug for AutosaveSession {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AutosaveSession")
            .field("recovery", &self.autosaver.path())
            .finish_non_exhaustive()
    }
}

impl AutosaveSession {
    /// Starts autosaving for `document` (`None`: untitled) at most once per `interval`;
    /// fails, naming the recovery file, when its thread cannot start.
    pub fn new(
        document: Option<&Path>,
        untitled_folder: &Path,
        interval: Duration,
    ) -> Result<Self, Error> {
        let recovery = recovery_path(document, untitled_folder);
        Ok(Self {
            autosaver: Autosaver::new(recovery, interval)?,
        })
    }

    /// The recovery file.
    pub fn recovery_path(&self) -> &Path {
        self.autosaver.path()
    }

    /// Call after every edit; returns at once (cloning a scene shares its meshes).
    pub fn document_changed(&self, scene: &Scene) {
        self.autosaver.scene_changed(scene.clone());
    }

    /// The document was saved: drop pending snapshots and the recovery file.
    pub fn saved(&self) {
        self.autosaver.discard();
    }

    /// Writes a pending snapshot now and waits for it (before quitting with unsaved
    /// changes).
    pub fn flush(&self) {
        self.autosaver.flush();
    }

    /// What autosave has done, for the status bar.
    pub fn status(&self) -> AutosaveStatus {
        self.autosaver.status()
    }
}

/// A recovery file newer than `document` (or left by an untitled scene), to offer on
/// start-up; see [`check_recovery`].
pub fn recovery_offer(document: Option<&Path>, untitled_folder: &Path) -> Option<RecoveryOffer> {
    check_recovery(document, &recovery_path(document, untitled_folder))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::LoadJob;
    use crate::files::test_support::scene;

    #[test]
    fn save_paths_are_suggested_as_glb() {
        assert_eq!(suggested_save_path(None), PathBuf::from("untitled.glb"));
        assert_eq!(
            suggested_save_path(Some(Path::new("/m/part.obj"))),
            PathBuf::from("/m/part.glb")
        );
        assert_eq!(
            suggested_save_path(Some(Path::new("/m/part.glb"))),
            PathBuf::from("/m/part.glb")
        );
        assert_eq!(
            suggested_save_path(Some(Path::new("/m/part.GLTF"))),
            PathBuf::from("/m/part.GLTF")
        );
    }

    #[test]
    fn save_glb_refuses_a_file_changed_on_disk_unless_told() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("doc.glb");
        let scene = scene();
        let stamp = save_glb(&scene, &path, None, false).unwrap();
        assert!(stamp.is_some());
        // Saving again over our own save is fine.
        let stamp = save_glb(&scene, &path, stamp.as_ref(), false).unwrap();

        std::fs::write(&path, b"someone else's content").unwrap();
        let error = save_glb(&scene, &path, stamp.as_ref(), false).unwrap_err();
        assert!(
            matches!(
                error,
                Error::Persist(PersistError::ChangedOnDisk { ref path }) if path.ends_with("doc.glb")
            ),
            "{error}"
        );
        assert_eq!(std::fs::read(&path).unwrap(), b"someone else's content");

        save_glb(&scene, &path, stamp.as_ref(), true).unwrap();
        let document = LoadJob::start(path.clone()).wait().unwrap();
        assert_eq!(document.scene.stats().stored_triangles, 3);

        let error = save_glb(&scene, &dir.path().join("doc.obj"), None, false).unwrap_err();
        assert!(
            matches!(
                error,
                Error::Persist(PersistError::UnsupportedFormat { .. })
            ),
            "{error}"
        );
    }

    #[test]
    fn export_obj_writes_a_file_that_loads() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.obj");
        export_scene(&scene(), &path, ObjSpace::World, ExportEncoding::Binary).unwrap();
        let document = LoadJob::start(path).wait().unwrap();
        assert_eq!(document.scene.stats().stored_triangles, 3);
    }

    #[test]
    fn export_writes_the_format_its_extension_names() {
        let dir = tempfile::tempdir().unwrap();
        for (name, encoding, magic) in [
            ("out.stl", ExportEncoding::Binary, None),
            ("out_text.stl", ExportEncoding::Ascii, Some(&b"solid"[..])),
            (
                "out.PLY",
                ExportEncoding::Binary,
                Some(&b"ply\nformat binary_little_endian"[..]),
            ),
            (
                "out_text.ply",
                ExportEncoding::Ascii,
                Some(&b"ply\nformat ascii"[..]),
            ),
        ] {
            let path = dir.path().join(name);
            export_scene(&scene(), &path, ObjSpace::Local, encoding).unwrap();
            let bytes = std::fs::read(&path).unwrap();
            if let Some(magic) = magic {
                assert!(bytes.starts_with(magic), "{name}");
            } else {
                // Binary STL: 80-byte header, count, 50 bytes per triangle.
                assert_eq!(bytes.len(), 84 + 50 * 3, "{name}");
            }
            let document = LoadJob::start(path).wait().unwrap();
            assert_eq!(document.scene.stats().stored_triangles, 3, "{name}");
        }
        let refused = dir.path().join("out.glb");
        let error = export_scene(&scene(), &refused, ObjSpace::World, ExportEncoding::Binary)
            .unwrap_err()
            .to_string();
        assert!(error.contains("out.glb"), "{error}");
        assert!(!refused.exists());
        assert_eq!(export_path(Path::new("a/b")), Path::new("a/b.obj"));
        assert_eq!(export_path(Path::new("a/b.stl")), Path::new("a/b.stl"));
    }

    #[test]
    fn autosave_writes_recovery_and_saving_discards_it() {
        let dir = tempfile::tempdir().unwrap();
        let document = dir.path().join("doc.glb");
        assert_eq!(recovery_offer(Some(&document), dir.path()), None);
        let session = AutosaveSession::new(Some(&document), dir.path(), Duration::ZERO).unwrap();
        assert_eq!(
            session.recovery_path(),
            recovery_path(Some(&document), dir.path())
        );
        session.document_changed(&scene());
        session.flush();
        assert!(session.recovery_path().exists());
        assert_eq!(session.status().writes, 1);
        let offer = recovery_offer(Some(&document), dir.path()).unwrap();
        assert_eq!(offer.recovery, session.recovery_path());

        session.saved();
        assert!(!session.recovery_path().exists());
        assert_eq!(recovery_offer(Some(&document), dir.path()), None);
    }

    #[test]
    fn untitled_scenes_recover_from_the_untitled_folder() {
        let dir = tempfile::tempdir().unwrap();
        let session = AutosaveSession::new(None, dir.path(), Duration::ZERO).unwrap();
        assert!(session.recovery_path().starts_with(dir.path()));
        session.document_changed(&scene());
        session.flush();
        drop(session);
        assert!(recovery_offer(None, dir.path()).is_some());
    }
}
