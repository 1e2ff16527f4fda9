//! Files and settings: loading a scene on a worker thread with progress, the recent-files
//! list, the settings kept between runs, saving and exporting, and autosave.
//!
//! Nothing here blocks the UI thread on the disk except the explicit save and export
//! calls (which the user waits for anyway), and nothing panics on bad input.

use std::io::Read;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU8, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::time::{Duration, Instant};

use riss_scene::Scene;
use riss_scene::import::{Format, ImportError, ImportWarning};
use riss_scene::persist::autosave::{
    AutosaveStatus, Autosaver, RecoveryOffer, check_recovery, recovery_path,
};
use riss_scene::persist::{FileStamp, ObjSpace, PersistError};
use serde::{Deserialize, Deserializer, Serialize};

use crate::Error;
use crate::views::ViewKind;

// ---------------------------------------------------------------------------------------
// Background loading

/// Bytes read per step while loading, so progress moves and cancelling is noticed soon.
pub const READ_CHUNK: usize = 1 << 20;

/// What a [`LoadJob`] is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadStage {
    /// Reading the file into memory (with a byte fraction).
    Reading,
    /// Parsing and triangulating (material libraries and external buffers are read here).
    Parsing,
    /// Building the scene graph: meshes, their BVHs, world boxes, the top-level BVH.
    BuildingScene,
}

impl LoadStage {
    /// A short label for the status bar.
    pub fn label(self) -> &'static str {
        match self {
            LoadStage::Reading => "reading",
            LoadStage::Parsing => "parsing",
            LoadStage::BuildingScene => "building BVHs",
        }
    }

    fn to_u8(self) -> u8 {
        match self {
            LoadStage::Reading => 0,
            LoadStage::Parsing => 1,
            LoadStage::BuildingScene => 2,
        }
    }

    fn from_u8(value: u8) -> Self {
        match value {
            0 => LoadStage::Reading,
            1 => LoadStage::Parsing,
            _ => LoadStage::BuildingScene,
        }
    }
}

/// How far a [`LoadJob`] has got.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadProgress {
    /// The current stage.
    pub stage: LoadStage,
    /// Fraction of the stage done, in [0, 1], where it is known: bytes read of the file's
    /// size while reading; `None` for parsing and building, which report no steps.
    pub fraction: Option<f32>,
}

/// A scene file loaded by a [`LoadJob`].
#[derive(Debug)]
pub struct LoadedDocument {
    /// The file.
    pub path: PathBuf,
    /// The scene graph, with world boxes and BVHs built.
    pub scene: Scene,
    /// Each mesh's edges for the views, extracted on the loader thread.
    pub edges: Vec<(riss_scene::MeshId, riss_render::MeshEdges)>,
    /// The file as it was read, for the changed-on-disk check when saving over it;
    /// `None` if it was deleted right after the read.
    pub stamp: Option<FileStamp>,
    /// Problems the importer worked around.
    pub warnings: Vec<ImportWarning>,
    /// Time to read the file into memory (and stamp it).
    pub read_time: Duration,
    /// Time to parse it into an imported scene.
    pub parse_time: Duration,
    /// Time of [`Scene::from_imported`] (BVHs included) and of the edge extraction.
    pub build_time: Duration,
}

/// Why a [`LoadJob`] produced no scene. The message is complete on its own: it names the
/// file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct LoadFailure {
    /// The file that was being loaded.
    pub path: PathBuf,
    /// What went wrong, naming the file.
    pub message: String,
}

impl LoadFailure {
    fn new(path: &Path, message: String) -> Self {
        Self {
            path: path.to_path_buf(),
            message,
        }
    }

    fn import(path: &Path, error: &ImportError) -> Self {
        Self::new(path, error.to_string())
    }

    fn cancelled(path: &Path) -> Self {
        Self::new(path, format!("{}: loading cancelled", path.display()))
    }
}

/// The answer of [`LoadJob::poll`].
// `Done` is large (the scene's handles and timings), but it is moved once per frame at
// most: not worth a box the caller has to open.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub enum LoadPoll {
    /// Still working.
    Running(LoadProgress),
    /// Finished. This is returned once; later polls say the result was already taken.
    Done(Result<LoadedDocument, LoadFailure>),
}

/// Marks "size not known yet" in [`Shared::total`].
const UNKNOWN_TOTAL: u64 = u64::MAX;

/// What the worker and the UI thread share: progress counters and the cancel flag.
#[derive(Debug)]
struct Shared {
    stage: AtomicU8,
    read: AtomicU64,
    total: AtomicU64,
    cancelled: AtomicBool,
}

impl Shared {
    fn new() -> Self {
        Self {
            stage: AtomicU8::new(LoadStage::Reading.to_u8()),
            read: AtomicU64::new(0),
            total: AtomicU64::new(UNKNOWN_TOTAL),
            cancelled: AtomicBool::new(false),
        }
    }

