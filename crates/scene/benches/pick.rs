//! Picking speed, side by side on the same rays and meshes:
//!
//! - riss `Scene::pick` (the mesh in one node with the identity transform, or a
//!   hierarchy of 10k nodes);
//! - raw obvhs: a CwBvh built by obvhs's own `build_cwbvh_from_tris` with the build
//!   settings riss uses, traversed with `ray_traverse` and obvhs's f32 `Triangle::intersect`;
//! - parry3d's `TriMesh` ray cast (`cast_local_ray_and_get_normal`, solid = false: the
//!   surface hit with its triangle, as riss reports it);
//! - tinybvh (tinybvh-rs): its binned SAH build, leaves split to 4 triangles, converted to
//!   the 8-wide BVH8_CPU layout and traversed with its AVX2 `Intersect`. The C++ side is
//!   always built with `-march=native`; the Rust side exposes that traversal only when
//!   built with AVX2, so the row needs `RUSTFLAGS="-C target-cpu=native"` (without it the
//!   summary says it was not measured);
//! - the lecture's method: every triangle tested with `riss_math::ray_triangle_chapter`
//!   (plane + barycentric), on only the first 20 rays because it is slow.
//!
//! Each mesh is measured on random rays (from a sphere around the mesh to points in its
//! box) and, except the cylinders, again on a pane full of coherent pick rays (a 100 x 100
//! perspective camera looking at the mesh; rows named `MESH-pane`), without the chapter
//! loop and the diagnostic rows.
//!
//! Criterion measures each method on each mesh; afterwards the benchmark times the same
//! rays again with its own loop (short chunks of rays, each run by every method in turn a
//! few times; the fastest run of each chunk counts, since load from other processes only
//! ever adds time) and prints a table with time per ray and the ratios the targets are
//! stated in. Diagnostic rows (summary only) split riss's cost: obvhs's traversal with
//! riss's f64 watertight test, obvhs with more reinsertion (riss's former setting), obvhs
//! with pre-splitting. The ratios, with the mesh each belongs to, its target and whether
//! it is met, are also written to `target/bench/pick-summary.json` (under
//! `CARGO_TARGET_DIR` when set) for scripts.
//!
//! Run: `RUSTFLAGS="-C target-cpu=native" cargo bench -p riss-scene --bench pick` (the
//! tinybvh row needs the flag; everything else runs without it). `RISS_BENCH_ONLY=bunny,sphere` limits
//! the meshes (names: sphere, cylinders, hierarchy, bunny); `RISS_BUNNY=PATH` points at the
//! bunny elsewhere; `RISS_BENCH_DIAGONAL_EVERY=N` makes every N-th cylinder diagonal (3 by
//! default, 0 for none); `-- 'nothing^'` (a filter no criterion benchmark matches) runs
//! only the summary loop.

mod common;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use common::{
    TriMesh, bumpy_sphere, flatten, hierarchy_scene, pane_rays, random_rays, read_obj_minimal,
    single_node_scene, thin_cylinders,
};
use criterion::{Criterion, SamplingMode, Throughput};
use glam::{DVec3, Vec3A};
use obvhs::{
    BvhBuildParams,
    cwbvh::{CwBvh, builder::build_cwbvh_from_tris},
    ploc::{PlocSearchDistance, SortPrecision},
    ray::{Ray as BvhRay, RayHit},
    triangle::Triangle,
};
use parry3d::query::RayCast;
use riss_math::{Ray, WatertightRay, ray_triangle_chapter};
use riss_scene::Scene;
use std::hint::black_box;

/// The reinsertion batch ratio riss's `Mesh` builds with (crates/scene/src/bvh.rs).
const RISS_REINSERTION: f32 = 0.05;
/// Rays per batch for the BVH methods.
const RAYS: usize = 10_000;
/// Rays for the every-triangle loop (the first ones of the same batch).
const CHAPTER_RAYS: usize = 20;
/// Rays of the every-triangle loop in its criterion benchmark.
const CRITERION_CHAPTER_RAYS: usize = 5;
/// Seed of the ray generator (each mesh gets its own stream from it).
const SEED: u64 = 0x5EED_2024;
/// Rays per interleaved chunk of the summary loop.
const CHUNK: usize = 500;
/// Repetitions of the summary loop (the median is reported).
const REPS: usize = 4;
const CHAPTER_REPS: usize = 3;

/// Pane size (pixels on each side) of the coherent ray set: RAYS rays.
const PANE_SIDE: usize = 100;

/// One ray in the four forms the libraries take.
struct Rays {
    /// `"random"` or `"pane"` (coherent rays of a camera).
    kind: &'static str,
    riss: Vec<Ray>,
    obvhs: Vec<BvhRay>,
    parry: Vec<parry3d::query::Ray>,
    tinybvh: Vec<RoomyRay>,
}

