//! Time from a 1M-triangle OBJ on disk to the first pick, and resident bytes per triangle.
//!
//! Writes a 1,000,000-triangle bumpy sphere (`v` and `f` lines only, so the importer
//! computes the normals) to a temporary file, then times
//! `riss_scene::import::import_file` (parse), `Scene::from_imported` (mesh validation,
//! boxes, BVH build, scene) and the first `Scene::pick`. Memory: VmRSS from
//! /proc/self/status before the import and after the pick (the import data dropped, the
//! scene kept), divided by the triangle count; and `scene.stats().heap_bytes` per triangle.
//! The speed issue's target: disk to first pick within 1.5 times `tobj::load_obj` alone on
//! the same file, redone afterwards in the same process (the file is in the page cache
//! for both, since it was just written).
//!
//! Run: `cargo run --release -p riss-scene --example load_to_first_pick [-- RUNS]`
//! (RUNS repeats the whole measurement, each on a fresh scene; default 1).

#[path = "../benches/common/mod.rs"]
mod common;

use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::DVec3;
use riss_math::Ray;
use riss_scene::Scene;
use riss_scene::import::import_file;

/// VmRSS of this process in bytes (Linux), if readable.
fn resident_bytes() -> Option<usize> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// CPU time of the whole process (all threads: obvhs builds with rayon) from
/// /proc/self/stat, and the time the main thread waited for a CPU from
/// /proc/self/schedstat, both in nanoseconds, to tell work from waiting on the shared
/// machine.
fn cpu_and_wait_ns() -> Option<(u64, u64)> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the ")" closing the command name: state is field 3, utime 14, stime 15.
    let rest = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: u64 = fields.get(11)?.parse::<u64>().ok()? + fields.get(12)?.parse::<u64>().ok()?;
    // USER_HZ is 100 on Linux (the kernel ABI fixes it for /proc).
    let cpu_ns = ticks * 10_000_000;
    let schedstat = std::fs::read_to_string("/proc/self/schedstat").ok()?;
    let wait_ns = schedstat.split_whitespace().nth(1)?.parse().ok()?;
    Some((cpu_ns, wait_ns))
}

/// Times riss's BVH build steps one by one on the scene's mesh (the same calls as
/// `Mesh::new`), to show where the BVH time goes.
fn bvh_phases(scene: &Scene) {
    use obvhs::{
        aabb::Aabb,
        bvh2::reinsertion::ReinsertionOptimizer,
        cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh,
        ploc::{PlocBuilder, PlocSearchDistance, SortPrecision},
    };
    let Some((_, mesh)) = scene.meshes().max_by_key(|(_, m)| m.triangle_count()) else {
        return;
    };
    let positions = mesh.positions();
    let t0 = Instant::now();
    let boxes: Vec<Aabb> = mesh
        .triangles()
        .iter()
        .map(|&[a, b, c]| {
            let [a, b, c] = [a, b, c].map(|i| positions[i as usize]);
            Aabb::new(a.min(b).min(c).into(), a.max(b).max(c).into())
        })
        .collect();
    let t_boxes = Instant::now();
    // riss's safety check (`bvh_build_is_safe`, a sort of 1M 64-bit keys) and its
    // sliver split (a median and an area test per triangle on ordinary meshes) are not
    // redone here: they are part of the BVH/scene time above.
    let t1 = Instant::now();
    let ploc = || {
        PlocBuilder::with_capacity(boxes.len()).build(
            PlocSearchDistance::Minimum,
            &boxes,
            (0..boxes.len() as u32).collect(),
            SortPrecision::U64,
            1,
        )
    };
    let mut bvh2 = ploc();
    let t2 = Instant::now();
    ReinsertionOptimizer::default().run(&mut bvh2, 0.05, None);
    let t3 = Instant::now();
    let mut cwbvh = bvh2_to_cwbvh(&bvh2, 3, true, false);
    let reserved = cwbvh.nodes.capacity();
    cwbvh.nodes.shrink_to_fit();
    cwbvh.primitive_indices.shrink_to_fit();
    let t4 = Instant::now();
    println!(
        "   BVH steps redone on the same mesh: boxes {:.3} s, PLOC {:.3} s, \
         reinsertion(0.05) {:.3} s, to CwBvh (trimmed) {:.3} s",
        (t_boxes - t0).as_secs_f64(),
        (t2 - t1).as_secs_f64(),
        (t3 - t2).as_secs_f64(),
        (t4 - t3).as_secs_f64()
    );
    // What other reinsertion ratios cost (0.25 was riss's before commit 6b38944; the bench
    // shows the traversal effect).
    let lighter: Vec<String> = [0.25f32, 0.02]
        .iter()
        .map(|&ratio| {
            let mut bvh2 = ploc();
            let start = Instant::now();
            ReinsertionOptimizer::default().run(&mut bvh2, ratio, None);
            format!(
                "reinsertion({ratio}) {:.3} s",
                start.elapsed().as_secs_f64()
            )
        })
        .collect();
    println!("   instead: {}", lighter.join(", "));
    println!(
        "   CwBvh: {} nodes ({:.1} bytes/triangle at 80 bytes a node); obvhs's conversion \
         reserved {} ({:.1} bytes/triangle), which riss now trims",
        cwbvh.nodes.len(),
        cwbvh.nodes.len() as f64 * 80.0 / mesh.triangle_count() as f64,
        reserved,
        reserved as f64 * 80.0 / mesh.triangle_count() as f64
    );
}