    fn set_stage(&self, stage: LoadStage) {
        self.stage.store(stage.to_u8(), Ordering::Release);
    }

    fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Acquire)
    }

    fn progress(&self) -> LoadProgress {
        let stage = LoadStage::from_u8(self.stage.load(Ordering::Acquire));
        let fraction = match stage {
            LoadStage::Reading => {
                let total = self.total.load(Ordering::Acquire);
                let read = self.read.load(Ordering::Acquire);
                match total {
                    UNKNOWN_TOTAL => None,
                    0 => Some(1.0),
                    // The file may grow while it is read; the fraction stays in [0, 1].
                    _ => Some((read as f64 / total as f64).min(1.0) as f32),
                }
            }
            LoadStage::Parsing | LoadStage::BuildingScene => None,
        };
        LoadProgress { stage, fraction }
    }
}

/// How the worker reads; tests use small chunks and a pause after each.
struct ReadOptions {
    chunk: usize,
    after_chunk: Option<Box<dyn Fn() + Send>>,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            chunk: READ_CHUNK,
            after_chunk: None,
        }
    }
}

enum JobState {
    Waiting(Receiver<Result<LoadedDocument, LoadFailure>>),
    /// A result known without a worker (the thread could not be started).
    Ready(Box<Result<LoadedDocument, LoadFailure>>),
    Taken,
}

/// A scene file being loaded on a worker thread, polled from the UI thread.
///
/// Dropping the job (or [`LoadJob::cancel`]) never waits: the worker is detached, told to
/// stop at its next step, and its result is dropped on its own thread. A panic in the
/// worker becomes a [`LoadFailure`].
pub struct LoadJob {
    path: PathBuf,
    shared: Arc<Shared>,
    state: JobState,
}

impl std::fmt::Debug for LoadJob {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoadJob")
            .field("path", &self.path)
            .field("progress", &self.shared.progress())
            .finish_non_exhaustive()
    }
}

impl LoadJob {
    /// Starts loading `path` (`.obj`, `.gltf`, `.glb`) on a new thread; returns at once.
    ///
    /// The file is read in [`READ_CHUNK`] pieces with a real byte fraction (then stamped
    /// from the page cache), parsed from memory and built into a [`Scene`].
    pub fn start(path: PathBuf) -> LoadJob {
        Self::start_with(path, ReadOptions::default())
    }

    fn start_with(path: PathBuf, options: ReadOptions) -> LoadJob {
        let file = path.clone();
        Self::spawn(path, move |shared| load_document(&file, shared, &options))
    }

    /// Runs `work` on a worker thread, catching its panics.
    fn spawn<F>(path: PathBuf, work: F) -> LoadJob
    where
        F: FnOnce(&Shared) -> Result<LoadedDocument, LoadFailure> + Send + 'static,
    {
        let shared = Arc::new(Shared::new());
        let (sender, receiver) = mpsc::channel();
        let worker_shared = Arc::clone(&shared);
        let worker_path = path.clone();
        let spawned = std::thread::Builder::new()
            .name("riss-load".into())
            .spawn(move || {
                let result = match catch_unwind(AssertUnwindSafe(|| work(&worker_shared))) {
                    Ok(result) => result,
                    Err(payload) => {
                        let what = payload
                            .downcast_ref::<&str>()
                            .map(|s| (*s).to_owned())
                            .or_else(|| payload.downcast_ref::<String>().cloned())
                            .unwrap_or_else(|| "unknown panic".to_owned());
                        Err(LoadFailure::new(
                            &worker_path,
                            format!(
                                "{}: loading failed: internal error ({what}); this is a bug in riss",
                                worker_path.display()
                            ),
                        ))
                    }
                };
                // The job may be gone (dropped or cancelled): then the result is dropped
                // here, off the UI thread.
                let _ = sender.send(result);
            });
        let state = match spawned {
            Ok(_detached) => JobState::Waiting(receiver),
            Err(e) => JobState::Ready(Box::new(Err(LoadFailure::new(
                &path,
                format!("{}: cannot start the loading thread: {e}", path.display()),
            )))),
        };
        LoadJob {
            path,
            shared,
            state,
        }
    }

    /// The file being loaded.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The progress so far, or the result once the worker has finished; never blocks.
    pub fn poll(&mut self) -> LoadPoll {
        match std::mem::replace(&mut self.state, JobState::Taken) {
            JobState::Ready(result) => LoadPoll::Done(*result),
            JobState::Taken => LoadPoll::Done(Err(LoadFailure::new(
                &self.path,
                format!("{}: the load result was already taken", self.path.display()),
            ))),
            JobState::Waiting(receiver) => match receiver.try_recv() {
                Ok(result) => LoadPoll::Done(result),
                Err(TryRecvError::Empty) => {
                    self.state = JobState::Waiting(receiver);
                    LoadPoll::Running(self.shared.progress())
                }
                Err(TryRecvError::Disconnected) => LoadPoll::Done(Err(self.vanished())),
            },
        }
    }