/// A tinybvh ray with room behind it. tinybvh-rs 0.1.0-beta.3 declares `Ray` as 64 bytes,
/// but the tinybvh 1.6.8 it bundles has a 128-byte `Ray` (64-byte aligned, with 64 bytes
/// of user data in its hit record): its `Ray::new`, which returns the C++ struct by
/// value, overwrites the caller's stack (the bench crashed). So rays are made here, the
/// way tinybvh's constructor makes them (unit direction, "safe" reciprocal, mask 0xFFFF,
/// t = 1e30), and every ray handed to C++ has the 128 bytes it expects.
#[repr(C, align(64))]
#[derive(Clone, Copy)]
struct RoomyRay {
    ray: tinybvh_rs::Ray,
    room: [u8; 64],
}

impl RoomyRay {
    fn new(origin: DVec3, direction: DVec3) -> Self {
        let d = direction.normalize().as_vec3().to_array();
        let reciprocal = |x: f32| {
            if x.abs() > 1e-12 {
                1.0 / x
            } else if x >= 0.0 {
                tinybvh_rs::INFINITE
            } else {
                -tinybvh_rs::INFINITE
            }
        };
        Self {
            ray: tinybvh_rs::Ray {
                origin: origin.as_vec3().to_array(),
                padding_0: 0xFFFF,
                dir: d,
                padding_1: 0,
                r_d: d.map(reciprocal),
                padding_2: 0,
                hit: tinybvh_rs::Intersection {
                    t: tinybvh_rs::INFINITE,
                    ..Default::default()
                },
            },
            room: [0; 64],
        }
    }
}

impl Rays {
    fn new(kind: &'static str, rays: &[(DVec3, DVec3)]) -> Self {
        let f = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32];
        Self {
            kind,
            tinybvh: rays.iter().map(|&(o, d)| RoomyRay::new(o, d)).collect(),
            riss: rays
                .iter()
                .map(|&(o, d)| Ray::new(o, d).expect("finite ray"))
                .collect(),
            obvhs: rays
                .iter()
                .map(|&(o, d)| {
                    BvhRay::new(Vec3A::from(f(o)), Vec3A::from(f(d)), 0.0, f32::INFINITY)
                })
                .collect(),
            parry: rays
                .iter()
                .map(|&(o, d)| {
                    parry3d::query::Ray::new(
                        parry3d::math::Vector::from(f(o)),
                        parry3d::math::Vector::from(f(d)),
                    )
                })
                .collect(),
        }
    }
}

/// obvhs's CwBvh over the mesh's triangles, built with the settings riss's `Mesh` uses
/// (PLOC with the minimum search distance, reinsertion ratio 0.05, up to 3 triangles a
/// leaf), so that the comparison measures traversal and triangle test, not build quality.
struct ObvhsMesh {
    triangles: Vec<Triangle>,
    bvh: CwBvh,
}

impl ObvhsMesh {
    fn new(mesh: &TriMesh) -> Self {
        Self::with_params(mesh, RISS_REINSERTION, false)
    }

    /// Other build settings, for the diagnostic rows: more reinsertion, or obvhs's
    /// triangle pre-splitting (several boxes for one long triangle).
    fn with_params(mesh: &TriMesh, reinsertion_batch_ratio: f32, pre_split: bool) -> Self {
        let triangles: Vec<Triangle> = mesh
            .triangles()
            .map(|[a, b, c]| Triangle {
                v0: a.into(),
                v1: b.into(),
                v2: c.into(),
            })
            .collect();
        let params = BvhBuildParams {
            pre_split,
            ploc_search_distance: PlocSearchDistance::Minimum,
            search_depth_threshold: 1,
            reinsertion_batch_ratio,
            post_collapse_reinsertion_batch_ratio_multiplier: 0.0,
            sort_precision: SortPrecision::U64,
            max_prims_per_leaf: 3,
            collapse_traversal_cost: 1.0,
        };
        let bvh = build_cwbvh_from_tris(&triangles, params, &mut Duration::default());
        Self { triangles, bvh }
    }

    fn pick(&self, ray: &BvhRay) -> Option<f64> {
        let mut hit = RayHit::none();
        let found = self.bvh.ray_traverse(*ray, &mut hit, |ray, slot| {
            self.triangles[self.bvh.primitive_indices[slot] as usize].intersect(ray)
        });
        found.then_some(hit.t as f64)
    }

    /// Triangle tests (leaf callbacks) for this ray.
    fn tests(&self, ray: &BvhRay) -> usize {
        let mut count = 0;
        self.bvh
            .ray_traverse(*ray, &mut RayHit::none(), |ray, slot| {
                count += 1;
                self.triangles[self.bvh.primitive_indices[slot] as usize].intersect(ray)
            });
        count
    }

    /// Diagnostic: obvhs's traversal with riss's f64 watertight triangle test (what riss
    /// does per mesh, without the scene around it).
    fn pick_watertight(&self, ray: &Ray, f32_ray: &BvhRay, mesh: &TriMesh) -> Option<f64> {
        let watertight = WatertightRay::new(ray);
        let mut hit = RayHit::none();
        let mut best = f64::INFINITY;
        self.bvh.ray_traverse(*f32_ray, &mut hit, |_, slot| {
            let t = self.bvh.primitive_indices[slot] as usize;
            let [a, b, c] =
                [0, 1, 2].map(|k| mesh.positions[mesh.indices[3 * t + k] as usize].as_dvec3());
            if let Some(h) = watertight.intersect(a, b, c, best) {
                best = h.t;
            }
            if best.is_finite() {
                (best as f32).next_up()
            } else {
                f32::INFINITY
            }
        });
        best.is_finite().then_some(best)
    }
}

