//! Helpers shared by the editor's integration tests.

use glam::DVec2;
use riss_editor::EditorState;
use riss_editor::files::{SceneSource, load_scene};

/// The editor on the embedded default scene, four 800 x 600 panes, snapping off (so that
/// drags and picks land where the test puts them).
pub fn editor_on_default_scene() -> EditorState {
    let scene = load_scene(&SceneSource::Default).unwrap().scene;
    let mut s = EditorState::new(scene);
    for pane in 0..4 {
        s.set_pane_size(pane, DVec2::new(800.0, 600.0));
    }
    s.snapping.enabled = false;
    s
}
