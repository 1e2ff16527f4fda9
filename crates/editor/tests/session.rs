//! The document session without a window: open and poll, save, save as, the
//! changed-on-disk question, export, recovery after a crash, and the close guard.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use riss_editor::files::{
    LoadJob, MeshPrepare, RecentFiles, SceneSource, load_scene, recovery_offer,
};
use riss_editor::state::MessageLevel;
use riss_editor::{EditorState, Polled, SaveOutcome, Session, Startup};
use riss_scene::persist::ObjSpace;
use riss_scene::persist::autosave::recovery_path;
use riss_scene::{Mesh, Transform};

/// Two triangles (a quad) and one more, in two groups.
const OBJ: &str = "o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n\
                   o tri\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 5 6 7\n";

/// The hook gives each mesh's triangle count, standing in for the app's edges.
struct Triangles;

impl MeshPrepare for Triangles {
    type Prepared = usize;
    fn prepare(&self, mesh: &Mesh) -> usize {
        mesh.triangles().len()
    }
}

struct Fixture {
    dir: tempfile::TempDir,
    state: EditorState,
    session: Session<Triangles>,
    recent: RecentFiles,
}

impl Fixture {
    /// The editor on the default scene, its untitled autosave in a temporary folder.
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let scene = load_scene(&SceneSource::Default).unwrap().scene;
        let mut state = EditorState::new(scene);
        let mut session = Session::new(dir.path().join("untitled"), Arc::new(Triangles))
            .with_autosave_interval(Duration::ZERO);
        std::fs::create_dir_all(dir.path().join("untitled")).unwrap();
        session.start(&mut state, Startup::DefaultScene);
        Self {
            dir,
            state,
            session,
            recent: RecentFiles::default(),
        }
    }

    fn file(&self, name: &str, text: &str) -> PathBuf {
        let path = self.dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    /// Polls until the load is over.
    fn finish_load(&mut self) -> Polled<usize> {
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            match self.session.poll(&mut self.state, &mut self.recent) {
                Polled::Loading(_) => {
                    assert!(Instant::now() < deadline, "the load does not finish");
                    std::thread::sleep(Duration::from_millis(1));
                }
                done => return done,
            }
        }
    }

    fn messages(&mut self, level: MessageLevel) -> Vec<String> {
        self.state
            .take_messages()
            .into_iter()
            .filter(|m| m.level == level)
            .map(|m| m.text)
            .collect()
    }

    /// Moves the first root's first child: one undoable change of the scene.
    fn edit(&mut self) {
        let node = self.state.doc.scene.nodes().next().unwrap().0;
        let mut t = *self.state.doc.scene.node(node).unwrap().local_transform();
        t.translation.x += 0.5;
        self.state.set_local_transform(node, t);
    }
}

#[test]
fn opening_a_file_replaces_the_scene_in_the_background() {
    let mut f = Fixture::new();
    assert!(matches!(
        f.session.poll(&mut f.state, &mut f.recent),
        Polled::Idle
    ));
    let path = f.file("model.obj", OBJ);
    f.session.open(path.clone());
    assert!(f.session.is_loading());
    let Polled::Replaced(prepared) = f.finish_load() else {
        panic!("the file opens");
    };
    assert!(!f.session.is_loading());
    assert_eq!(f.state.doc.scene.stats().stored_triangles, 3);
    let mut triangles: Vec<usize> = prepared.iter().map(|&(_, n)| n).collect();
    triangles.sort();
    assert_eq!(triangles, [1, 2], "the hook ran on every mesh");
    assert_eq!(f.session.file(), Some(path.as_path()));
    assert_eq!(f.session.document_name(), "model.obj");
    assert_eq!(f.recent.entries(), &[std::fs::canonicalize(&path).unwrap()]);
    let info = f.messages(MessageLevel::Info);
    assert!(info.iter().any(|m| m.starts_with("Opened ")), "{info:?}");
    assert!(!f.state.is_dirty());
    assert_eq!(f.session.title(&f.state), "model.obj — riss");
    f.edit();
    assert_eq!(f.session.title(&f.state), "model.obj * — riss");
}

#[test]
fn a_failed_open_keeps_the_scene_and_says_why() {
    let mut f = Fixture::new();
    let before = f.state.doc.scene.stats().nodes;
    let broken = f.file("broken.obj", "v 0 0 0\nf 1 2 3\n");
    f.recent.add(&broken);
    let gone = f.dir.path().join("gone.obj");
    f.recent.add(&gone);
    f.session.open(broken);
    assert!(matches!(f.finish_load(), Polled::Failed));
    assert_eq!(f.state.doc.scene.stats().nodes, before);
    assert_eq!(f.session.file(), None);
    let errors = f.messages(MessageLevel::Error);
    assert!(
        errors.iter().any(|m| m.contains("broken.obj:2")),
        "{errors:?}"
    );
    assert_eq!(
        f.recent.entries().len(),
        1,
        "the missing file left the list"
    );
}

