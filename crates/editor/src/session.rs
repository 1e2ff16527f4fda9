//! The document's life, without a window: opening (a background load, polled each
//! frame), saving in place or under a new name (with the changed-on-disk question),
//! exporting, autosave, recovering an autosave after a crash, and the close guard.
//!
//! The window asks the user (file dialogs, the question boxes) and calls in here with the
//! answers; every message for the user goes to [`EditorState::message`].

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use riss_scene::MeshId;
use riss_scene::persist::autosave::RecoveryOffer;
use riss_scene::persist::{FileStamp, ObjSpace, PersistError};

use crate::Error;
use crate::files::{
    AUTOSAVE_INTERVAL, AutosaveSession, ExportEncoding, LoadJob, LoadPoll, LoadProgress,
    MeshPrepare, NoPrepare, RecentFiles, export_scene, recovery_offer, save_glb, saves_everything,
    suggested_save_path,
};
use crate::state::{EditorState, MessageLevel};

/// What the editor opens at start.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Startup {
    /// The embedded default scene (already in the editor state).
    DefaultScene,
    /// A scene file (loaded in the background).
    File(PathBuf),
}

/// What [`Session::poll`] found.
#[derive(Debug)]
pub enum Polled<T> {
    /// Nothing is loading.
    Idle,
    /// A load is running; poll again soon (the status bar shows the progress).
    Loading(LoadProgress),
    /// A load finished and replaced the editor's scene; here is what the
    /// [`MeshPrepare`] hook gave for each of its meshes.
    Replaced(Vec<(MeshId, T)>),
    /// A load failed; the editor says why and keeps its scene.
    Failed,
}

/// How a save went.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SaveOutcome {
    /// Written; the document now is that file and is not modified.
    Saved,
    /// The document has no file that keeps everything (the default scene, an OBJ): ask
    /// for a name, starting with this one, and call [`Session::save_as`].
    NeedsName(PathBuf),
    /// The file was changed by another program since it was opened: nothing was
    /// written; ask, then [`Session::confirm_overwrite`] or save under another name.
    ChangedOnDisk(PathBuf),
    /// Writing failed; the editor says why and the file is unchanged.
    Failed,
}

/// A file loading in the background.
struct Loading<P: MeshPrepare> {
    job: LoadJob<P>,
    progress: Option<LoadProgress>,
    /// An autosave being recovered: it replaces the scene but not the document's file.
    recovering: bool,
}

/// Where the close guard stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Closing {
    /// No close asked for.
    No,
    /// Closing was asked with unsaved changes: the question is showing.
    Asking,
    /// The user answered (saved or discarded): closing goes ahead.
    Confirmed,
}

/// The open document: its file, its load, its autosave and the questions pending.
pub struct Session<P: MeshPrepare = NoPrepare> {
    file: Option<PathBuf>,
    stamp: Option<FileStamp>,
    load: Option<Loading<P>>,
    autosave: Option<AutosaveSession>,
    autosave_interval: Duration,
    autosaved_revision: u64,
    untitled_folder: PathBuf,
    recovery: Option<RecoveryOffer>,
    overwrite_prompt: Option<PathBuf>,
    closing: Closing,
    prepare: Arc<P>,
}

impl<P: MeshPrepare> std::fmt::Debug for Session<P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("file", &self.file)
            .field("loading", &self.load.as_ref().map(|l| l.job.path()))
            .field("recovery", &self.recovery)
            .field("overwrite_prompt", &self.overwrite_prompt)
            .field("closing", &self.closing)
            .finish_non_exhaustive()
    }
}

impl<P: MeshPrepare> Session<P> {
    /// A session on the untitled default scene. `untitled_folder` holds the untitled
    /// scene's recovery file; `prepare` runs on every mesh of a loaded file, on the loader
    /// thread. Call [`Session::start`] next.
    pub fn new(untitled_folder: PathBuf, prepare: Arc<P>) -> Self {
        Self {
            file: None,
            stamp: None,
            load: None,
            autosave: None,
            autosave_interval: AUTOSAVE_INTERVAL,
            autosaved_revision: 0,
            untitled_folder,
            recovery: None,
            overwrite_prompt: None,
            closing: Closing::No,
            prepare,
        }
    }