/// tinybvh's BVH8_CPU over the mesh's triangles (it keeps its own copy of them): the
/// fastest CPU traversal the speed issue names as a peer.
#[cfg(target_feature = "avx2")]
struct TinyBvh {
    bvh: tinybvh_rs::bvh8_cpu::BVH,
}

#[cfg(target_feature = "avx2")]
impl TinyBvh {
    /// tinybvh's default build (binned SAH), leaves split to at most 4 triangles as
    /// BVH8_CPU requires, then the conversion through its 8-wide MBVH.
    fn build(mesh: &TriMesh, notes: &mut Vec<String>) -> Option<Self> {
        timed("tinybvh BVH8_CPU", notes, || {
            let vertices: Vec<[f32; 4]> = mesh
                .triangles()
                .flat_map(|corners| corners.map(|v| [v.x, v.y, v.z, 0.0]))
                .collect();
            let mut wald = tinybvh_rs::bvh::BVH::new(vertices.as_slice().into()).ok()?;
            wald.split_leaves(4);
            let wide = tinybvh_rs::mbvh::BVH::new(&wald);
            let bvh = tinybvh_rs::bvh8_cpu::BVH::new(&wide).ok()?;
            Some(Self { bvh })
        })
    }

    fn pick(&self, ray: &RoomyRay) -> Option<f64> {
        use tinybvh_rs::Intersector;
        let mut ray = *ray;
        self.bvh.intersect(&mut ray.ray);
        (ray.ray.hit.t < tinybvh_rs::INFINITE).then_some(f64::from(ray.ray.hit.t))
    }
}

/// Without AVX2 in the Rust build, tinybvh-rs does not expose BVH8_CPU's traversal: the
/// peer is not measured, and the summary says why.
#[cfg(not(target_feature = "avx2"))]
enum TinyBvh {}

#[cfg(not(target_feature = "avx2"))]
impl TinyBvh {
    fn build(_mesh: &TriMesh, notes: &mut Vec<String>) -> Option<Self> {
        notes.push(
            "tinybvh: not measured (its BVH8_CPU traversal needs AVX2 on the Rust side: \
             RUSTFLAGS=\"-C target-cpu=native\")"
                .to_string(),
        );
        None
    }

    fn pick(&self, _ray: &RoomyRay) -> Option<f64> {
        match *self {}
    }
}

fn parry_mesh(mesh: &TriMesh) -> parry3d::shape::TriMesh {
    let vertices = mesh
        .positions
        .iter()
        .map(|p| parry3d::math::Vector::from(p.to_array()))
        .collect();
    let indices = mesh
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    parry3d::shape::TriMesh::new(vertices, indices).expect("valid parry mesh")
}

fn parry_pick(mesh: &parry3d::shape::TriMesh, ray: &parry3d::query::Ray) -> Option<f64> {
    mesh.cast_local_ray_and_get_normal(ray, f32::MAX, false)
        .map(|hit| hit.time_of_impact as f64)
}

/// The lecture's loop: every triangle, plane + barycentric, keep the nearest.
fn chapter_pick(mesh: &TriMesh, ray: &Ray) -> Option<f64> {
    let mut best: Option<f64> = None;
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize].as_dvec3());
        if let Some(hit) = ray_triangle_chapter(ray, a, b, c)
            && best.is_none_or(|b| hit.t < b)
        {
            best = Some(hit.t);
        }
    }
    best
}

fn riss_pick(scene: &Scene, ray: &Ray) -> Option<f64> {
    scene.pick(ray).map(|hit| hit.t)
}

/// Runs a method over the first `count` rays; returns (hits, sum of t) so that nothing is
/// optimised away and the methods can be checked against each other.
fn run_batch(count: usize, pick: &dyn Fn(usize) -> Option<f64>) -> (usize, f64) {
    run_range(0..count, pick)
}

/// Runs a method over the rays in `range`.
fn run_range(range: std::ops::Range<usize>, pick: &dyn Fn(usize) -> Option<f64>) -> (usize, f64) {
    let mut hits = 0;
    let mut sum = 0.0;
    for i in range {
        if let Some(t) = pick(black_box(i)) {
            hits += 1;
            sum += t;
        }
    }
    (hits, sum)
}

/// One method on one mesh.
struct Method<'a> {
    name: &'static str,
    rays: usize,
    pick: Box<dyn Fn(usize) -> Option<f64> + 'a>,
}

