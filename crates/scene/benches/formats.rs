//! Disk to first pick for a 1M-triangle binary STL, against a plain read of its bytes.
//!
//! Writes a 1,000,000-triangle bumpy sphere (the mesh of `load_to_first_pick`) as a binary
//! STL (50 MB) to the temporary folder, then measures, on the same file:
//!
//! - **read**: `std::fs::read` of the file (the floor any reader pays; the file is in the
//!   page cache after the first run, as it is for a file just saved or opened before);
//! - **import**: `import::import_file` (detection, facets, normals);
//! - **first pick**: `import_file`, `Scene::from_imported` (mesh checks, box, BVH build)
//!   and one `Scene::pick` through the sphere's centre: what a user waits for after
//!   choosing the file.
//!
//! Criterion measures each; then the benchmark times the three again in its own loop
//! (interleaved, the fastest of several runs each, since load from other processes only
//! ever adds time) and prints the ratios to the read. The bar is first pick within
//! 1.5x of the read.
//!
//! Run: `cargo bench -p riss-scene --bench formats` (`-- 'nothing^'` runs only the summary
//! loop).

mod common;

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use criterion::{Criterion, SamplingMode};
use glam::DVec3;
use riss_math::Ray;
use riss_scene::Scene;
use riss_scene::import::import_file;
use std::hint::black_box;

/// Runs of each step in the summary loop.
const SUMMARY_RUNS: usize = 5;

/// Writes `mesh` as a binary STL (zero normals and attributes: riss recomputes normals).
fn write_binary_stl(path: &Path, mesh: &common::TriMesh) -> std::io::Result<u64> {
    let mut out = BufWriter::with_capacity(1 << 20, std::fs::File::create(path)?);
    let mut header = [0u8; 80];
    header[..19].copy_from_slice(b"riss bench 1M tris ");
    out.write_all(&header)?;
    out.write_all(&(mesh.triangle_count() as u32).to_le_bytes())?;
    for corners in mesh.triangles() {
        out.write_all(&[0u8; 12])?;
        for p in corners {
            for value in p.to_array() {
                out.write_all(&value.to_le_bytes())?;
            }
        }
        out.write_all(&[0u8; 2])?;
    }
    out.flush()?;
    Ok(std::fs::metadata(path)?.len())
}

fn read(path: &Path) -> usize {
    std::fs::read(path).expect("read the STL").len()
}

fn import(path: &Path) -> usize {
    import_file(path).expect("import the STL").meshes[0]
        .indices
        .len()
}

fn first_pick(path: &Path) -> u32 {
    let scene =
        Scene::from_imported(import_file(path).expect("import the STL")).expect("build the scene");
    let ray = Ray::new(DVec3::new(0.0, 0.0, 10.0), DVec3::NEG_Z).expect("a finite ray");
    scene.pick(&ray).expect("the sphere is hit").triangle
}

/// The fastest of `runs` runs of `f`.
fn fastest<T>(runs: usize, mut f: impl FnMut() -> T) -> Duration {
    (0..runs)
        .map(|_| {
            let start = Instant::now();
            black_box(f());
            start.elapsed()
        })
        .min()
        .unwrap_or_default()
}

fn main() {
    let mesh = common::bumpy_sphere(1000, 501);
    assert_eq!(mesh.triangle_count(), 1_000_000);
    let path: PathBuf =
        std::env::temp_dir().join(format!("riss-bench-formats-{}.stl", std::process::id()));
    let size = write_binary_stl(&path, &mesh).expect("write the STL");
    drop(mesh);
    println!(
        "binary STL: {} triangles, {:.1} MB at {}",
        1_000_000,
        size as f64 / 1e6,
        path.display()
    );

    let mut criterion = Criterion::default().configure_from_args();
    {
        let mut group = criterion.benchmark_group("stl_1m_binary");
        group.sampling_mode(SamplingMode::Flat);
        group.sample_size(10);
        group.measurement_time(Duration::from_secs(20));
        group.bench_function("read", |b| b.iter(|| read(&path)));
        group.bench_function("import", |b| b.iter(|| import(&path)));
        group.bench_function("disk_to_first_pick", |b| b.iter(|| first_pick(&path)));
        group.finish();
    }
    criterion.final_summary();

    // Interleaved, so that every step sees the same mix of load.
    let (mut read_time, mut import_time, mut pick_time) =
        (Duration::MAX, Duration::MAX, Duration::MAX);
    for _ in 0..SUMMARY_RUNS {
        read_time = read_time.min(fastest(3, || read(&path)));
        import_time = import_time.min(fastest(1, || import(&path)));
        pick_time = pick_time.min(fastest(1, || first_pick(&path)));
    }
    let ratio = |d: Duration| d.as_secs_f64() / read_time.as_secs_f64();
    println!("\nsummary (fastest of {SUMMARY_RUNS} interleaved runs):");
    println!("| step | time | / read |");
    println!("|---|---:|---:|");
    println!("| read | {:.1} ms | 1.00 |", read_time.as_secs_f64() * 1e3);
    println!(
        "| import | {:.1} ms | {:.2} |",
        import_time.as_secs_f64() * 1e3,
        ratio(import_time)
    );
    println!(
        "| disk to first pick | {:.1} ms | {:.2} |",
        pick_time.as_secs_f64() * 1e3,
        ratio(pick_time)
    );
    println!(
        "target: disk to first pick within 1.5x of the read: {}",
        if ratio(pick_time) <= 1.5 {
            "met"
        } else {
            "missed"
        }
    );
    let _ = std::fs::remove_file(&path);
}
