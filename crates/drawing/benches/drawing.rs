//! The three Risse (front, top, side: `make_sheet` with the three views) of the pick
//! bench's 1M-triangle meshes (the bumpy sphere, the 2000 cylinders, the 10k-node
//! hierarchy with a mesh per node) and the default scene, side by side
//! with a brute-force reference (every line against every triangle) on meshes small
//! enough for it, printed as ratios; with the peak memory per triangle of a drawing: the
//! heap it allocates at most (every allocation counted) and the resident set it adds.
//! Targets: three views of 1M triangles in under 3 s on the 2-core machine, under 500
//! bytes per triangle. (axiolid-hidden-lines, the exact peer the issue names, needs Rust
//! 1.99 in every published version; the toolchain here is 1.95.)
//!
//! `cargo bench -p riss-drawing --bench drawing`

#[path = "../../scene/benches/common/mod.rs"]
mod common;

use std::time::{Duration, Instant};

use common::{bumpy_sphere, hierarchy_scene, single_node_scene, thin_cylinders};
use criterion::Criterion;
use glam::{DVec2, DVec3};
use riss_drawing::lines::{LineOptions, extract_lines};
use riss_drawing::{DrawingView, ProjectionMethod, SheetOptions, make_sheet};
use riss_scene::Scene;

/// Every allocation of the bench counted, so that a sheet's peak is the heap it holds at
/// most, whatever ran before it: the resident set (also printed) depends on what glibc's
/// arenas kept from earlier scenes and from freed big blocks.
#[allow(unsafe_code)]
mod counting {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

    static LIVE: AtomicUsize = AtomicUsize::new(0);
    static PEAK: AtomicUsize = AtomicUsize::new(0);

    /// The system allocator, counting the bytes live and their high-water mark.
    pub struct Counting;

    fn grown(bytes: usize) {
        let now = LIVE.fetch_add(bytes, Relaxed) + bytes;
        PEAK.fetch_max(now, Relaxed);
    }

    // SAFETY: every call is passed on to the system allocator unchanged; only counters
    // are updated beside it.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            grown(layout.size());
            // SAFETY: the caller's layout, as GlobalAlloc::alloc requires.
            unsafe { System.alloc(layout) }
        }

        unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
            grown(layout.size());
            // SAFETY: as above.
            unsafe { System.alloc_zeroed(layout) }
        }

        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            LIVE.fetch_sub(layout.size(), Relaxed);
            // SAFETY: `ptr` came from this allocator with `layout`.
            unsafe { System.dealloc(ptr, layout) }
        }

        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            // Counted as the new block allocated before the old one is freed, as a move
            // would be.
            grown(new_size);
            // SAFETY: `ptr` came from this allocator with `layout`.
            let moved = unsafe { System.realloc(ptr, layout, new_size) };
            LIVE.fetch_sub(layout.size(), Relaxed);
            moved
        }
    }

    /// Starts a new high-water mark at the bytes live now; returns them.
    pub fn reset_peak() -> usize {
        let now = LIVE.load(Relaxed);
        PEAK.store(now, Relaxed);
        now
    }

    /// The high-water mark since the last [`reset_peak`].
    pub fn peak() -> usize {
        PEAK.load(Relaxed)
    }
}

#[global_allocator]
static ALLOCATOR: counting::Counting = counting::Counting;

/// A line of /proc/self/status in bytes (`VmRSS`, `VmHWM`); 0 where there is none.
fn status_bytes(field: &str) -> usize {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with(field))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<usize>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

/// The memory a sheet took at most, in bytes.
#[derive(Debug, Clone, Copy)]
struct Peaks {
    /// The heap allocated beyond what was live before.
    heap: usize,
    /// The resident set added (Linux: the high-water mark reset through
    /// /proc/self/clear_refs).
    resident: usize,
}

/// One three-view sheet: its visible length (sheet mm), time, and its memory peaks.
fn draw_three_views(scene: &Scene) -> (f64, Duration, Peaks) {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
    let before = status_bytes("VmRSS:");
    let live = counting::reset_peak();
    let start = Instant::now();
    let sheet = make_sheet(scene, &SheetOptions::default());
    let elapsed = start.elapsed();
    let peak = Peaks {
        heap: counting::peak() - live,
        resident: status_bytes("VmHWM:").saturating_sub(before),
    };
    let length = sheet
        .views
        .iter()
        .flat_map(|v| v.lines.polylines().filter(|p| p.is_visible()))
        .map(|p| {
            let points: Vec<DVec2> = p.points().collect();
            points
                .windows(2)
                .map(|w| (w[1] - w[0]).length())
                .sum::<f64>()
        })
        .sum::<f64>()
        * sheet.scale.factor();
    (length, elapsed, peak)
}