/// Seconds per ray of each method. The rays are cut into chunks of [`CHUNK`] rays (one
/// ray for the slow methods); the methods take turns on each chunk, each running it
/// `reps` times back to back (`chapter_reps` for the slow ones; after the first run its
/// data are in cache, as in criterion's loop), and per method and chunk the fastest and
/// the median run are summed over the chunks. Load from other processes on the shared
/// machine only ever adds time and comes in bursts; short runs in turn let the fastest
/// one dodge it, and every method sees the same rays at nearly the same time.
fn times_per_ray(methods: &[&Method<'_>], reps: usize, chapter_reps: usize) -> Vec<Timing> {
    let slow = |m: &Method<'_>| m.rays <= CHAPTER_RAYS;
    let fast_methods: Vec<&Method<'_>> = methods.iter().copied().filter(|m| !slow(m)).collect();
    let slow_methods: Vec<&Method<'_>> = methods.iter().copied().filter(|m| slow(m)).collect();
    let mut fast = interleaved(&fast_methods, CHUNK, reps).into_iter();
    let mut slow_times = interleaved(&slow_methods, 1, chapter_reps).into_iter();
    methods
        .iter()
        .map(|m| {
            if slow(m) {
                slow_times.next()
            } else {
                fast.next()
            }
            .expect("one timing per method")
        })
        .collect()
}

/// The chunked, interleaved timing of [`times_per_ray`] for methods with equal ray counts.
fn interleaved(methods: &[&Method<'_>], chunk: usize, reps: usize) -> Vec<Timing> {
    let rays = methods.first().map_or(0, |m| m.rays);
    let mut totals = vec![(0.0f64, 0.0f64); methods.len()];
    for start in (0..rays).step_by(chunk) {
        let range = start..(start + chunk).min(rays);
        let mut samples: Vec<Vec<f64>> = vec![Vec::with_capacity(reps); methods.len()];
        for (method, samples) in methods.iter().zip(&mut samples) {
            for _ in 0..reps {
                let clock = Instant::now();
                black_box(run_range(range.clone(), &method.pick));
                samples.push(clock.elapsed().as_secs_f64());
            }
        }
        for (total, mut times) in totals.iter_mut().zip(samples) {
            times.sort_by(f64::total_cmp);
            total.0 += times[0];
            total.1 += times[times.len() / 2];
        }
    }
    totals
        .into_iter()
        .map(|(min, median)| Timing {
            min: min / rays as f64,
            median: median / rays as f64,
        })
        .collect()
}

/// Seconds per ray: the sum of the fastest runs (used for the ratios) and of the medians.
#[derive(Debug, Clone, Copy)]
struct Timing {
    min: f64,
    median: f64,
}

/// How many rays two methods disagree on (hit vs miss, or t differing by more than
/// `tolerance`).
fn disagreements(a: &Method<'_>, b: &Method<'_>, count: usize, tolerance: f64) -> usize {
    (0..count)
        .filter(|&i| match ((a.pick)(i), (b.pick)(i)) {
            (None, None) => false,
            (Some(x), Some(y)) => (x - y).abs() > tolerance,
            _ => true,
        })
        .count()
}

/// The figures of one mesh for the summary.
struct MeshReport {
    /// The mesh (`sphere`, `cylinders`, `hierarchy`, `bunny`).
    mesh: &'static str,
    /// The ray set: `random` or `pane`.
    rays: &'static str,
    /// The row name: the mesh, with `-pane` for the coherent rays.
    name: String,
    triangles: usize,
    /// (method name, seconds per ray).
    times: Vec<(&'static str, Timing)>,
    notes: Vec<String>,
}

impl MeshReport {
    fn time(&self, method: &str) -> Option<f64> {
        self.times
            .iter()
            .find(|(n, _)| *n == method)
            .map(|&(_, t)| t.min)
    }
}

/// Benchmarks the methods on one mesh: a criterion group (on the first `criterion_rays`
/// rays), then the summary loop over the methods and the diagnostic rows together.
fn bench_mesh(
    criterion: &mut Criterion,
    mesh: &'static str,
    rays_kind: &'static str,
    triangles: usize,
    methods: &[Method<'_>],
    diagnostics: &[Method<'_>],
    notes: Vec<String>,
    criterion_rays: usize,
) -> MeshReport {
    let name = if rays_kind == "random" {
        mesh.to_string()
    } else {
        format!("{mesh}-{rays_kind}")
    };
    let mut group = criterion.benchmark_group(format!("pick/{name}"));
    for method in methods {
        // The every-triangle loop gets only a few rays in criterion (the summary has 20).
        let rays = if method.rays <= CHAPTER_RAYS {
            method.rays.min(CRITERION_CHAPTER_RAYS)
        } else {
            method.rays.min(criterion_rays)
        };
        group.throughput(Throughput::Elements(rays as u64));
        if method.rays <= CHAPTER_RAYS {
            group.sampling_mode(SamplingMode::Flat);
            group.sample_size(10);
            group.warm_up_time(Duration::from_millis(100));
            group.measurement_time(Duration::from_secs(1));
        }
        group.bench_function(method.name, |b| b.iter(|| run_batch(rays, &method.pick)));
    }
    group.finish();
    let all: Vec<&Method<'_>> = methods.iter().chain(diagnostics).collect();
    let times = all
        .iter()
        .map(|m| m.name)
        .zip(times_per_ray(&all, REPS, CHAPTER_REPS))
        .collect();
    MeshReport {
        mesh,
        rays: rays_kind,
        name,
        triangles,
        times,
        notes,
    }
}

fn timed<T>(what: &str, notes: &mut Vec<String>, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let value = f();
    notes.push(format!(
        "build {what}: {:.2} s",
        start.elapsed().as_secs_f64()
    ));
    value
}

/// The peers every ray set runs on one mesh: riss (`scene`), obvhs, parry3d and, when
/// built, tinybvh; riss first (the agreement check compares every other row with it).
fn peer_methods<'a>(
    scene: &'a Scene,
    obvhs: &'a ObvhsMesh,
    parry: &'a parry3d::shape::TriMesh,
    tiny: Option<&'a TinyBvh>,
    rays: &'a Rays,
) -> Vec<Method<'a>> {
    let mut methods = vec![
        Method {
            name: "riss",
            rays: RAYS,
            pick: Box::new(move |i| riss_pick(scene, &rays.riss[i])),
        },
        Method {
            name: "obvhs",
            rays: RAYS,
            pick: Box::new(move |i| obvhs.pick(&rays.obvhs[i])),
        },
        Method {
            name: "parry3d",
            rays: RAYS,
            pick: Box::new(move |i| parry_pick(parry, &rays.parry[i])),
        },
    ];
    if let Some(tiny) = tiny {
        methods.push(Method {
            name: "tinybvh",
            rays: RAYS,
            pick: Box::new(move |i| tiny.pick(&rays.tinybvh[i])),
        });
    }
    methods
}

/// The ray sets of a mesh: random rays, and with `pane` also a camera's coherent rays.
fn ray_sets(mesh: &TriMesh, seed: u64, pane: bool) -> Vec<Rays> {
    let (min, max) = mesh.bounds();
    let mut sets = vec![Rays::new("random", &random_rays(min, max, RAYS, seed))];
    if pane {
        let from = DVec3::new(1.0, -0.8, 0.6);
        sets.push(Rays::new(
            "pane",
            &pane_rays(min, max, from, PANE_SIDE, PANE_SIDE),
        ));
    }
    sets
}

/// The standard comparison on one mesh: riss in one node, obvhs, parry, tinybvh and the
/// chapter loop on random rays (with the diagnostic rows), then with `pane` the peers
/// again on coherent rays.
#[allow(clippy::too_many_arguments)]
fn bench_single(
    criterion: &mut Criterion,
    name: &'static str,
    mesh: &TriMesh,
    seed: u64,
    pre_split: bool,
    criterion_rays: usize,
    pane: bool,
) -> Vec<MeshReport> {
    let mut notes = Vec::new();
    let scene = timed("riss scene (BVH)", &mut notes, || {
        single_node_scene(name, mesh)
    });
    let obvhs = timed("obvhs CwBvh", &mut notes, || ObvhsMesh::new(mesh));
    let parry = timed("parry3d TriMesh", &mut notes, || parry_mesh(mesh));
    let tiny = TinyBvh::build(mesh, &mut notes);
    let (min, max) = mesh.bounds();
    let mut reports = Vec::new();
    for rays in ray_sets(mesh, seed, pane) {
        let mut notes = if rays.kind == "random" {
            std::mem::take(&mut notes)
        } else {
            Vec::new()
        };
        let mut methods = peer_methods(&scene, &obvhs, &parry, tiny.as_ref(), &rays);
        // Declared before the rows that borrow them.
        let variants;
        let mut diagnostics = Vec::new();
        if rays.kind == "random" {
            methods.push(Method {
                name: "chapter",
                rays: CHAPTER_RAYS,
                pick: Box::new(|i| chapter_pick(mesh, &rays.riss[i])),
            });
            variants = build_variants(&obvhs, &rays, mesh, pre_split, &mut notes);
            diagnostics = diagnostic_methods(&obvhs, &variants, &rays, mesh);
        }
        check_agreement(&methods, &mut notes, (max - min).length());
        reports.push(bench_mesh(
            criterion,
            name,
            rays.kind,
            mesh.triangle_count(),
            &methods,
            &diagnostics,
            notes,
            criterion_rays,
        ));
    }
    reports
}

/// BVH variants for the summary-only rows: obvhs with more reinsertion (0.25, riss's
/// setting before commit 6b38944, which cost 0.85 s per million triangles at load) and,
/// with `pre_split`,
/// obvhs with its triangle pre-splitting. Notes their build time and the mean number of
/// triangle tests per ray.
fn build_variants(
    obvhs: &ObvhsMesh,
    rays: &Rays,
    mesh: &TriMesh,
    pre_split: bool,
    notes: &mut Vec<String>,
) -> Vec<(&'static str, ObvhsMesh)> {
    let mut variants = vec![("obvhs-reins0.25", 0.25, false)];
    if pre_split {
        variants.push(("obvhs-presplit", RISS_REINSERTION, true));
    }
    let built: Vec<(&'static str, ObvhsMesh)> = variants
        .into_iter()
        .map(|(name, ratio, split)| {
            (
                name,
                timed(name, notes, || ObvhsMesh::with_params(mesh, ratio, split)),
            )
        })
        .collect();
    let mean_tests = |bvh: &ObvhsMesh| {
        rays.obvhs.iter().map(|r| bvh.tests(r)).sum::<usize>() as f64 / RAYS as f64
    };
    notes.push(format!(
        "triangle tests per ray (obvhs, riss's build settings): {:.1}",
        mean_tests(obvhs)
    ));
    for (name, bvh) in &built {
        notes.push(format!(
            "triangle tests per ray ({name}): {:.1}",
            mean_tests(bvh)
        ));
    }
    built
}

/// The summary-only rows: obvhs's traversal with riss's f64 watertight test, and the
/// variants of [`build_variants`].
fn diagnostic_methods<'a>(
    obvhs: &'a ObvhsMesh,
    variants: &'a [(&'static str, ObvhsMesh)],
    rays: &'a Rays,
    mesh: &'a TriMesh,
) -> Vec<Method<'a>> {
    let mut methods = vec![Method {
        name: "obvhs+f64wt",
        rays: RAYS,
        pick: Box::new(move |i| obvhs.pick_watertight(&rays.riss[i], &rays.obvhs[i], mesh)),
    }];
    for (name, bvh) in variants {
        methods.push(Method {
            name,
            rays: RAYS,
            pick: Box::new(move |i| bvh.pick(&rays.obvhs[i])),
        });
    }
    methods
}