/// One measurement in this (fresh) process: the child side of `main`.
fn child(path: &Path, triangles: usize) -> i32 {
    let rss_before = resident_bytes();
    let cpu_start = cpu_and_wait_ns();
    let start = Instant::now();
    let imported = match import_file(path) {
        Ok(i) => i,
        Err(e) => {
            eprintln!("   import_file failed: {e}");
            return 1;
        }
    };
    let parsed = Instant::now();
    let cpu_parsed = cpu_and_wait_ns();
    let build_start = Instant::now();
    let scene = match Scene::from_imported(imported) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("   from_imported failed: {e}");
            return 1;
        }
    };
    let built = Instant::now();
    let cpu_built = cpu_and_wait_ns();
    let pick_start = Instant::now();
    let ray = Ray::new(DVec3::new(0.3, 0.2, 5.0), DVec3::new(-0.05, -0.03, -1.0)).expect("ray");
    let hit = scene.pick(&ray);
    let picked = Instant::now();
    let cpu_picked = cpu_and_wait_ns();
    let rss_after = resident_bytes();
    let Some(hit) = hit else {
        eprintln!("   the first pick missed the sphere");
        return 1;
    };
    let stats = scene.stats();
    if stats.instanced_triangles != triangles {
        eprintln!(
            "   scene has {} triangles, expected {triangles}",
            stats.instanced_triangles
        );
        return 1;
    }
    let (parse, build, pick) = (
        (parsed - start).as_secs_f64(),
        (built - build_start).as_secs_f64(),
        (picked - pick_start).as_secs_f64(),
    );
    let total = parse + build + pick;
    println!(
        "   first hit: {} triangle {} t {:.6}",
        scene.path(hit.node).unwrap_or_default(),
        hit.triangle,
        hit.t
    );
    println!(
        "   parse {parse:.3} s + BVH/scene {build:.3} s + first pick {:.1} us = {total:.3} s",
        pick * 1e6
    );
    if let (Some(a), Some(b), Some(c), Some(d)) = (cpu_start, cpu_parsed, cpu_built, cpu_picked) {
        let secs = |from: (u64, u64), to: (u64, u64)| {
            ((to.0 - from.0) as f64 * 1e-9, (to.1 - from.1) as f64 * 1e-9)
        };
        let (parse_cpu, parse_wait) = secs(a, b);
        let (build_cpu, build_wait) = secs(b, c);
        let (pick_cpu, _) = secs(c, d);
        println!(
            "   CPU time, all threads (10 ms ticks): parse {parse_cpu:.2} s + BVH/scene {build_cpu:.2} s \
             + pick = {:.2} s (main thread waited for a CPU {:.3} s: the machine is shared)",
            parse_cpu + build_cpu + pick_cpu,
            parse_wait + build_wait
        );
    }
    let heap = stats.heap_bytes as f64 / triangles as f64;
    match (rss_before, rss_after) {
        (Some(b), Some(a)) => {
            let per = (a as f64 - b as f64) / triangles as f64;
            println!(
                "   resident {per:.1} bytes/triangle (VmRSS {:.1} -> {:.1} MB; target < 120: {}); \
                 scene.stats().heap_bytes {heap:.1} bytes/triangle",
                b as f64 / 1e6,
                a as f64 / 1e6,
                if per < 120.0 { "met" } else { "MISSED" }
            );
        }
        _ => println!("   VmRSS not readable; scene.stats().heap_bytes {heap:.1} bytes/triangle"),
    }
    bvh_phases(&scene);
    if let Some(tobj_alone) = parse_phases(path, &scene) {
        let ratio = total / tobj_alone;
        println!(
            "   disk to first pick / tobj::load_obj alone = {total:.3} / {tobj_alone:.3} s = {ratio:.2} \
             (target <= 1.5: {})",
            if ratio <= 1.5 { "met" } else { "MISSED" }
        );
    }
    0
}