    /// Autosave at most once per `interval` (tests use zero).
    pub fn with_autosave_interval(mut self, interval: Duration) -> Self {
        self.autosave_interval = interval;
        self
    }

    /// Begins the session: the default scene starts autosaving (and offers an untitled
    /// autosave back), a file starts loading.
    pub fn start(&mut self, state: &mut EditorState, startup: Startup) {
        match startup {
            Startup::DefaultScene => self.start_autosave(state),
            Startup::File(path) => self.open(path),
        }
    }

    /// The document's file, if it came from one.
    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }

    /// Whether a file is loading in the background.
    pub fn is_loading(&self) -> bool {
        self.load.is_some()
    }

    /// The file loading and its progress (`None` before the first poll).
    pub fn loading(&self) -> Option<(&Path, Option<LoadProgress>)> {
        self.load.as_ref().map(|l| (l.job.path(), l.progress))
    }

    /// Starts loading a scene file in the background (cancelling a load in progress);
    /// [`Session::poll`] reports when it is done.
    pub fn open(&mut self, path: PathBuf) {
        self.start_load(path, false);
    }

    fn start_load(&mut self, path: PathBuf, recovering: bool) {
        if let Some(loading) = self.load.take() {
            loading.job.cancel();
        }
        self.load = Some(Loading {
            job: LoadJob::start_preparing(path, Arc::clone(&self.prepare)),
            progress: None,
            recovering,
        });
    }

    /// Takes a finished load into the editor (never blocks). An opened file becomes the
    /// document, joins `recent` and starts its autosave; a recovered autosave replaces
    /// the scene and leaves it modified; a failure is a message (and prunes `recent`).
    pub fn poll(
        &mut self,
        state: &mut EditorState,
        recent: &mut RecentFiles,
    ) -> Polled<P::Prepared> {
        let Some(loading) = &mut self.load else {
            return Polled::Idle;
        };
        let recovering = loading.recovering;
        let result = match loading.job.poll() {
            LoadPoll::Running(progress) => {
                loading.progress = Some(progress);
                return Polled::Loading(progress);
            }
            LoadPoll::Done(result) => result,
        };
        self.load = None;
        let doc = match result {
            Ok(doc) => doc,
            Err(failure) => {
                if recovering {
                    state.message(MessageLevel::Error, format!("Cannot recover: {failure}"));
                } else {
                    recent.prune_missing();
                    state.message(MessageLevel::Error, failure.to_string());
                }
                return Polled::Failed;
            }
        };
        let triangles = doc.scene.stats().instanced_triangles;
        let took = doc.read_time + doc.parse_time + doc.build_time;
        state.replace_scene(doc.scene);
        if recovering {
            // The recovered scene differs from the file: it needs saving.
            state.mark_unsaved();
            state.message(
                MessageLevel::Info,
                format!("Recovered unsaved changes from {}", doc.path.display()),
            );
            return Polled::Replaced(doc.prepared);
        }
        self.file = Some(doc.path.clone());
        self.stamp = doc.stamp;
        recent.add(&doc.path);
        state.message(
            MessageLevel::Info,
            format!(
                "Opened {} ({triangles} triangles) in {:.2} s",
                doc.path.display(),
                took.as_secs_f64()
            ),
        );
        for warning in doc.warnings.iter().take(3) {
            state.message(MessageLevel::Info, warning.to_string());
        }
        self.start_autosave(state);
        Polled::Replaced(doc.prepared)
    }

    fn start_autosave(&mut self, state: &mut EditorState) {
        match AutosaveSession::new(
            self.file.as_deref(),
            &self.untitled_folder,
            self.autosave_interval,
        ) {
            Ok(autosave) => self.autosave = Some(autosave),
            Err(e) => {
                self.autosave = None;
                state.message(MessageLevel::Error, format!("Autosave is off: {e}"));
            }
        }
        self.autosaved_revision = state.content_revision();
        self.recovery = recovery_offer(self.file.as_deref(), &self.untitled_folder);
    }

    /// Hands the scene to autosave when its content changed since the last tick (call
    /// once per frame; it returns at once). Undone back to the saved state, the recovery
    /// file goes.
    pub fn autosave_tick(&mut self, state: &EditorState) {
        if state.content_revision() == self.autosaved_revision {
            return;
        }
        let Some(autosave) = &self.autosave else {
            return;
        };
        self.autosaved_revision = state.content_revision();
        if state.is_dirty() {
            autosave.document_changed(&state.doc.scene);
        } else {
            autosave.saved();
        }
    }

    /// The recovery file of the running autosave.
    pub fn recovery_path(&self) -> Option<&Path> {
        self.autosave.as_ref().map(AutosaveSession::recovery_path)
    }

    /// Writes a pending autosave now and waits for it (the window is closing).
    pub fn flush(&self) {
        if let Some(autosave) = &self.autosave {
            autosave.flush();
        }
    }

    // ----- saving ---------------------------------------------------------------------

    /// Where "save as" proposes to write.
    pub fn suggested_save_path(&self) -> PathBuf {
        suggested_save_path(self.file.as_deref())
    }

    /// Where an export proposes to write (OBJ by default).
    pub fn suggested_export_path(&self) -> PathBuf {
        self.suggested_save_path().with_extension("obj")
    }

    /// Saves to the document's file when it keeps everything (`.glb`, `.gltf`); else
    /// asks for a name ([`SaveOutcome::NeedsName`]).
    pub fn save(&mut self, state: &mut EditorState, recent: &mut RecentFiles) -> SaveOutcome {
        match self.file.clone().filter(|p| saves_everything(p)) {
            Some(path) => self.save_to(state, recent, &path, false),
            None => SaveOutcome::NeedsName(self.suggested_save_path()),
        }
    }

    /// Saves under a name the user chose (replacing a file there: the dialog asked) and
    /// goes on editing that file, with its own autosave.
    pub fn save_as(
        &mut self,
        state: &mut EditorState,
        recent: &mut RecentFiles,
        path: &Path,
    ) -> SaveOutcome {
        self.stamp = None;
        self.save_to(state, recent, path, true)
    }

    /// The file changed on disk that a save is waiting on, while the question shows.
    pub fn overwrite_prompt(&self) -> Option<&Path> {
        self.overwrite_prompt.as_deref()
    }

    /// The user chose to replace the file changed on disk.
    pub fn confirm_overwrite(
        &mut self,
        state: &mut EditorState,
        recent: &mut RecentFiles,
    ) -> SaveOutcome {
        match self.overwrite_prompt.take() {
            Some(path) => self.save_to(state, recent, &path, true),
            None => SaveOutcome::Failed,
        }
    }

    /// The user chose not to replace the file changed on disk (cancel, or save as).
    pub fn dismiss_overwrite(&mut self) {
        self.overwrite_prompt = None;
    }

    fn save_to(
        &mut self,
        state: &mut EditorState,
        recent: &mut RecentFiles,
        path: &Path,
        overwrite: bool,
    ) -> SaveOutcome {
        let expected = if self.file.as_deref() == Some(path) {
            self.stamp
        } else {
            None
        };
        match save_glb(&state.doc.scene, path, expected.as_ref(), overwrite) {
            Ok(stamp) => {
                let renamed = self.file.as_deref() != Some(path);
                self.file = Some(path.to_path_buf());
                self.stamp = stamp;
                state.mark_saved();
                recent.add(path);
                if let Some(autosave) = &self.autosave {
                    autosave.saved();
                }
                if renamed {
                    self.start_autosave(state);
                }
                state.message(MessageLevel::Info, format!("Saved {}", path.display()));
                SaveOutcome::Saved
            }
            Err(Error::Persist(PersistError::ChangedOnDisk { path })) => {
                self.overwrite_prompt = Some(path.clone());
                SaveOutcome::ChangedOnDisk(path)
            }
            Err(e) => {
                state.message(MessageLevel::Error, e.to_string());
                SaveOutcome::Failed
            }
        }
    }

    /// Exports the scene as OBJ, STL or PLY by the extension of `path` (world or local
    /// coordinates; STL and PLY binary); whether it was written. The document stays what
    /// it was (an export is a copy).
    pub fn export(&self, state: &mut EditorState, path: &Path, space: ObjSpace) -> bool {
        match export_scene(&state.doc.scene, path, space, ExportEncoding::Binary) {
            Ok(()) => {
                state.message(MessageLevel::Info, format!("Exported {}", path.display()));
                true
            }
            Err(e) => {
                state.message(MessageLevel::Error, e.to_string());
                false
            }
        }
    }

    // ----- recovery -------------------------------------------------------------------

    /// An autosave newer than the document, left by a session that did not end well.
    pub fn recovery_offer(&self) -> Option<&RecoveryOffer> {
        self.recovery.as_ref()
    }

    /// Loads the offered autosave in the background, as an open does; when it is in,
    /// the scene is the autosave's and modified, and the document's file stays.
    pub fn recover(&mut self) {
        if let Some(offer) = self.recovery.take() {
            self.start_load(offer.recovery, true);
        }
    }

    /// Removes the offered autosave (the user discarded it).
    pub fn discard_recovery(&mut self, state: &mut EditorState) {
        let Some(offer) = self.recovery.take() else {
            return;
        };
        if let Err(e) = std::fs::remove_file(&offer.recovery) {
            state.message(
                MessageLevel::Error,
                format!("Cannot remove {}: {e}", offer.recovery.display()),
            );
        }
    }

    // ----- closing --------------------------------------------------------------------

    /// The window is asked to close: whether it may. With unsaved changes not yet
    /// answered for, it may not, and the question shows ([`Session::is_asking_to_close`]).
    pub fn close_requested(&mut self, state: &EditorState) -> bool {
        if !state.is_dirty() || self.closing == Closing::Confirmed {
            return true;
        }
        self.closing = Closing::Asking;
        false
    }

    /// Whether the "save changes before closing?" question shows.
    pub fn is_asking_to_close(&self) -> bool {
        self.closing == Closing::Asking
    }

    /// The user saved from the close question (through [`Session::save`] or
    /// [`Session::save_as`]): whether the window may close now (the save went through).
    pub fn close_after_save(&mut self, state: &EditorState) -> bool {
        if state.is_dirty() {
            self.closing = Closing::No;
            false
        } else {
            self.closing = Closing::Confirmed;
            true
        }
    }

    /// The user discarded the changes: the window closes and no autosave is left to
    /// offer them back.
    pub fn close_discarding(&mut self) {
        self.closing = Closing::Confirmed;
        if let Some(autosave) = &self.autosave {
            autosave.saved();
        }
    }

    /// The user cancelled closing.
    pub fn cancel_close(&mut self) {
        self.closing = Closing::No;
    }

    // ----- names ----------------------------------------------------------------------

    /// The document's file name, or "default scene".
    pub fn document_name(&self) -> String {
        self.file.as_deref().and_then(Path::file_name).map_or_else(
            || "default scene".to_owned(),
            |n| n.to_string_lossy().into_owned(),
        )
    }

    /// The window title: the name, a star when modified, the program.
    pub fn title(&self, state: &EditorState) -> String {
        let star = if state.is_dirty() { " *" } else { "" };
        format!("{}{star} — riss", self.document_name())
    }
}