fn check_agreement(methods: &[Method<'_>], notes: &mut Vec<String>, size: f64) {
    let tolerance = 1e-4 * size;
    let riss = &methods[0];
    let hits = run_batch(riss.rays, &riss.pick).0;
    notes.push(format!("riss hits {hits} of {} rays", riss.rays));
    for other in &methods[1..] {
        let count = other.rays.min(riss.rays);
        let differ = disagreements(riss, other, count, tolerance);
        notes.push(format!(
            "{} disagrees with riss on {differ} of {count} rays (|dt| > {tolerance:.1e})",
            other.name
        ));
    }
}

/// The hierarchy: riss on 10k nodes (shared meshes and not), riss on the same triangles
/// flattened into one node, and the peers on the flattened mesh; on random rays (with the
/// chapter loop and the diagnostic rows) and on a pane's coherent rays.
fn bench_hierarchy(criterion: &mut Criterion, seed: u64) -> Vec<MeshReport> {
    let mut notes = Vec::new();
    let shared = timed("riss hierarchy, 16 shared meshes", &mut notes, || {
        hierarchy_scene(true, 7)
    });
    let unshared = timed("riss hierarchy, 10k meshes", &mut notes, || {
        hierarchy_scene(false, 7)
    });
    let flat = flatten(&shared);
    let flat_scene = timed("riss flattened (one BVH)", &mut notes, || {
        single_node_scene("flat", &flat)
    });
    let obvhs = timed("obvhs CwBvh (flattened)", &mut notes, || {
        ObvhsMesh::new(&flat)
    });
    let parry = timed("parry3d TriMesh (flattened)", &mut notes, || {
        parry_mesh(&flat)
    });
    let tiny = TinyBvh::build(&flat, &mut notes);
    let stats = shared.stats();
    notes.push(format!(
        "nodes {}, meshes {} / {}, triangles {}",
        stats.nodes,
        stats.meshes,
        unshared.stats().meshes,
        stats.instanced_triangles
    ));
    let (min, max) = flat.bounds();
    let mut reports = Vec::new();
    for rays in ray_sets(&flat, seed, true) {
        let mut notes = if rays.kind == "random" {
            std::mem::take(&mut notes)
        } else {
            Vec::new()
        };
        let mut methods = vec![
            Method {
                name: "riss-hier-shared",
                rays: RAYS,
                pick: Box::new(|i| riss_pick(&shared, &rays.riss[i])),
            },
            Method {
                name: "riss-hier-unshared",
                rays: RAYS,
                pick: Box::new(|i| riss_pick(&unshared, &rays.riss[i])),
            },
        ];
        methods.extend(peer_methods(
            &flat_scene,
            &obvhs,
            &parry,
            tiny.as_ref(),
            &rays,
        ));
        // Declared before the rows that borrow them.
        let variants;
        let mut diagnostics = Vec::new();
        if rays.kind == "random" {
            methods.push(Method {
                name: "chapter",
                rays: CHAPTER_RAYS,
                pick: Box::new(|i| chapter_pick(&flat, &rays.riss[i])),
            });
            variants = build_variants(&obvhs, &rays, &flat, false, &mut notes);
            diagnostics = diagnostic_methods(&obvhs, &variants, &rays, &flat);
        }
        check_agreement(&methods, &mut notes, (max - min).length());
        reports.push(bench_mesh(
            criterion,
            "hierarchy",
            rays.kind,
            flat.triangle_count(),
            &methods,
            &diagnostics,
            notes,
            RAYS,
        ));
    }
    reports
}

fn bunny_path() -> PathBuf {
    std::env::var_os("RISS_BUNNY")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../../../shared/data/meshes/stanford-bunny.obj")
        })
}

