//! Autosave: a background thread that writes the editor's scene to a recovery file after
//! changes, at most once per interval, and the check on start-up that offers to restore.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant, SystemTime};

use super::{PersistError, gltf::to_glb};
use crate::Scene;

/// The recovery file for a scene file: `.NAME.recovery.glb` in the same folder (so it is
/// on the same disk and found again next to the scene). Unsaved new scenes use
/// `untitled` in the given folder.
pub fn recovery_path(scene_path: Option<&Path>, untitled_folder: &Path) -> PathBuf {
    match scene_path {
        Some(path) => {
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let folder = path
                .parent()
                .filter(|p| !p.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            folder.join(format!(".{name}.recovery.glb"))
        }
        None => untitled_folder.join(".untitled.recovery.glb"),
    }
}

/// A recovery file that is newer than its scene file: what to offer on start-up.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecoveryOffer {
    /// The recovery file (a .glb the importer reads).
    pub recovery: PathBuf,
    /// When it was written.
    pub written: SystemTime,
}

/// The offer to restore, if `recovery` exists and is newer than `scene_path` (or the
/// scene file is gone).
pub fn check_recovery(scene_path: Option<&Path>, recovery: &Path) -> Option<RecoveryOffer> {
    let written = std::fs::metadata(recovery)
        .and_then(|m| m.modified())
        .ok()?;
    let scene_time = scene_path.and_then(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok());
    match scene_time {
        Some(saved) if saved >= written => None,
        _ => Some(RecoveryOffer {
            recovery: recovery.to_path_buf(),
            written,
        }),
    }
}

enum Message {
    Snapshot(Box<Scene>),
    Flush(Sender<()>),
    Discard(Sender<()>),
}

/// What the autosave thread did last; for the status bar and for tests.
#[derive(Debug, Clone, Default)]
pub struct AutosaveStatus {
    /// Recovery files written so far.
    pub writes: u64,
    /// When the last one was written.
    pub last_write: Option<SystemTime>,
    /// The last failure (the editor shows it), cleared by the next success.
    pub last_error: Option<String>,
}

/// Writes recovery snapshots on its own thread, so the UI never waits for the disk.
///
/// Call [`Autosaver::scene_changed`] after every edit with a snapshot (cloning a
/// [`Scene`] shares its meshes, so it is cheap). Snapshots arriving faster than the
/// interval are coalesced: only the newest is written, at most once per interval.
pub struct Autosaver {
    sender: Option<Sender<Message>>,
    thread: Option<JoinHandle<()>>,
    status: Arc<Mutex<AutosaveStatus>>,
    path: PathBuf,
}

impl Autosaver {
    /// Starts the thread writing to `recovery` at most once per `min_interval`. Fails,
    /// naming the file, when the system cannot start a thread.
    pub fn new(recovery: PathBuf, min_interval: Duration) -> Result<Self, PersistError> {
        Self::start(
            std::thread::Builder::new().name("riss-autosave".into()),
            recovery,
            min_interval,
        )
    }