/// For comparison with the parse time: tobj alone on the same file, and the normals.
/// Returns tobj's time (seconds) when it parsed the file.
fn parse_phases(path: &Path, scene: &Scene) -> Option<f64> {
    let t0 = Instant::now();
    let bytes = std::fs::read(path).map(|b| b.len()).unwrap_or(0);
    let t1 = Instant::now();
    let options = tobj::LoadOptions {
        triangulate: true,
        ..Default::default()
    };
    let loaded = tobj::load_obj(path, &options).map(|(models, _)| models.len());
    let t2 = Instant::now();
    let (_, mesh) = scene.meshes().max_by_key(|(_, m)| m.triangle_count())?;
    let indices: Vec<u32> = mesh.triangles().iter().flatten().copied().collect();
    let t3 = Instant::now();
    let normals = riss_scene::compute_vertex_normals(mesh.positions(), &indices);
    let t4 = Instant::now();
    println!(
        "   parse steps redone: read {} MB {:.3} s, tobj::load_obj alone {:.3} s ({}), compute_vertex_normals {:.3} s ({} normals)",
        bytes / 1_000_000,
        (t1 - t0).as_secs_f64(),
        (t2 - t1).as_secs_f64(),
        if loaded.is_ok() { "ok" } else { "error" },
        (t4 - t3).as_secs_f64(),
        normals.len()
    );
    loaded.is_ok().then(|| (t2 - t1).as_secs_f64())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() == 4 && args[1] == "--child" {
        let triangles = args[3].parse().expect("triangle count");
        std::process::exit(child(Path::new(&args[2]), triangles));
    }
    let runs: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1).max(1);
    let mesh = common::bumpy_sphere(1000, 501);
    let triangles = mesh.triangle_count();
    let path: PathBuf = std::env::temp_dir().join(format!(
        "riss-load-to-first-pick-{}.obj",
        std::process::id()
    ));
    let bytes = match common::write_obj(&path, &mesh) {
        Ok(bytes) => bytes,
        Err(e) => {
            eprintln!("cannot write {}: {e}", path.display());
            std::process::exit(1);
        }
    };
    println!(
        "wrote {} ({} vertices, {} triangles, {:.1} MB; v and f lines only)",
        path.display(),
        mesh.positions.len(),
        triangles,
        bytes as f64 / 1e6
    );
    drop(mesh);
    // Each run in a fresh process, so that its VmRSS starts from a clean heap.
    let exe = std::env::current_exe().expect("own path");
    let mut code = 0;
    for run in 1..=runs {
        println!("run {run} (fresh process):");
        let status = std::process::Command::new(&exe)
            .arg("--child")
            .arg(&path)
            .arg(triangles.to_string())
            .status();
        match status {
            Ok(s) if s.success() => {}
            Ok(s) => {
                code = s.code().unwrap_or(1);
                break;
            }
            Err(e) => {
                eprintln!("cannot start {}: {e}", exe.display());
                code = 1;
                break;
            }
        }
    }
    let _ = std::fs::remove_file(&path);
    std::process::exit(code);
}