fn wanted(name: &str) -> bool {
    match std::env::var("RISS_BENCH_ONLY") {
        Ok(list) => list.split(',').any(|w| w.trim() == name),
        Err(_) => true,
    }
}

fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a? / b?)
}

fn verdict(ok: bool) -> &'static str {
    if ok { "met" } else { "MISSED" }
}

fn print_summary(reports: &[MeshReport]) {
    println!();
    println!(
        "==== pick benchmark summary (own timing loop: {RAYS} rays in chunks of {CHUNK}; the methods \
         take turns, each running a chunk {REPS} times back to back; fastest run per chunk summed, \
         median in brackets; chapter: first {CHAPTER_RAYS} rays, one at a time, {CHAPTER_REPS} runs) ===="
    );
    for r in reports {
        println!("-- {} ({} triangles)", r.name, r.triangles);
        for note in &r.notes {
            println!("   {note}");
        }
        for (name, t) in &r.times {
            println!(
                "   {name:<20} {:>12.3} us/ray  [{:.3}]",
                t.min * 1e6,
                t.median * 1e6
            );
        }
    }
    println!();
    println!(
        "{:<15} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "mesh",
        "tris",
        "riss us",
        "obvhs us",
        "parry us",
        "tiny us",
        "chap ms",
        "riss/obvhs",
        "riss/parry",
        "riss/tiny",
        "chap/riss",
        "hier/flat"
    );
    for r in reports {
        let riss = r.time("riss");
        let hier = r.time("riss-hier-shared");
        let hier_unshared = r.time("riss-hier-unshared");
        let fmt = |v: Option<f64>, scale: f64, digits: usize| {
            v.map_or("-".to_string(), |v| format!("{:.*}", digits, v * scale))
        };
        let hier_flat = match (ratio(hier, riss), ratio(hier_unshared, riss)) {
            (Some(a), Some(b)) => format!("{a:.2}/{b:.2}"),
            _ => "-".to_string(),
        };
        println!(
            "{:<15} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10} {:>10} {:>10} {:>10} {:>10}",
            r.name,
            r.triangles,
            fmt(riss, 1e6, 3),
            fmt(r.time("obvhs"), 1e6, 3),
            fmt(r.time("parry3d"), 1e6, 3),
            fmt(r.time("tinybvh"), 1e6, 3),
            fmt(r.time("chapter"), 1e3, 2),
            fmt(ratio(riss, r.time("obvhs")), 1.0, 3),
            fmt(ratio(riss, r.time("parry3d")), 1.0, 3),
            fmt(ratio(riss, r.time("tinybvh")), 1.0, 3),
            fmt(ratio(r.time("chapter"), riss), 1.0, 0),
            hier_flat,
        );
    }
    println!();
    println!("targets:");
    for r in reports {
        let riss = r.time("riss");
        if let Some(x) = ratio(riss, r.time("obvhs")) {
            println!(
                "   {:<15} riss/obvhs  {x:.3} <= 1.05: {}",
                r.name,
                verdict(x <= 1.05)
            );
        }
        if let Some(x) = ratio(riss, r.time("tinybvh"))
            && r.mesh != "cylinders"
        {
            println!(
                "   {:<15} riss/tinybvh {x:.3} <= 1.5: {}",
                r.name,
                verdict(x <= 1.5)
            );
        }
        if let Some(x) = ratio(riss, r.time("parry3d")) {
            println!(
                "   {:<15} riss/parry  {x:.3} < 1: {}",
                r.name,
                verdict(x < 1.0)
            );
        }
        if let Some(x) = ratio(r.time("riss-hier-shared"), r.time("parry3d")) {
            println!(
                "   {:<15} riss-hier-shared/parry(flattened) {x:.3} < 1: {}",
                r.name,
                verdict(x < 1.0)
            );
        }
        if let Some(x) = ratio(r.time("chapter"), riss)
            && r.triangles >= 1_000_000
        {
            println!(
                "   {:<15} chapter/riss {x:.0} >= 10000: {}",
                r.name,
                verdict(x >= 10_000.0)
            );
        }
        for h in ["riss-hier-shared", "riss-hier-unshared"] {
            if let Some(x) = ratio(r.time(h), riss) {
                println!(
                    "   {:<15} {h}/flattened {x:.2} <= 1.15: {}",
                    r.name,
                    verdict(x <= 1.15)
                );
            }
        }
    }
}

