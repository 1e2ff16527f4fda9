//! Loading a scene file on a worker thread with progress and cancelling, so that a large
//! mesh never blocks the window. The views' per-mesh data (edges) is prepared on the same
//! thread through a [`MeshPrepare`] hook that the app supplies.

use std::io::Read;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU8, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::time::{Duration, Instant};

use riss_scene::import::{Format, ImportError, ImportWarning};
use riss_scene::persist::{FileStamp, PersistError};
use riss_scene::{Mesh, MeshId, Scene, panic_message};

use crate::Error;

/// Work done for each mesh on the loader thread once the scene is built, for what the
/// window needs per mesh (the views' edges: extracting them is most of an upload, which
/// would otherwise run on the UI thread in the first frame after a load). The app
/// supplies it, so that this crate does not name the renderer.
pub trait MeshPrepare: Send + Sync + 'static {
    /// What one mesh gives.
    type Prepared: Send + 'static;
    /// Prepares one mesh.
    fn prepare(&self, mesh: &Mesh) -> Self::Prepared;
}

/// No per-mesh work: the command line and tests.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoPrepare;

impl MeshPrepare for NoPrepare {
    type Prepared = ();
    fn prepare(&self, _mesh: &Mesh) {}
}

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
pub struct LoadedDocument<T = ()> {
    /// The file.
    pub path: PathBuf,
    /// The scene graph, with world boxes and BVHs built.
    pub scene: Scene,
    /// What the [`MeshPrepare`] hook gave for each mesh, on the loader thread.
    pub prepared: Vec<(MeshId, T)>,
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
pub enum LoadPoll<T = ()> {
    /// Still working.
    Running(LoadProgress),
    /// Finished. This is returned once; later polls say the result was already taken.
    Done(Result<LoadedDocument<T>, LoadFailure>),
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

/// A load's result, as the worker sends it.
type LoadResult<T> = Result<LoadedDocument<T>, LoadFailure>;

enum JobState<T> {
    Waiting(Receiver<LoadResult<T>>),
    /// A result known without a worker (the thread could not be started).
    Ready(Box<LoadResult<T>>),
    Taken,
}

/// A scene file being loaded on a worker thread, polled from the UI thread.
///
/// Dropping the job (or [`LoadJob::cancel`]) never waits: the worker is detached, told to
/// stop at its next step, and its result is dropped on its own thread. A panic in the
/// worker becomes a [`LoadFailure`].
pub struct LoadJob<P: MeshPrepare = NoPrepare> {
    path: PathBuf,
    shared: Arc<Shared>,
    state: JobState<P::Prepared>,
}

impl<P: MeshPrepare> std::fmt::Debug for LoadJob<P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoadJob")
            .field("path", &self.path)
            .field("progress", &self.shared.progress())
            .finish_non_exhaustive()
    }
}

impl LoadJob<NoPrepare> {
    /// Starts loading `path` (`.obj`, `.gltf`, `.glb`, `.stl`, or an STL without a known
    /// extension) on a new thread, with no per-mesh
    /// work; returns at once. See [`LoadJob::start_preparing`].
    pub fn start(path: PathBuf) -> Self {
        Self::start_preparing(path, Arc::new(NoPrepare))
    }
}

impl<P: MeshPrepare> LoadJob<P> {
    /// Starts loading `path` (`.obj`, `.gltf`, `.glb`, `.stl`, or an STL without a known
    /// extension) on a new thread; returns at once.
    ///
    /// The file is read in [`READ_CHUNK`] pieces with a real byte fraction (then stamped
    /// from the page cache), parsed from memory and built into a [`Scene`]; then `prepare`
    /// runs on every mesh, on the same thread.
    pub fn start_preparing(path: PathBuf, prepare: Arc<P>) -> Self {
        Self::start_with(path, ReadOptions::default(), prepare)
    }

    fn start_with(path: PathBuf, options: ReadOptions, prepare: Arc<P>) -> Self {
        let file = path.clone();
        Self::spawn(path, move |shared| {
            load_document(&file, shared, &options, &*prepare)
        })
    }

