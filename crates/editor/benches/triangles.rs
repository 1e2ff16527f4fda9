//! Triangle work on the pick bench's 1M-triangle meshes, through the editor's own actions,
//! side by side with simple references, printed as ratios:
//!
//! - select linked over the 1.3M-triangle bumpy sphere (one part) against a breadth-first
//!   search over a hash map of welded vertices;
//! - separate by loose parts of the 2000-cylinder mesh (1M triangles, 2000 parts; target
//!   at most 1 s) against the same steps run one part after another;
//! - moving 10,000 vertices of the bumpy sphere: the CPU of one drag frame (target at most
//!   50 ms besides drawing) and of the confirm (at most 0.5 s); a refit against a rebuild
//!   of the BVH, and the pick time per ray after each.
//!
//! `cargo bench -p riss-editor --bench triangles`

#[path = "../../scene/benches/common/mod.rs"]
mod common;

use std::collections::{HashMap, VecDeque};
use std::hint::black_box;
use std::time::{Duration, Instant};

use common::{bumpy_sphere, random_rays, riss_mesh, thin_cylinders};
use criterion::Criterion;
use glam::{DVec2, Vec3};
use riss_editor::EditorState;
use riss_editor::state::{Key, Modifiers};
use riss_editor::transform_tool::ToolKind;
use riss_math::Ray;
use riss_scene::selection::{Linking, linked_triangles};
use riss_scene::topology::{loose_parts, welded_vertices_of};
use riss_scene::{Mesh, Scene};

/// The reference select linked: welded vertices in a hash map of triangle lists, then a
/// breadth-first search from the seed.
fn reference_linked(mesh: &Mesh, seed: u32) -> Vec<u32> {
    let key = |v: u32| {
        mesh.positions()[v as usize]
            .to_array()
            .map(|c| (c + 0.0).to_bits())
    };
    let mut at_vertex: HashMap<[u32; 3], Vec<u32>> = HashMap::new();
    for (t, tri) in mesh.triangles().iter().enumerate() {
        for &v in tri {
            at_vertex.entry(key(v)).or_default().push(t as u32);
        }
    }
    let mut seen = vec![false; mesh.triangle_count()];
    let mut queue = VecDeque::from([seed]);
    seen[seed as usize] = true;
    let mut out = Vec::new();
    while let Some(t) = queue.pop_front() {
        out.push(t);
        for &v in &mesh.triangles()[t as usize] {
            for &next in &at_vertex[&key(v)] {
                if !seen[next as usize] {
                    seen[next as usize] = true;
                    queue.push_back(next);
                }
            }
        }
    }
    out.sort_unstable();
    out
}

/// The reference separate: the same parts and meshes, one after another.
fn reference_separate(mesh: &Mesh) -> usize {
    loose_parts(mesh)
        .iter()
        .map(|part| mesh.subset("part", part).triangle_count())
        .sum()
}