/// The ratios of the summary with the mesh each belongs to and its target, for scripts:
/// `target/bench/pick-summary.json` (in the target folder the bench was built in).
fn write_summary_json(reports: &[MeshReport]) -> std::io::Result<PathBuf> {
    use serde_json::{Value, json};
    let target = |value: Option<f64>, limit: f64, at_most: bool| -> Value {
        match value {
            None => Value::Null,
            Some(v) => json!({
                "value": v,
                "target": limit,
                "comparison": if at_most { "at most" } else { "at least" },
                "met": if at_most { v <= limit } else { v >= limit },
            }),
        }
    };
    let meshes: Vec<Value> = reports
        .iter()
        .map(|r| {
            let riss = r.time("riss");
            let times: serde_json::Map<String, Value> = r
                .times
                .iter()
                .map(|(name, t)| {
                    (
                        (*name).to_owned(),
                        json!({ "us_per_ray": t.min * 1e6, "median_us_per_ray": t.median * 1e6 }),
                    )
                })
                .collect();
            let flattened = r.mesh == "hierarchy";
            json!({
                "mesh": r.mesh,
                "rays": r.rays,
                "triangles": r.triangles,
                "times": times,
                "ratios": {
                    "riss_over_obvhs": target(ratio(riss, r.time("obvhs")), 1.05, true),
                    "riss_over_parry3d": target(ratio(riss, r.time("parry3d")), 1.0, true),
                    // The tinybvh target is on the sphere, hierarchy and bunny;
                    // null when the peer was not built (no AVX2 in the Rust build).
                    "riss_over_tinybvh": if r.mesh == "cylinders" {
                        ratio(riss, r.time("tinybvh")).map_or(Value::Null, |v| json!({ "value": v }))
                    } else {
                        target(ratio(riss, r.time("tinybvh")), 1.5, true)
                    },
                    // The target for the chapter loop is on the sliver cylinders.
                    "chapter_over_riss": if r.mesh == "cylinders" {
                        target(ratio(r.time("chapter"), riss), 10_000.0, false)
                    } else {
                        ratio(r.time("chapter"), riss).map_or(Value::Null, |v| json!({ "value": v }))
                    },
                    "hierarchy_unshared_over_flattened": if flattened {
                        target(ratio(r.time("riss-hier-unshared"), riss), 1.15, true)
                    } else {
                        Value::Null
                    },
                    "hierarchy_shared_over_flattened": if flattened {
                        target(ratio(r.time("riss-hier-shared"), riss), 1.15, true)
                    } else {
                        Value::Null
                    },
                },
            })
        })
        .collect();
    // The bench runs in the crate's folder, so a relative CARGO_TARGET_DIR would land
    // there: the target folder is found from this executable (TARGET/PROFILE/deps/pick-*).
    let target_dir = std::env::current_exe()
        .ok()
        .and_then(|exe| Some(exe.parent()?.parent()?.parent()?.to_path_buf()))
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"));
    let dir = target_dir.join("bench");
    std::fs::create_dir_all(&dir)?;
    let path = dir.join("pick-summary.json");
    let text = serde_json::to_string_pretty(&json!({ "rays": RAYS, "meshes": meshes }))
        .map_err(std::io::Error::other)?;
    // Written beside and renamed, so a reader never sees half a file.
    let partial = dir.join("pick-summary.json.partial");
    std::fs::write(&partial, text)?;
    std::fs::rename(&partial, &path)?;
    Ok(path)
}