/// The reference: every line of a view against every projected triangle, split at every
/// crossing, each piece's midpoint tested against every triangle (strictly inside, nearer
/// by the same tolerance). Returns the visible length (view units).
fn brute_force_visible(scene: &Scene, view: DrawingView) -> f64 {
    let projection = view.projection(scene);
    let lines = extract_lines(scene, projection.viewer(), &LineOptions::default());
    let mut triangles = Vec::new();
    for (_, node) in scene.nodes() {
        let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
            continue;
        };
        if !node.effectively_visible() {
            continue;
        }
        let w = node.world_from_local();
        for t in 0..mesh.triangle_count() {
            triangles.push(
                mesh.triangle_vertices(t)
                    .map(|p| projection.project(w.transform_point3(p))),
            );
        }
    }
    let extent = triangles
        .iter()
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs().max_element()));
    let eps = 1e-7 * extent;
    let covers = |t: &[DVec3; 3], p: DVec3| {
        let [a, b, c] = t.map(|v| v.truncate());
        let area = (b - a).perp_dot(c - a);
        if area.abs() <= eps * (b - a).length().max((c - a).length()) {
            return false;
        }
        let q = p.truncate();
        let wa = (b - q).perp_dot(c - q) / area;
        let wb = (c - q).perp_dot(a - q) / area;
        let wc = 1.0 - wa - wb;
        wa > 1e-9 && wb > 1e-9 && wc > 1e-9 && wa * t[0].z + wb * t[1].z + wc * t[2].z < p.z - eps
    };
    let mut visible = 0.0;
    for line in &lines {
        let (a, b) = (projection.project(line.a), projection.project(line.b));
        let (a2, d2) = (a.truncate(), (b - a).truncate());
        let mut cuts = vec![0.0, 1.0];
        for t in &triangles {
            for k in 0..3 {
                let (u, v) = (t[k].truncate(), t[(k + 1) % 3].truncate());
                let e = v - u;
                let den = d2.perp_dot(e);
                if den != 0.0 {
                    let s = (u - a2).perp_dot(e) / den;
                    let r = (u - a2).perp_dot(d2) / den;
                    if s > 0.0 && s < 1.0 && (0.0..=1.0).contains(&r) {
                        cuts.push(s);
                    }
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        for pair in cuts.windows(2) {
            let mid = a + (b - a) * (0.5 * (pair[0] + pair[1]));
            if !triangles.iter().any(|t| covers(t, mid)) {
                visible += d2.length() * (pair[1] - pair[0]);
            }
        }
    }
    visible
}

/// The reference's visible length of the three views (view units).
fn brute_force_three_views(scene: &Scene) -> f64 {
    let side = match ProjectionMethod::default() {
        ProjectionMethod::FirstAngle => DrawingView::Left,
        ProjectionMethod::ThirdAngle => DrawingView::Right,
    };
    [DrawingView::Front, DrawingView::Top, side]
        .into_iter()
        .map(|v| brute_force_visible(scene, v))
        .sum()
}

fn default_scene() -> Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/default_scene.gltf"
    );
    let imported = riss_scene::import::import_file(std::path::Path::new(path)).unwrap();
    Scene::from_imported(imported).unwrap()
}

fn main() {
    let mut criterion = Criterion::default()
        .configure_from_args()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    let mut summary = Vec::new();

    // Small enough for the brute force.
    for (name, scene) in [
        ("default scene", default_scene()),
        (
            "sphere 5k",
            single_node_scene("sphere", &bumpy_sphere(64, 41)),
        ),
        (
            "20 cylinders",
            single_node_scene("cylinders", &thin_cylinders(20, 32, 11, 3)),
        ),
    ] {
        let triangles = scene.stats().instanced_triangles;
        let (ours, time, _) = draw_three_views(&scene);
        let start = Instant::now();
        let reference = brute_force_three_views(&scene);
        let brute = start.elapsed();
        let factor = make_sheet(&scene, &SheetOptions::default()).scale.factor();
        summary.push(format!(
            "{name} ({triangles} triangles): riss {:.2} ms, brute force {:.0} ms: {:.0}x faster; \
             visible length {:.3} mm, reference {:.3} mm (the reference keeps coincident \
             pieces twice and leaves outlines uncovered; the oracle tests check agreement)",
            time.as_secs_f64() * 1e3,
            brute.as_secs_f64() * 1e3,
            brute.as_secs_f64() / time.as_secs_f64(),
            ours,
            reference * factor,
        ));
        criterion.bench_function(&format!("three views, {name}"), |b| {
            b.iter(|| make_sheet(&scene, &SheetOptions::default()))
        });
    }

    // The big ones: timed runs (seconds each on 2 cores).
    for (name, scene) in [
        (
            "bumpy sphere 1.3M",
            single_node_scene("sphere", &bumpy_sphere(1000, 651)),
        ),
        (
            "2000 cylinders 1M",
            single_node_scene("cylinders", &thin_cylinders(2000, 126, 11, 3)),
        ),
        ("10k-node hierarchy 1M", hierarchy_scene(false, 7)),
    ] {
        let triangles = scene.stats().instanced_triangles;
        let (_, first, peak) = draw_three_views(&scene);
        let (_, second, _) = draw_three_views(&scene);
        let best = first.min(second);
        summary.push(format!(
            "{name} ({triangles} triangles): three views {:.0} ms (best of 2; target < 3000: {}), \
             heap peak {:.0} bytes per triangle (target < 500: {}), resident set added {:.0}",
            best.as_secs_f64() * 1e3,
            if best.as_secs_f64() < 3.0 {
                "met"
            } else {
                "MISSED"
            },
            peak.heap as f64 / triangles as f64,
            if (peak.heap as f64) < 500.0 * triangles as f64 {
                "met"
            } else {
                "MISSED"
            },
            peak.resident as f64 / triangles as f64,
        ));
    }
    criterion.final_summary();
    println!("\ndrawing summary:");
    for line in summary {
        println!("  {line}");
    }
}