#[test]
fn save_asks_for_a_name_until_the_document_has_a_glb() {
    let mut f = Fixture::new();
    f.edit();
    assert!(f.state.is_dirty());
    let SaveOutcome::NeedsName(suggested) = f.session.save(&mut f.state, &mut f.recent) else {
        panic!("the default scene has no file")
    };
    assert_eq!(suggested, PathBuf::from("untitled.glb"));
    let target = f.dir.path().join("doc.glb");
    assert_eq!(
        f.session.save_as(&mut f.state, &mut f.recent, &target),
        SaveOutcome::Saved
    );
    assert!(!f.state.is_dirty());
    assert_eq!(f.session.file(), Some(target.as_path()));
    assert_eq!(
        f.session.recovery_path(),
        Some(recovery_path(Some(&target), f.dir.path()).as_path()),
        "autosave follows the new name"
    );
    // The saved file holds the edit.
    let saved = LoadJob::start(target.clone()).wait().unwrap();
    assert_eq!(saved.scene.stats().nodes, f.state.doc.scene.stats().nodes);
    // Saving again goes in place.
    f.edit();
    assert_eq!(
        f.session.save(&mut f.state, &mut f.recent),
        SaveOutcome::Saved
    );
    assert!(!f.state.is_dirty());
}

#[test]
fn an_obj_document_saves_as_glb_next_to_it() {
    let mut f = Fixture::new();
    let path = f.file("part.obj", OBJ);
    f.session.open(path);
    assert!(matches!(f.finish_load(), Polled::Replaced(_)));
    let SaveOutcome::NeedsName(suggested) = f.session.save(&mut f.state, &mut f.recent) else {
        panic!("OBJ would lose the hierarchy")
    };
    assert_eq!(suggested, f.dir.path().join("part.glb"));
    assert_eq!(
        f.session.suggested_export_path(),
        f.dir.path().join("part.obj")
    );
}

#[test]
fn a_file_changed_on_disk_is_not_overwritten_without_asking() {
    let mut f = Fixture::new();
    let target = f.dir.path().join("doc.glb");
    f.session.save_as(&mut f.state, &mut f.recent, &target);
    f.edit();
    std::fs::write(&target, b"another program's content").unwrap();
    assert_eq!(
        f.session.save(&mut f.state, &mut f.recent),
        SaveOutcome::ChangedOnDisk(target.clone())
    );
    assert_eq!(f.session.overwrite_prompt(), Some(target.as_path()));
    assert_eq!(
        std::fs::read(&target).unwrap(),
        b"another program's content"
    );
    assert!(f.state.is_dirty());
    // Cancel leaves everything as it was.
    f.session.dismiss_overwrite();
    assert_eq!(f.session.overwrite_prompt(), None);
    assert_eq!(
        f.session.confirm_overwrite(&mut f.state, &mut f.recent),
        SaveOutcome::Failed,
        "nothing is waiting"
    );
    // Asked again and confirmed: written.
    f.session.save(&mut f.state, &mut f.recent);
    assert_eq!(
        f.session.confirm_overwrite(&mut f.state, &mut f.recent),
        SaveOutcome::Saved
    );
    assert!(!f.state.is_dirty());
    assert!(LoadJob::start(target).wait().is_ok());
}

#[test]
fn a_save_that_fails_says_so_and_keeps_the_changes() {
    let mut f = Fixture::new();
    f.edit();
    let nowhere = f.dir.path().join("no such folder").join("doc.glb");
    assert_eq!(
        f.session.save_as(&mut f.state, &mut f.recent, &nowhere),
        SaveOutcome::Failed
    );
    assert!(f.state.is_dirty());
    assert_eq!(f.session.file(), None);
    let errors = f.messages(MessageLevel::Error);
    assert!(errors.iter().any(|m| m.contains("doc.glb")), "{errors:?}");
}

#[test]
fn export_writes_obj_and_leaves_the_document_alone() {
    let mut f = Fixture::new();
    f.edit();
    let out = f.dir.path().join("export.obj");
    assert!(f.session.export(&mut f.state, &out, ObjSpace::World));
    assert!(f.state.is_dirty(), "an export is a copy");
    assert_eq!(f.session.file(), None);
    let exported = LoadJob::start(out).wait().unwrap();
    assert_eq!(
        exported.scene.stats().stored_triangles,
        f.state.doc.scene.stats().instanced_triangles
    );
    assert!(!f.session.export(
        &mut f.state,
        &f.dir.path().join("nowhere/x.obj"),
        ObjSpace::Local
    ));
}