    /// Blocks until the worker finishes (for the command line and tests, not the UI).
    pub fn wait(mut self) -> Result<LoadedDocument, LoadFailure> {
        match std::mem::replace(&mut self.state, JobState::Taken) {
            JobState::Ready(result) => *result,
            JobState::Waiting(receiver) => receiver.recv().unwrap_or_else(|_| Err(self.vanished())),
            JobState::Taken => Err(LoadFailure::new(
                &self.path,
                format!("{}: the load result was already taken", self.path.display()),
            )),
        }
    }

    /// Stops the load without waiting: the worker stops at its next step and its result
    /// is discarded. The same as dropping the job.
    pub fn cancel(self) {
        drop(self);
    }

    fn vanished(&self) -> LoadFailure {
        LoadFailure::new(
            &self.path,
            format!(
                "{}: the loading thread stopped without a result",
                self.path.display()
            ),
        )
    }
}

impl Drop for LoadJob {
    fn drop(&mut self) {
        // No join: the worker notices the flag between chunks and stages.
        self.shared.cancelled.store(true, Ordering::Release);
    }
}

/// The worker's whole job: read, parse, build, checking the cancel flag between steps.
fn load_document(
    path: &Path,
    shared: &Shared,
    options: &ReadOptions,
) -> Result<LoadedDocument, LoadFailure> {
    // Refuse an unsupported file before reading it all.
    let format = Format::of(path).map_err(|e| LoadFailure::import(path, &e))?;
    let io = |source: std::io::Error| {
        LoadFailure::import(
            path,
            &ImportError::Io {
                path: path.to_path_buf(),
                source,
            },
        )
    };

    let start = Instant::now();
    let mut file = std::fs::File::open(path).map_err(io)?;
    let metadata = file.metadata().map_err(io)?;
    let before = (metadata.len(), metadata.modified().ok());
    let size = metadata.len();
    shared.total.store(size, Ordering::Release);
    let mut bytes = Vec::new();
    bytes
        .try_reserve_exact(usize::try_from(size).unwrap_or(usize::MAX))
        .map_err(|_| {
            LoadFailure::new(
                path,
                format!("{}: not enough memory to read {size} bytes", path.display()),
            )
        })?;
    let chunk = options.chunk.max(1) as u64;
    loop {
        if shared.is_cancelled() {
            return Err(LoadFailure::cancelled(path));
        }
        let n = file
            .by_ref()
            .take(chunk)
            .read_to_end(&mut bytes)
            .map_err(io)?;
        if n == 0 {
            break;
        }
        shared.read.store(bytes.len() as u64, Ordering::Release);
        if let Some(pause) = &options.after_chunk {
            pause();
        }
    }
    drop(file);
    // Stamped after the read, from the page cache the read just filled (the disk time is
    // in the fraction above). A change during the load would make the stamp describe
    // content the scene does not have, and a later save overwrite it silently; length
    // and modification time unchanged from before the read rule that out.
    let stamp = FileStamp::of(path).map_err(|e| match e {
        PersistError::Io { source, .. } => io(source),
        other => LoadFailure::new(path, other.to_string()),
    })?;
    let after = std::fs::metadata(path).map(|m| (m.len(), m.modified().ok()));
    if stamp.is_some() && after.as_ref().ok() != Some(&before) {
        return Err(LoadFailure::new(
            path,
            format!(
                "{}: changed while it was being read; open it again",
                path.display()
            ),
        ));
    }
    let read_time = start.elapsed();

    if shared.is_cancelled() {
        return Err(LoadFailure::cancelled(path));
    }
    shared.set_stage(LoadStage::Parsing);
    let start = Instant::now();
    let imported = riss_scene::import::import_bytes(path, format, &bytes)
        .map_err(|e| LoadFailure::import(path, &e))?;
    drop(bytes);
    let parse_time = start.elapsed();
    let warnings = imported.warnings.clone();

    if shared.is_cancelled() {
        return Err(LoadFailure::cancelled(path));
    }
    shared.set_stage(LoadStage::BuildingScene);
    let start = Instant::now();
    let scene = Scene::from_imported(imported).map_err(|source| {
        let error = Error::BuildScene {
            path: path.to_path_buf(),
            source,
        };
        LoadFailure::new(path, error.to_string())
    })?;
    // The views' edges too: extraction is most of a mesh upload, which otherwise runs on
    // the UI thread in the first frame after the load.
    let edges = scene
        .meshes()
        .map(|(id, mesh)| {
            let edges = riss_render::extract_edges(
                mesh.positions(),
                mesh.triangles(),
                riss_render::DEFAULT_CREASE_ANGLE,
            );
            (id, edges)
        })
        .collect();
    let build_time = start.elapsed();

    Ok(LoadedDocument {
        path: path.to_path_buf(),
        scene,
        edges,
        stamp,
        warnings,
        read_time,
        parse_time,
        build_time,
    })
}