/// Median of `runs` timings of `f`.
fn median(runs: usize, mut f: impl FnMut() -> Duration) -> Duration {
    let mut times: Vec<Duration> = (0..runs).map(|_| f()).collect();
    times.sort();
    times[runs / 2]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Mean pick time per ray (microseconds) over `rays`.
fn pick_time(scene: &Scene, rays: &[Ray]) -> f64 {
    let start = Instant::now();
    for ray in rays {
        black_box(scene.pick(ray));
    }
    start.elapsed().as_secs_f64() * 1e6 / rays.len() as f64
}

fn editor_on(mesh: Mesh) -> EditorState {
    let mut scene = Scene::new();
    let id = scene.add_mesh(mesh);
    scene
        .add_node(None, "part", riss_scene::Transform::IDENTITY, Some(id))
        .unwrap();
    let mut s = EditorState::new(scene);
    for pane in 0..4 {
        s.set_pane_size(pane, DVec2::new(800.0, 600.0));
    }
    s.snapping.enabled = false;
    let node = s.doc.scene.roots()[0];
    s.set_selection(vec![node]);
    s
}

fn main() {
    let mut criterion = Criterion::default()
        .configure_from_args()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    let mut summary = Vec::new();

    // Select linked over a 1.3M-triangle single part.
    // With vertex normals, as files have them: a drag recomputes those around it.
    let sphere = {
        let m = bumpy_sphere(1000, 651);
        let normals = riss_scene::compute_vertex_normals(&m.positions, &m.indices);
        Mesh::new("sphere", m.positions, &m.indices, Some(normals), [0.8; 4]).unwrap()
    };
    let triangles = sphere.triangle_count();
    let ours = linked_triangles(&sphere, &[0], Linking::Vertices);
    assert_eq!(ours, reference_linked(&sphere, 0), "select linked agrees");
    criterion.bench_function("select linked (1.3M sphere)", |b| {
        b.iter(|| black_box(linked_triangles(&sphere, &[0], Linking::Vertices)))
    });
    let riss_linked = median(5, || {
        let t = Instant::now();
        black_box(linked_triangles(&sphere, &[0], Linking::Vertices));
        t.elapsed()
    });
    let reference = median(3, || {
        let t = Instant::now();
        black_box(reference_linked(&sphere, 0));
        t.elapsed()
    });
    summary.push(format!(
        "select linked, {triangles} triangles: riss {:.1} ms, reference BFS {:.1} ms: {:.2}x faster",
        ms(riss_linked),
        ms(reference),
        ms(reference) / ms(riss_linked)
    ));

    // Separate by loose parts: 2000 cylinders, 1M triangles.
    let cylinders = riss_mesh("cylinders", &thin_cylinders(2000, 126, 11, 3));
    let parts = loose_parts(&cylinders).len();
    let separate = median(3, || {
        let mut s = editor_on(cylinders.clone());
        let t = Instant::now();
        assert!(s.separate_loose_parts());
        let elapsed = t.elapsed();
        assert_eq!(s.doc.selected.len(), parts);
        elapsed
    });
    let serial = median(3, || {
        let t = Instant::now();
        black_box(reference_separate(&cylinders));
        t.elapsed()
    });
    summary.push(format!(
        "separate loose parts, {} triangles into {parts} nodes: riss {:.0} ms (target <= 1000: {}), \
         serial reference {:.0} ms: {:.2}x",
        cylinders.triangle_count(),
        ms(separate),
        if ms(separate) <= 1000.0 { "met" } else { "MISSED" },
        ms(serial),
        ms(serial) / ms(separate)
    ));

    // Moving 10,000 vertices of the sphere.
    let mut s = editor_on(sphere.clone());
    s.key(Key::Tab, Modifiers::NONE, Some(0));
    let mut chosen = Vec::new();
    let mut t = 0u32;
    while welded_vertices_of(&sphere, &chosen).len() < 10_000 {
        chosen.extend(t..t + 512);
        t += 512;
    }
    let vertices = welded_vertices_of(&sphere, &chosen).len();
    s.select_triangles(&chosen);
    let frame = {
        assert!(s.begin_tool(ToolKind::Move, 0, DVec2::new(400.0, 300.0), false));
        let mut x = 0.0;
        let d = median(15, || {
            x += 1.0;
            let t = Instant::now();
            s.tool_update(DVec2::new(400.0 + x, 300.0 + x * 0.5));
            t.elapsed()
        });
        s.cancel_tool();
        d
    };
    let confirm = median(5, || {
        s.begin_tool(ToolKind::Move, 0, DVec2::new(400.0, 300.0), false);
        s.tool_update(DVec2::new(430.0, 310.0));
        let t = Instant::now();
        s.tool_confirm();
        let elapsed = t.elapsed();
        s.undo();
        elapsed
    });
    criterion.bench_function("vertex drag frame (10k of 1.3M)", |b| {
        s.begin_tool(ToolKind::Move, 0, DVec2::new(400.0, 300.0), false);
        let mut x = 0.0;
        b.iter(|| {
            x += 1.0;
            s.tool_update(DVec2::new(400.0 + x % 100.0, 300.0));
        });
        s.cancel_tool();
    });
    summary.push(format!(
        "move {vertices} vertices of {triangles} triangles: drag frame {:.1} ms (target <= 50: {}), \
         confirm {:.0} ms (target <= 500: {})",
        ms(frame),
        if ms(frame) <= 50.0 { "met" } else { "MISSED" },
        ms(confirm),
        if ms(confirm) <= 500.0 { "met" } else { "MISSED" },
    ));

    // Refit against rebuild, and the picks after each.
    let plan = sphere.plan_vertex_move(&welded_vertices_of(&sphere, &chosen));
    let moved: Vec<Vec3> = plan
        .vertices()
        .iter()
        .map(|&v| sphere.positions()[v as usize] * 1.3)
        .collect();
    let mut refitted = sphere.clone();
    let refit = median(5, || {
        let mut m = sphere.clone();
        let t = Instant::now();
        m.apply_vertex_move(&plan, &moved).unwrap();
        t.elapsed()
    });
    refitted.apply_vertex_move(&plan, &moved).unwrap();
    let mut rebuilt = refitted.clone();
    let rebuild = median(3, || {
        let mut m = refitted.clone();
        let t = Instant::now();
        m.rebuild_bvh();
        t.elapsed()
    });
    rebuilt.rebuild_bvh();
    let (refit_scene_area, rebuilt_area) = (refitted.bvh_area(), rebuilt.bvh_area());
    let (refit_scene, rebuilt_scene) = (single_scene(refitted), single_scene(rebuilt));
    let (lo, hi) = {
        let b = refit_scene.visible_world_aabb();
        (b.min, b.max)
    };
    let rays: Vec<Ray> = random_rays(lo, hi, 20_000, 7)
        .into_iter()
        .filter_map(|(o, d)| Ray::new(o, d).ok())
        .collect();
    for ray in rays.iter().take(2000) {
        let a = refit_scene.pick(ray).map(|h| (h.triangle, h.t));
        let b = rebuilt_scene.pick(ray).map(|h| (h.triangle, h.t));
        assert_eq!(a, b, "refitted and rebuilt trees give the same picks");
    }
    let refit_pick = pick_time(&refit_scene, &rays);
    let rebuilt_pick = pick_time(&rebuilt_scene, &rays);
    summary.push(format!(
        "refit {:.2} ms vs rebuild {:.0} ms ({:.0}x cheaper); surface-area measure refitted / \
         rebuilt {:.3}; pick after: refitted {:.2} us/ray, rebuilt {:.2} us/ray ({:.2}x)",
        ms(refit),
        ms(rebuild),
        ms(rebuild) / ms(refit),
        refit_scene_area / rebuilt_area,
        refit_pick,
        rebuilt_pick,
        refit_pick / rebuilt_pick
    ));

    criterion.final_summary();
    println!("\ntriangle work summary:");
    for line in summary {
        println!("  {line}");
    }
}

fn single_scene(mesh: Mesh) -> Scene {
    let mut scene = Scene::new();
    let id = scene.add_mesh(mesh);
    scene
        .add_node(None, "mesh", riss_scene::Transform::IDENTITY, Some(id))
        .unwrap();
    scene
}