#[test]
fn autosave_follows_edits_and_is_offered_back_after_a_crash() {
    let mut f = Fixture::new();
    let doc = f.dir.path().join("doc.glb");
    f.session.save_as(&mut f.state, &mut f.recent, &doc);
    let recovery = f.session.recovery_path().unwrap().to_path_buf();
    f.session.autosave_tick(&f.state);
    f.session.flush();
    assert!(!recovery.exists(), "nothing changed: nothing written");
    f.edit();
    f.session.autosave_tick(&f.state);
    f.session.flush();
    assert!(recovery.exists(), "the edit was autosaved");
    // Undone back to the saved state: the recovery file goes.
    f.state.undo();
    f.session.autosave_tick(&f.state);
    f.session.flush();
    assert!(!recovery.exists());
    // The edit again, and then the editor dies without saving.
    f.edit();
    f.session.autosave_tick(&f.state);
    f.session.flush();
    let edited = *f
        .state
        .doc
        .scene
        .node(f.state.doc.scene.nodes().next().unwrap().0)
        .unwrap()
        .local_transform();
    drop(f.session);
    assert!(recovery_offer(Some(&doc), f.dir.path()).is_some());

    // The next session on the file offers it back; Recover loads it, modified.
    let scene = load_scene(&SceneSource::Default).unwrap().scene;
    let mut state = EditorState::new(scene);
    let mut session = Session::new(f.dir.path().join("untitled"), Arc::new(Triangles));
    session.start(&mut state, Startup::File(doc.clone()));
    let mut recent = RecentFiles::default();
    let deadline = Instant::now() + Duration::from_secs(30);
    while !matches!(session.poll(&mut state, &mut recent), Polled::Replaced(_)) {
        assert!(Instant::now() < deadline);
        std::thread::sleep(Duration::from_millis(1));
    }
    assert!(!state.is_dirty());
    let offer = session
        .recovery_offer()
        .cloned()
        .expect("the autosave is offered");
    assert_eq!(offer.recovery, recovery);
    session.recover();
    assert!(session.recovery_offer().is_none());
    while !matches!(session.poll(&mut state, &mut recent), Polled::Replaced(_)) {
        assert!(Instant::now() < deadline);
        std::thread::sleep(Duration::from_millis(1));
    }
    assert!(state.is_dirty(), "the recovered scene is not the file");
    assert_eq!(
        session.file(),
        Some(doc.as_path()),
        "the document stays the file"
    );
    let first = state.doc.scene.nodes().next().unwrap().0;
    let recovered: Transform = *state.doc.scene.node(first).unwrap().local_transform();
    assert_eq!(recovered, edited);
}

#[test]
fn a_discarded_recovery_is_removed() {
    let dir = tempfile::tempdir().unwrap();
    let untitled = dir.path().to_path_buf();
    let recovery = recovery_path(None, &untitled);
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/default_scene.gltf"),
        &recovery,
    )
    .unwrap();
    let scene = load_scene(&SceneSource::Default).unwrap().scene;
    let mut state = EditorState::new(scene);
    let mut session = Session::new(untitled, Arc::new(Triangles));
    session.start(&mut state, Startup::DefaultScene);
    assert!(session.recovery_offer().is_some(), "an untitled autosave");
    session.discard_recovery(&mut state);
    assert!(session.recovery_offer().is_none());
    assert!(!recovery.exists());
}

#[test]
fn closing_with_unsaved_changes_asks_first() {
    let mut f = Fixture::new();
    assert!(f.session.close_requested(&f.state), "nothing to lose");
    f.edit();
    assert!(!f.session.close_requested(&f.state));
    assert!(f.session.is_asking_to_close());
    // Cancel: the question goes, the next close asks again.
    f.session.cancel_close();
    assert!(!f.session.is_asking_to_close());
    assert!(!f.session.close_requested(&f.state));
    // Save from the question: closes once the save went through.
    let target = f.dir.path().join("doc.glb");
    f.session.save_as(&mut f.state, &mut f.recent, &target);
    assert!(f.session.close_after_save(&f.state));
    assert!(f.session.close_requested(&f.state));

    // Discard: closes, and leaves no autosave to offer the changes back.
    let mut f = Fixture::new();
    let target = f.dir.path().join("doc.glb");
    f.session.save_as(&mut f.state, &mut f.recent, &target);
    f.edit();
    f.session.autosave_tick(&f.state);
    f.session.flush();
    let recovery = f.session.recovery_path().unwrap().to_path_buf();
    assert!(recovery.exists());
    assert!(!f.session.close_requested(&f.state));
    f.session.close_discarding();
    assert!(!recovery.exists());
    assert!(f.session.close_requested(&f.state));
    assert!(!f.session.is_asking_to_close());
}

#[test]
fn a_save_from_the_close_question_that_fails_does_not_close() {
    let mut f = Fixture::new();
    f.edit();
    assert!(!f.session.close_requested(&f.state));
    let nowhere = f.dir.path().join("missing").join("doc.glb");
    f.session.save_as(&mut f.state, &mut f.recent, &nowhere);
    assert!(!f.session.close_after_save(&f.state));
    assert!(!f.session.close_requested(&f.state), "still asks");
}