// ---------------------------------------------------------------------------------------
// Recent files

/// The most entries [`RecentFiles`] keeps.
pub const MAX_RECENT_FILES: usize = 10;

/// Recently opened files, most recent first, without duplicates, at most
/// [`MAX_RECENT_FILES`]. Serialized as a plain list of paths.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RecentFiles {
    entries: Vec<PathBuf>,
}

/// The form two paths are compared in: canonical where the file exists (so `./a.obj`
/// and a symlink to it are one entry), else absolute, else as given.
fn path_identity(path: &Path) -> PathBuf {
    std::fs::canonicalize(path)
        .or_else(|_| std::path::absolute(path))
        .unwrap_or_else(|_| path.to_path_buf())
}

impl RecentFiles {
    /// Puts `path` first (stored canonicalized when possible), removing an earlier entry
    /// for the same file and the oldest entries beyond the limit.
    pub fn add(&mut self, path: &Path) {
        let key = path_identity(path);
        self.entries
            .retain(|entry| *entry != key && path_identity(entry) != key);
        self.entries.insert(0, key);
        self.entries.truncate(MAX_RECENT_FILES);
    }

    /// Removes the entry for `path` (e.g. after it failed to open); whether one was there.
    pub fn remove(&mut self, path: &Path) -> bool {
        let key = path_identity(path);
        let before = self.entries.len();
        self.entries
            .retain(|entry| entry != path && *entry != key && path_identity(entry) != key);
        self.entries.len() != before
    }

    /// The entries, most recent first.
    pub fn entries(&self) -> &[PathBuf] {
        &self.entries
    }

    /// Drops the entries whose file no longer exists; returns how many went. Entries
    /// that cannot be checked (no permission) stay.
    pub fn prune_missing(&mut self) -> usize {
        let before = self.entries.len();
        self.entries
            .retain(|entry| !matches!(entry.try_exists(), Ok(false)));
        before - self.entries.len()
    }

    /// Removes exact duplicates and the entries beyond the limit, for a list read from a
    /// hand-edited file (no file system access).
    fn normalize(&mut self) {
        let mut seen = Vec::with_capacity(self.entries.len());
        self.entries.retain(|entry| {
            if seen.contains(entry) {
                false
            } else {
                seen.push(entry.clone());
                true
            }
        });
        self.entries.truncate(MAX_RECENT_FILES);
    }
}

// ---------------------------------------------------------------------------------------
// Settings

/// View mode names as [`ViewSettings::mode`] stores them.
pub const VIEW_MODES: [&str; 3] = ["shaded", "wireframe", "xray"];

/// The views of the four panes when nothing was saved: the editor's 2x2 layout (front
/// and side above, top below the front, perspective).
pub const DEFAULT_VIEW_KINDS: [ViewKind; 4] = crate::render_cmd::LAYOUT_2X2;

/// The most decimals the inspector shows (f64 has about 16 significant digits).
pub const MAX_INSPECTOR_PRECISION: usize = 15;

/// What one of the four panes shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ViewSettings {
    /// The view's name as [`ViewKind`]'s `Display` writes it (`top`, `front`, `side`,
    /// `persp`, ...).
    #[serde(default)]
    pub kind_name: String,
    /// One of [`VIEW_MODES`].
    #[serde(default = "default_mode")]
    pub mode: String,
    /// The section position in [0, 1]: the fraction of the scene's depth cut away along
    /// the view direction; 0 is no section.
    #[serde(default)]
    pub section: f32,
}

fn default_mode() -> String {
    VIEW_MODES[0].to_owned()
}

impl ViewSettings {
    /// A shaded, uncut view of `kind`.
    pub fn new(kind: ViewKind) -> Self {
        Self {
            kind_name: kind.name().to_owned(),
            mode: default_mode(),
            section: 0.0,
        }
    }

    /// The view, if [`ViewSettings::kind_name`] names one.
    pub fn kind(&self) -> Option<ViewKind> {
        self.kind_name.parse().ok()
    }

    /// Replaces what a hand-edited file got wrong with the pane's default: an unknown
    /// view, an unknown mode, a section outside [0, 1].
    fn clamp(&mut self, slot: usize) {
        self.kind_name = match self.kind() {
            Some(kind) => kind.name().to_owned(),
            None => DEFAULT_VIEW_KINDS[slot.min(3)].name().to_owned(),
        };
        let mode = self.mode.trim().to_ascii_lowercase().replace('-', "");
        self.mode = if VIEW_MODES.contains(&mode.as_str()) {
            mode
        } else {
            default_mode()
        };
        self.section = if self.section.is_finite() {
            self.section.clamp(0.0, 1.0)
        } else {
            0.0
        };
    }
}