fn main() {
    let mut criterion = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(1500))
        .configure_from_args();
    let mut reports = Vec::new();
    if wanted("sphere") {
        let mesh = bumpy_sphere(1000, 651);
        reports.extend(bench_single(
            &mut criterion,
            "sphere",
            &mesh,
            SEED,
            false,
            RAYS,
            true,
        ));
    }
    if wanted("cylinders") {
        // Every third cylinder diagonal; RISS_BENCH_DIAGONAL_EVERY=0 makes all axis-aligned.
        let diagonal_every = std::env::var("RISS_BENCH_DIAGONAL_EVERY")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(3);
        let mesh = thin_cylinders(2000, 126, 11, diagonal_every);
        reports.extend(bench_single(
            &mut criterion,
            "cylinders",
            &mesh,
            SEED + 1,
            true,
            // About 70 us a ray: criterion gets the first 1000 rays, not all 10k.
            1000,
            false,
        ));
    }
    if wanted("hierarchy") {
        reports.extend(bench_hierarchy(&mut criterion, SEED + 2));
    }
    if wanted("bunny") {
        let path = bunny_path();
        match read_obj_minimal(&path) {
            Ok(mesh) if mesh.triangle_count() > 0 => {
                reports.extend(bench_single(
                    &mut criterion,
                    "bunny",
                    &mesh,
                    SEED + 3,
                    false,
                    RAYS,
                    true,
                ));
            }
            Ok(_) => println!("note: {} has no triangles; bunny skipped", path.display()),
            Err(e) => println!(
                "note: Stanford bunny not found at {} ({e}); bunny skipped",
                path.display()
            ),
        }
    }
    print_summary(&reports);
    match write_summary_json(&reports) {
        Ok(path) => println!("\nsummary written to {}", path.display()),
        Err(e) => println!("\nnote: the summary JSON was not written: {e}"),
    }
    criterion.final_summary();
}
