//! PLY from disk to the first pick, against a plain read of the same bytes.
//!
//! A 1M-triangle mesh (a bumpy 1001 x 501 grid: 501 501 vertices with normals, 10^6
//! triangles) is written by riss's own exporter as binary little endian PLY to a
//! temporary file (about 25 MB). Then, side by side:
//!
//! - `read`: `std::fs::read` of the file (the floor: what any reader must do);
//! - `import`: `import_ply` (read, header, body, normals);
//! - `first_pick`: `import_ply`, `Scene::from_imported` (mesh BVH, top level) and one
//!   pick through the middle of the grid.
//!
//! Criterion measures each; afterwards the benchmark times them again with its own loop
//! (each method run in turn, the fastest of several rounds counts, since load from other
//! processes only adds time) and prints the ratios to the plain read. The file stays in
//! the page cache throughout, so the read is a memory copy, not a disk read.
//!
//! Run: `cargo bench -p riss-scene --bench ply`; `-- 'nothing^'` runs only the summary.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use criterion::{Criterion, SamplingMode, Throughput};
use glam::{DVec3, Vec3};
use riss_math::Ray;
use riss_scene::import::ply::import_ply;
use riss_scene::persist::ObjSpace;
use riss_scene::persist::ply::{PlyEncoding, export_ply};
use riss_scene::{Mesh, Scene, Transform};

/// Grid size: (COLUMNS - 1) * (ROWS - 1) * 2 = 10^6 triangles.
const COLUMNS: usize = 1001;
const ROWS: usize = 501;
/// Rounds of the summary loop.
const ROUNDS: usize = 5;

/// Writes the grid to a temporary PLY file.
fn write_grid(path: &Path) {
    let mut positions = Vec::with_capacity(COLUMNS * ROWS);
    for j in 0..ROWS {
        for i in 0..COLUMNS {
            let (x, z) = (i as f32 * 0.01, j as f32 * 0.01);
            positions.push(Vec3::new(x, 0.05 * (x * 7.0).sin() * (z * 5.0).cos(), z));
        }
    }
    let mut indices = Vec::with_capacity((COLUMNS - 1) * (ROWS - 1) * 6);
    for j in 0..ROWS - 1 {
        for i in 0..COLUMNS - 1 {
            let a = (j * COLUMNS + i) as u32;
            let (b, c, d) = (a + 1, a + COLUMNS as u32, a + COLUMNS as u32 + 1);
            indices.extend_from_slice(&[a, c, b, b, c, d]);
        }
    }
    let normals = riss_scene::compute_vertex_normals(&positions, &indices);
    let mesh = Mesh::new("grid", positions, &indices, Some(normals), [0.8; 4]).unwrap();
    let mut scene = Scene::new();
    let mesh = scene.add_mesh(mesh);
    scene
        .add_node(None, "grid", Transform::IDENTITY, Some(mesh))
        .unwrap();
    export_ply(
        &scene,
        path,
        ObjSpace::Local,
        PlyEncoding::BinaryLittleEndian,
    )
    .unwrap();
}

fn read(path: &Path) -> usize {
    std::fs::read(path).unwrap().len()
}

fn import(path: &Path) -> usize {
    import_ply(path).unwrap().meshes[0].indices.len()
}

fn first_pick(path: &Path) -> u32 {
    let scene = Scene::from_imported(import_ply(path).unwrap()).unwrap();
    let ray = Ray::new(DVec3::new(5.0, 10.0, 2.5), DVec3::NEG_Y).unwrap();
    scene.pick(&ray).expect("the ray hits the grid").triangle
}

/// The fastest of `ROUNDS` runs of each method, run in turn.
fn summary(path: &Path) -> [Duration; 3] {
    let mut best = [Duration::MAX; 3];
    for _ in 0..ROUNDS {
        let start = Instant::now();
        black_box(read(path));
        best[0] = best[0].min(start.elapsed());
        let start = Instant::now();
        black_box(import(path));
        best[1] = best[1].min(start.elapsed());
        let start = Instant::now();
        black_box(first_pick(path));
        best[2] = best[2].min(start.elapsed());
    }
    best
}

fn main() {
    let path: PathBuf =
        std::env::temp_dir().join(format!("riss-bench-ply-{}.ply", std::process::id()));
    write_grid(&path);
    let bytes = std::fs::metadata(&path).unwrap().len();
    let mut criterion = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .configure_from_args();
    {
        let mut group = criterion.benchmark_group("ply_1m_triangles");
        group.sampling_mode(SamplingMode::Flat);
        group.throughput(Throughput::Bytes(bytes));
        group.bench_function("read", |b| b.iter(|| read(&path)));
        group.bench_function("import", |b| b.iter(|| import(&path)));
        group.bench_function("first_pick", |b| b.iter(|| first_pick(&path)));
        group.finish();
    }
    let [read_time, import_time, pick_time] = summary(&path);
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!();
    println!(
        "PLY, 1M triangles, binary little endian, {:.1} MB (fastest of {ROUNDS} rounds):",
        bytes as f64 / 1e6
    );
    println!("  plain read of the bytes     {:8.1} ms", ms(read_time));
    println!(
        "  import_ply                  {:8.1} ms  {:6.2}x the read",
        ms(import_time),
        ms(import_time) / ms(read_time)
    );
    println!(
        "  disk to first pick          {:8.1} ms  {:6.2}x the read",
        ms(pick_time),
        ms(pick_time) / ms(read_time)
    );
    let _ = std::fs::remove_file(&path);
}