/// Reads `views` from a list of any length: missing panes get their defaults, extra
/// entries are ignored, so a hand-edited list cannot fail the whole file.
fn views_from_list<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<[ViewSettings; 4], D::Error> {
    let list = Vec::<ViewSettings>::deserialize(deserializer)?;
    let mut views = default_views();
    for (slot, view) in views.iter_mut().zip(list) {
        *slot = view;
    }
    Ok(views)
}

fn default_views() -> [ViewSettings; 4] {
    DEFAULT_VIEW_KINDS.map(ViewSettings::new)
}

/// The editor settings kept between runs. Missing fields take their defaults and unknown
/// ones are ignored, so files from older and newer versions load. The triangle-selection
/// mode is deliberately not kept: starting in it surprises.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EditorSettings {
    /// Recently opened files.
    pub recent: RecentFiles,
    /// Decimals the inspector shows, at most [`MAX_INSPECTOR_PRECISION`].
    pub inspector_precision: usize,
    /// Whether the orthographic views pan and zoom together.
    pub linked_views: bool,
    /// Grid snap step in scene units (> 0).
    pub grid_snap: f64,
    /// Rotation snap step in degrees, in (0, 180].
    pub angle_snap_degrees: f64,
    /// Where the vertical split between the left and right panes lies, as a fraction of
    /// the width in [0.1, 0.9].
    pub split_x: f32,
    /// Where the horizontal split between the upper and lower panes lies, as a fraction
    /// of the height in [0.1, 0.9].
    pub split_y: f32,
    /// The pane shown alone (0..4), if one is maximised.
    pub maximised: Option<usize>,
    /// The four panes: upper left, upper right, lower left, lower right.
    #[serde(deserialize_with = "views_from_list")]
    pub views: [ViewSettings; 4],
}

impl Default for EditorSettings {
    fn default() -> Self {
        Self {
            recent: RecentFiles::default(),
            inspector_precision: 4,
            linked_views: true,
            grid_snap: 1.0,
            angle_snap_degrees: 15.0,
            split_x: 0.5,
            split_y: 0.5,
            maximised: None,
            views: default_views(),
        }
    }
}

/// Why stored settings could not be read (the editor then starts with the defaults).
#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    /// Not JSON, or a field of the wrong type.
    #[error("cannot read the editor settings: {0}")]
    Json(#[from] serde_json::Error),
}

impl EditorSettings {
    /// The settings as JSON (out-of-range values clamped first, so it always reads back).
    pub fn to_json(&self) -> String {
        let mut clean = self.clone();
        clean.clamp();
        // These types have only string keys and finite numbers after clamping, so
        // serde_json cannot fail; an empty object (all defaults) is the safe fallback.
        serde_json::to_string_pretty(&clean).unwrap_or_else(|_| "{}".to_owned())
    }

    /// Reads settings written by [`EditorSettings::to_json`] or edited by hand: missing
    /// fields take their defaults, unknown ones are ignored and out-of-range values are
    /// clamped, so the layout is always usable.
    pub fn from_json(text: &str) -> Result<Self, SettingsError> {
        let mut settings: Self = serde_json::from_str(text)?;
        settings.clamp();
        Ok(settings)
    }

