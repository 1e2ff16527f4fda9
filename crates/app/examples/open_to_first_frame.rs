//! Measures what opening a file in the editor costs, stage by stage: the background load
//! (read, parse, scene and BVHs, view edges: off the UI thread), then the mesh upload and
//! the first four-view render (on the UI thread, in the editor's first frame after the
//! load).
//!
//! `cargo run --release -p riss --example open_to_first_frame -- FILE.obj`

use std::sync::Arc;
use std::time::Instant;

use riss::draw_list::{GpuScene, Highlights, build_draw_list};
use riss::ui::gpu::ViewEdges;
use riss_editor::files::LoadJob;
use riss_editor::state::EditorState;
use riss_render::{PixelRect, Renderer, View};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args_os()
        .nth(1)
        .ok_or("usage: open_to_first_frame FILE")?;
    let loaded = LoadJob::start_preparing(path.into(), Arc::new(ViewEdges)).wait()?;
    println!(
        "background: read {:.3} s, parse {:.3} s, scene+BVH {:.3} s ({} triangles)",
        loaded.read_time.as_secs_f64(),
        loaded.parse_time.as_secs_f64(),
        loaded.build_time.as_secs_f64(),
        loaded.scene.stats().instanced_triangles
    );
    let mut renderer = Renderer::new_headless()?;
    let state = EditorState::new(loaded.scene);
    let mut edges = loaded.prepared.into_iter().collect();
    let started = Instant::now();
    let mut gpu = GpuScene::default();
    gpu.sync_with_edges(&renderer, &state.doc.scene, &mut edges)?;
    renderer.wait_idle()?;
    let upload = started.elapsed();
    let list = build_draw_list(&state.doc.scene, &gpu, &Highlights::default());
    let (width, height) = (700, 430);
    let target = renderer.create_target(width, height)?;
    let started = Instant::now();
    for pane in &state.panes {
        let view = View::new(pane.view.camera, PixelRect::full(width, height));
        renderer.render(&target, &list, std::slice::from_ref(&view))?;
    }
    renderer.wait_idle()?;
    let render = started.elapsed();
    println!(
        "UI thread: upload (buffers; edges came from the loader) {:.3} s, first render of 4 views {:.3} s on {}",
        upload.as_secs_f64(),
        render.as_secs_f64(),
        renderer
            .adapter_info()
            .map_or_else(|| "?".to_owned(), |a| a.name.clone())
    );
    Ok(())
}