    /// [`Autosaver::new`] with the thread made by `builder` (tests make one that fails).
    fn start(
        builder: std::thread::Builder,
        recovery: PathBuf,
        min_interval: Duration,
    ) -> Result<Self, PersistError> {
        let (sender, receiver) = mpsc::channel::<Message>();
        let status = Arc::new(Mutex::new(AutosaveStatus::default()));
        let thread_status = Arc::clone(&status);
        let path = recovery.clone();
        let thread = builder
            .spawn(move || {
                let mut pending: Option<Box<Scene>> = None;
                let mut last_write: Option<Instant> = None;
                let write = |scene: &Scene, status: &Mutex<AutosaveStatus>| {
                    let result = to_glb(scene)
                        .map_err(|message| PersistError::Unrepresentable {
                            path: path.clone(),
                            message,
                        })
                        .and_then(|bytes| super::atomic_write(&path, |w| w.write_all(&bytes)));
                    let mut status = status.lock().unwrap_or_else(|e| e.into_inner());
                    match result {
                        Ok(()) => {
                            status.writes += 1;
                            status.last_write = Some(SystemTime::now());
                            status.last_error = None;
                        }
                        Err(e) => status.last_error = Some(e.to_string()),
                    }
                };
                loop {
                    let due = match (&pending, last_write) {
                        (Some(_), Some(at)) => {
                            Some((at + min_interval).saturating_duration_since(Instant::now()))
                        }
                        (Some(_), None) => Some(Duration::ZERO),
                        (None, _) => None,
                    };
                    let message = match due {
                        Some(wait) if wait.is_zero() => Err(RecvTimeoutError::Timeout),
                        Some(wait) => receiver.recv_timeout(wait),
                        None => receiver.recv().map_err(|_| RecvTimeoutError::Disconnected),
                    };
                    match message {
                        Ok(Message::Snapshot(scene)) => pending = Some(scene),
                        Ok(Message::Flush(done)) => {
                            if let Some(scene) = pending.take() {
                                write(&scene, &thread_status);
                                last_write = Some(Instant::now());
                            }
                            let _ = done.send(());
                        }
                        Ok(Message::Discard(done)) => {
                            pending = None;
                            let _ = std::fs::remove_file(&path);
                            let _ = done.send(());
                        }
                        Err(RecvTimeoutError::Timeout) => {
                            if let Some(scene) = pending.take() {
                                write(&scene, &thread_status);
                                last_write = Some(Instant::now());
                            }
                        }
                        Err(RecvTimeoutError::Disconnected) => {
                            // The editor is closing: keep the newest changes.
                            if let Some(scene) = pending.take() {
                                write(&scene, &thread_status);
                            }
                            return;
                        }
                    }
                }
            })
            .map_err(|source| PersistError::Autosave {
                path: recovery.clone(),
                source,
            })?;
        Ok(Self {
            sender: Some(sender),
            thread: Some(thread),
            status,
            path: recovery,
        })
    }

    /// The recovery file this autosaver writes.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Hands the thread a snapshot of the changed scene; returns at once.
    pub fn scene_changed(&self, snapshot: Scene) {
        if let Some(sender) = &self.sender {
            let _ = sender.send(Message::Snapshot(Box::new(snapshot)));
        }
    }

    /// Writes any pending snapshot now and waits until it is on disk.
    pub fn flush(&self) {
        self.round_trip(Message::Flush);
    }

    /// Drops pending snapshots and deletes the recovery file (after a successful save,
    /// or when the user declines to restore); waits until done.
    pub fn discard(&self) {
        self.round_trip(Message::Discard);
    }

    fn round_trip(&self, make: impl FnOnce(Sender<()>) -> Message) {
        if let Some(sender) = &self.sender {
            let (done, wait) = mpsc::channel();
            if sender.send(make(done)).is_ok() {
                let _ = wait.recv();
            }
        }
    }

    /// What the thread has done so far.
    pub fn status(&self) -> AutosaveStatus {
        self.status
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }
}

impl Drop for Autosaver {
    fn drop(&mut self) {
        // Closing the channel makes the thread write what is pending and stop.
        self.sender.take();
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_thread_that_cannot_start_is_an_error_naming_the_recovery_file() {
        // No system gives a thread a stack of the whole address space.
        let builder = std::thread::Builder::new().stack_size(usize::MAX);
        let recovery = std::env::temp_dir().join(".riss-test.recovery.glb");
        let error = match Autosaver::start(builder, recovery, Duration::ZERO) {
            Ok(_) => panic!("the thread started"),
            Err(e) => e,
        };
        assert!(matches!(error, PersistError::Autosave { .. }), "{error}");
        assert!(
            error.to_string().contains(".riss-test.recovery.glb"),
            "{error}"
        );
    }
}