    /// Brings every value into its range (non-finite numbers take the default).
    pub fn clamp(&mut self) {
        let defaults = Self::default();
        self.recent.normalize();
        self.inspector_precision = self.inspector_precision.min(MAX_INSPECTOR_PRECISION);
        self.grid_snap = if self.grid_snap.is_finite() && self.grid_snap > 0.0 {
            self.grid_snap.clamp(1e-6, 1e6)
        } else {
            defaults.grid_snap
        };
        self.angle_snap_degrees =
            if self.angle_snap_degrees.is_finite() && self.angle_snap_degrees > 0.0 {
                self.angle_snap_degrees.clamp(0.01, 180.0)
            } else {
                defaults.angle_snap_degrees
            };
        let split = |value: f32, default: f32| {
            if value.is_finite() {
                value.clamp(0.1, 0.9)
            } else {
                default
            }
        };
        self.split_x = split(self.split_x, defaults.split_x);
        self.split_y = split(self.split_y, defaults.split_y);
        self.maximised = self.maximised.filter(|&i| i < self.views.len());
        for (slot, view) in self.views.iter_mut().enumerate() {
            view.clamp(slot);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Saving and exporting

/// Saves the document as glTF (`.glb`, or `.gltf` with the buffer embedded), the formats
/// that keep everything (hierarchy, names, exact transforms); OBJ goes through
/// [`export_obj`].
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

/// Exports the scene as OBJ with an MTL beside it, crash-safely, in world or local
/// coordinates. An export replaces the target without the changed-on-disk check (the
/// file dialog asked already).
pub fn export_obj(scene: &Scene, path: &Path, space: ObjSpace) -> Result<(), Error> {
    Ok(riss_scene::persist::obj::export_obj(scene, path, space)?)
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

// ---------------------------------------------------------------------------------------
// Autosave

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
    /// Starts autosaving for `document` (`None`: untitled) at most once per `interval`.
    pub fn new(document: Option<&Path>, untitled_folder: &Path, interval: Duration) -> Self {
        Self {
            autosaver: Autosaver::new(recovery_path(document, untitled_folder), interval),
        }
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

    /// Two triangles (a quad) and one more, in two groups.
    const OBJ: &str = "o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n\
                       o tri\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 5 6 7\n";

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    fn finish(mut job: LoadJob) -> Result<LoadedDocument, LoadFailure> {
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

    fn scene() -> Scene {
        let imported =
            riss_scene::import::obj::import_obj_bytes(Path::new("t.obj"), OBJ.as_bytes(), None)
                .unwrap();
        Scene::from_imported(imported).unwrap()
    }

    #[test]
    fn load_job_loads_an_obj_and_reports_read_progress() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "model.obj", OBJ);
        let total = OBJ.len() as f32;
        let (step, gate) = mpsc::channel::<()>();
        let gate = std::sync::Mutex::new(gate);
        let (reached, at_chunk) = mpsc::channel::<()>();
        let options = ReadOptions {
            chunk: 16,
            after_chunk: Some(Box::new(move || {
                let _ = reached.send(());
                // Waits for the test to let it go on; once `step` is dropped it runs free.
                let _ = gate.lock().unwrap().recv();
            })),
        };
        let mut job = LoadJob::start_with(path.clone(), options);
        at_chunk.recv_timeout(Duration::from_secs(30)).unwrap();
        match job.poll() {
            LoadPoll::Running(progress) => {
                assert_eq!(progress.stage, LoadStage::Reading);
                assert_eq!(progress.fraction, Some(16.0 / total));
            }
            LoadPoll::Done(_) => panic!("finished while paused"),
        }
        step.send(()).unwrap();
        at_chunk.recv_timeout(Duration::from_secs(30)).unwrap();
        match job.poll() {
            LoadPoll::Running(progress) => assert_eq!(progress.fraction, Some(32.0 / total)),
            LoadPoll::Done(_) => panic!("finished while paused"),
        }
        drop(step);
        let document = finish(job).unwrap();
        assert_eq!(document.path, path);
        assert_eq!(document.scene.stats().stored_triangles, 3);
        assert_eq!(document.stamp, FileStamp::of(&path).unwrap());
        assert!(document.stamp.is_some());
    }

    #[test]
    fn load_job_with_default_chunks_matches_import_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "model.OBJ", OBJ);
        let document = LoadJob::start(path.clone()).wait().unwrap();
        let direct = Scene::from_imported(riss_scene::import::import_file(&path).unwrap()).unwrap();
        assert_eq!(document.scene.stats().stored_triangles, 3);
        assert_eq!(
            document.scene.stats().nodes,
            direct.stats().nodes,
            "same hierarchy as import_file"
        );
        assert!(document.warnings.is_empty());
        // The views' edges come along, one set per mesh, as the renderer would extract
        // them.
        assert_eq!(document.edges.len(), document.scene.meshes().count());
        for (id, edges) in &document.edges {
            let mesh = document.scene.mesh(*id).unwrap();
            let expected = riss_render::extract_edges(
                mesh.positions(),
                mesh.triangles(),
                riss_render::DEFAULT_CREASE_ANGLE,
            );
            assert_eq!(edges, &expected);
            assert!(!edges.all.is_empty());
        }
    }

    #[test]
    fn a_missing_file_fails_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("absent.obj");
        let failure = finish(LoadJob::start(path.clone())).unwrap_err();
        assert_eq!(failure.path, path);
        assert!(failure.message.contains("absent.obj"), "{failure}");
        assert!(failure.message.contains("cannot read"), "{failure}");
    }

    #[test]
    fn a_broken_file_fails_naming_it_and_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n");
        let failure = finish(LoadJob::start(path.clone())).unwrap_err();
        assert!(failure.message.contains("broken.obj:3"), "{failure}");

        let path = write(dir.path(), "broken.glb", "not a glb");
        let failure = finish(LoadJob::start(path)).unwrap_err();
        assert!(failure.message.contains("broken.glb"), "{failure}");