    /// Runs `work` on a worker thread, catching its panics.
    fn spawn<F>(path: PathBuf, work: F) -> Self
    where
        F: FnOnce(&Shared) -> LoadResult<P::Prepared> + Send + 'static,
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
                        let what = panic_message(&*payload);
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
        Self {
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
    pub fn poll(&mut self) -> LoadPoll<P::Prepared> {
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
    pub fn wait(mut self) -> LoadResult<P::Prepared> {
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

impl<P: MeshPrepare> Drop for LoadJob<P> {
    fn drop(&mut self) {
        // No join: the worker notices the flag between chunks and stages.
        self.shared.cancelled.store(true, Ordering::Release);
    }
}

/// The worker's whole job: read, parse, build, checking the cancel flag between steps.
fn load_document<P: MeshPrepare>(
    path: &Path,
    shared: &Shared,
    options: &ReadOptions,
    prepare: &P,
) -> LoadResult<P::Prepared> {
    // A known extension decides before the read; any other file is read and its content
    // decides (an STL without an extension), or it is refused then.
    let by_extension = Format::of(path).ok();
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
    let format = match by_extension {
        Some(format) => format,
        None => Format::sniff(path, &bytes).map_err(|e| LoadFailure::import(path, &e))?,
    };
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
    let prepared = scene
        .meshes()
        .map(|(id, mesh)| (id, prepare.prepare(mesh)))
        .collect();
    let build_time = start.elapsed();

    Ok(LoadedDocument {
        path: path.to_path_buf(),
        scene,
        prepared,
        stamp,
        warnings,
        read_time,
        parse_time,
        build_time,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::test_support::{OBJ, finish, write};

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
        let mut job = LoadJob::start_with(path.clone(), options, Arc::new(NoPrepare));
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
        assert_eq!(document.prepared.len(), document.scene.meshes().count());
    }

    /// A hook that gives each mesh's triangle count and counts its calls.
    struct CountTriangles(std::sync::atomic::AtomicUsize);

    impl MeshPrepare for CountTriangles {
        type Prepared = usize;
        fn prepare(&self, mesh: &Mesh) -> usize {
            self.0.fetch_add(1, Ordering::Relaxed);
            mesh.triangles().len()
        }
    }

    #[test]
    fn the_prepare_hook_runs_once_per_mesh_on_the_loader_thread() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), "model.obj", OBJ);
        let hook = Arc::new(CountTriangles(Default::default()));
        let document = LoadJob::start_preparing(path, Arc::clone(&hook))
            .wait()
            .unwrap();
        let meshes = document.scene.meshes().count();
        assert_eq!(meshes, 2);
        assert_eq!(hook.0.load(Ordering::Relaxed), meshes);
        for (id, triangles) in &document.prepared {
            assert_eq!(
                *triangles,
                document.scene.mesh(*id).unwrap().triangles().len()
            );
        }
        let total: usize = document.prepared.iter().map(|(_, n)| n).sum();
        assert_eq!(total, 3);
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
    fn an_stl_without_an_extension_loads_by_its_content() {
        let dir = tempfile::tempdir().unwrap();
        let text = "solid part\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                    vertex 0 1 0\nendloop\nendfacet\nendsolid part\n";
        let path = write(dir.path(), "part", text);
        let document = finish(LoadJob::start(path.clone())).unwrap();
        assert_eq!(document.scene.stats().stored_triangles, 1);
        let (_, node) = document.scene.nodes().next().unwrap();
        assert_eq!(node.name(), "part");
        let path = write(dir.path(), "part.STL", text);
        let document = finish(LoadJob::start(path)).unwrap();
        assert_eq!(document.scene.stats().stored_triangles, 1);
    }

    #[test]
    fn a_panic_in_the_worker_becomes_a_failure() {
        let job = LoadJob::<NoPrepare>::spawn(PathBuf::from("boom.obj"), |_| panic!("kaboom"));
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
        let job = LoadJob::<NoPrepare>::spawn(PathBuf::from("slow.obj"), move |shared| {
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
            load_document(&path, &worker_shared, &options, &NoPrepare)
        });
        at_chunk.recv_timeout(Duration::from_secs(30)).unwrap();
        shared.cancelled.store(true, Ordering::Release);
        drop(release);
        let failure = worker.join().unwrap().unwrap_err();
        assert!(failure.message.contains("cancelled"), "{failure}");
        assert_eq!(shared.read.load(Ordering::Acquire), 8);
    }
}