        let path = write(dir.path(), "notes.txt", "hello");
        let failure = finish(LoadJob::start(path)).unwrap_err();
        assert!(failure.message.contains("notes.txt"), "{failure}");
        assert!(failure.message.contains("unsupported"), "{failure}");
    }

    #[test]
    fn a_panic_in_the_worker_becomes_a_failure() {
        let job = LoadJob::spawn(PathBuf::from("boom.obj"), |_| panic!("kaboom"));
        let failure = finish(job).unwrap_err();
        assert!(failure.message.contains("boom.obj"), "{failure}");
        assert!(failure.message.contains("kaboom"), "{failure}");
    }

    #[test]
    fn the_result_is_given_once() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "model.obj", OBJ);
        let mut job = LoadJob::start(path);
        let deadline = Instant::now() + Duration::from_secs(30);
        while let LoadPoll::Running(_) = job.poll() {
            assert!(Instant::now() < deadline);
            std::thread::sleep(Duration::from_millis(1));
        }
        match job.poll() {
            LoadPoll::Done(Err(failure)) => {
                assert!(failure.message.contains("already taken"), "{failure}")
            }
            other => panic!("expected a second Done(Err), got {other:?}"),
        }
    }

    #[test]
    fn dropping_a_job_does_not_wait_and_tells_the_worker_to_stop() {
        let (saw_cancel, cancelled) = mpsc::channel();
        let job = LoadJob::spawn(PathBuf::from("slow.obj"), move |shared| {
            let deadline = Instant::now() + Duration::from_secs(30);
            while !shared.is_cancelled() && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(1));
            }
            let _ = saw_cancel.send(shared.is_cancelled());
            Err(LoadFailure::cancelled(Path::new("slow.obj")))
        });
        let start = Instant::now();
        job.cancel();
        assert!(start.elapsed() < Duration::from_millis(500));
        assert!(cancelled.recv_timeout(Duration::from_secs(30)).unwrap());
    }

    #[test]
    fn a_cancelled_read_stops_between_chunks() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "model.obj", OBJ);
        let (reached, at_chunk) = mpsc::channel::<()>();
        let (release, gate) = mpsc::channel::<()>();
        let gate = std::sync::Mutex::new(gate);
        let shared = Arc::new(Shared::new());
        let worker_shared = Arc::clone(&shared);
        let worker = std::thread::spawn(move || {
            let options = ReadOptions {
                chunk: 8,
                after_chunk: Some(Box::new(move || {
                    let _ = reached.send(());
                    let _ = gate.lock().unwrap().recv();
                })),
            };
            load_document(&path, &worker_shared, &options)
        });
        at_chunk.recv_timeout(Duration::from_secs(30)).unwrap();
        shared.cancelled.store(true, Ordering::Release);
        drop(release);
        let failure = worker.join().unwrap().unwrap_err();
        assert!(failure.message.contains("cancelled"), "{failure}");
        assert_eq!(shared.read.load(Ordering::Acquire), 8);
    }

    #[test]
    fn recent_files_are_ordered_deduplicated_and_limited() {
        let dir = tempfile::tempdir().unwrap();
        let a = write(dir.path(), "a.obj", OBJ);
        let b = write(dir.path(), "b.obj", OBJ);
        let mut recent = RecentFiles::default();
        recent.add(&a);
        recent.add(&b);
        // The same file by another spelling is one entry, moved to the front.
        recent.add(&dir.path().join(".").join("a.obj"));
        let canonical = |p: &Path| std::fs::canonicalize(p).unwrap();
        assert_eq!(recent.entries(), &[canonical(&a), canonical(&b)]);

        for i in 0..12 {
            recent.add(&dir.path().join(format!("missing{i}.obj")));
        }
        assert_eq!(recent.entries().len(), MAX_RECENT_FILES);
        assert!(recent.entries()[0].ends_with("missing11.obj"));
        assert!(!recent.entries().contains(&canonical(&b)));

        assert!(recent.remove(&dir.path().join("missing11.obj")));
        assert!(!recent.remove(&dir.path().join("missing11.obj")));
        assert_eq!(recent.entries().len(), MAX_RECENT_FILES - 1);
    }

    #[test]
    fn prune_drops_files_that_are_gone() {
        let dir = tempfile::tempdir().unwrap();
        let a = write(dir.path(), "a.obj", OBJ);
        let b = write(dir.path(), "b.obj", OBJ);
        let mut recent = RecentFiles::default();
        recent.add(&a);
        recent.add(&b);
        std::fs::remove_file(&a).unwrap();
        assert_eq!(recent.prune_missing(), 1);
        assert_eq!(recent.entries(), &[std::fs::canonicalize(&b).unwrap()]);
    }

    #[test]
    fn settings_round_trip_through_json() {
        let dir = tempfile::tempdir().unwrap();
        let mut settings = EditorSettings::default();
        settings.recent.add(&write(dir.path(), "a.obj", OBJ));
        settings.inspector_precision = 6;
        settings.linked_views = false;
        settings.grid_snap = 0.25;
        settings.angle_snap_degrees = 5.0;
        settings.split_x = 0.3;
        settings.split_y = 0.7;
        settings.maximised = Some(3);
        settings.views[1].mode = "xray".into();
        settings.views[2].section = 0.4;
        let back = EditorSettings::from_json(&settings.to_json()).unwrap();
        assert_eq!(back, settings);
        assert_eq!(
            EditorSettings::from_json(&EditorSettings::default().to_json()).unwrap(),
            EditorSettings::default()
        );
    }

    #[test]
    fn defaults_are_the_documented_ones() {
        let settings = EditorSettings::default();
        assert_eq!(settings.inspector_precision, 4);
        assert!(settings.linked_views);
        assert_eq!(settings.grid_snap, 1.0);
        assert_eq!(settings.angle_snap_degrees, 15.0);
        assert_eq!((settings.split_x, settings.split_y), (0.5, 0.5));
        assert_eq!(settings.maximised, None);
        let names: Vec<&str> = settings
            .views
            .iter()
            .map(|v| v.kind_name.as_str())
            .collect();
        assert_eq!(names, ["front", "side", "top", "persp"]);
        assert!(settings.views.iter().all(|v| v.mode == "shaded"));
        assert_eq!(settings.views[3].kind(), Some(ViewKind::Perspective));
    }

    #[test]
    fn out_of_range_settings_are_clamped() {
        let text = r#"{
            "inspector_precision": 99,
            "grid_snap": -2,
            "angle_snap_degrees": 720,
            "split_x": 0.0,
            "split_y": 5.5,
            "maximised": 7,
            "views": [
                {"kind_name": "Grundriss", "mode": "X-Ray", "section": 3},
                {"kind_name": "sideways", "mode": "cartoon", "section": -1}
            ],
            "recent": ["/a.obj", "/a.obj", "/b.obj"]
        }"#;
        let settings = EditorSettings::from_json(text).unwrap();
        assert_eq!(settings.inspector_precision, MAX_INSPECTOR_PRECISION);
        assert_eq!(settings.grid_snap, 1.0);
        assert_eq!(settings.angle_snap_degrees, 180.0);
        assert_eq!(settings.split_x, 0.1);
        assert_eq!(settings.split_y, 0.9);
        assert_eq!(settings.maximised, None);
        assert_eq!(settings.views[0].kind_name, "top");
        assert_eq!(settings.views[0].mode, "xray");
        assert_eq!(settings.views[0].section, 1.0);
        // An unknown view falls back to the pane's default (pane 1: the side view).
        assert_eq!(settings.views[1].kind_name, "side");
        assert_eq!(settings.views[1].mode, "shaded");
        assert_eq!(settings.views[1].section, 0.0);
        // Missing panes keep theirs.
        assert_eq!(settings.views[3], ViewSettings::new(ViewKind::Perspective));
        assert_eq!(
            settings.recent.entries(),
            &[PathBuf::from("/a.obj"), PathBuf::from("/b.obj")]
        );

        // Non-finite values never reach the JSON, so it reads back.
        let bad = EditorSettings {
            split_x: f32::NAN,
            grid_snap: f64::INFINITY,
            ..EditorSettings::default()
        };
        let back = EditorSettings::from_json(&bad.to_json()).unwrap();
        assert_eq!(back, EditorSettings::default());
    }

    #[test]
    fn partial_and_unknown_fields_still_load() {
        let settings =
            EditorSettings::from_json(r#"{"linked_views": false, "from_the_future": [1, 2]}"#)
                .unwrap();
        assert!(!settings.linked_views);
        assert_eq!(settings.inspector_precision, 4);
        assert_eq!(settings.views, EditorSettings::default().views);

        let settings =
            EditorSettings::from_json(r#"{"views": [{"kind_name": "left"}, {}]}"#).unwrap();
        assert_eq!(settings.views[0].kind_name, "left");
        assert_eq!(settings.views[0].mode, "shaded");
        assert_eq!(settings.views[1].kind_name, "side");

        assert_eq!(
            EditorSettings::from_json("{}").unwrap(),
            EditorSettings::default()
        );
        assert!(EditorSettings::from_json("not json").is_err());
        assert!(EditorSettings::from_json(r#"{"split_x": "wide"}"#).is_err());
    }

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
        export_obj(&scene(), &path, ObjSpace::World).unwrap();
        let document = LoadJob::start(path).wait().unwrap();
        assert_eq!(document.scene.stats().stored_triangles, 3);
    }

    #[test]
    fn autosave_writes_recovery_and_saving_discards_it() {
        let dir = tempfile::tempdir().unwrap();
        let document = dir.path().join("doc.glb");
        assert_eq!(recovery_offer(Some(&document), dir.path()), None);
        let session = AutosaveSession::new(Some(&document), dir.path(), Duration::ZERO);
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
        let session = AutosaveSession::new(None, dir.path(), Duration::ZERO);
        assert!(session.recovery_path().starts_with(dir.path()));
        session.document_changed(&scene());
        session.flush();
        drop(session);
        assert!(recovery_offer(None, dir.path()).is_some());
    }
}
