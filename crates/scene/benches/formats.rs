//! Disk to first pick for the 1M-triangle bumpy sphere (the mesh of `load_to_first_pick`)
//! in three formats, each against the floor the speed issues set for it:
//!
//! - **binary STL** (50 MB): against a plain `std::fs::read` of the file;
//! - **OBJ** (`v` and `f` lines, 40 MB): against `tobj::load_obj` alone on the same file;
//! - **GLB** (riss's own glTF writer, positions, normals and indices): against a read of
//!   its bytes plus the `gltf` crate's parse (`gltf::Gltf::from_slice`).
//!
//! riss's side is what a user waits for after choosing the file: `import::import_file`,
//! `Scene::from_imported` (mesh checks, box; the BVH of a mesh this big is built by a
//! background thread) and one `Scene::pick` through the sphere's centre (testing every
//! triangle while the BVH is not done). The files are written to the temporary folder first, so they are in
//! the page cache, as a file just saved or opened before is.
//!
//! Criterion measures each step; then the benchmark times them again in its own loop
//! (interleaved, the fastest of several runs each, since load from other processes only
//! ever adds time) and prints each format's ratio to its floor, with the targets: STL
//! within 1.5x of the read (the formats issue), OBJ within 1.5x of tobj and GLB within
//! 1.5x of read + parse (the speed issue).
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
    std::fs::read(path).expect("read the file").len()
}

fn tobj_alone(path: &Path) -> usize {
    let options = tobj::LoadOptions {
        triangulate: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj(path, &options).expect("tobj parses the OBJ");
    models.iter().map(|m| m.mesh.indices.len()).sum()
}

fn read_and_parse_gltf(path: &Path) -> usize {
    let bytes = std::fs::read(path).expect("read the GLB");
    let gltf = gltf::Gltf::from_slice(&bytes).expect("the gltf crate parses the GLB");
    gltf.meshes().count() + bytes.len()
}

fn import(path: &Path) -> usize {
    import_file(path).expect("import the file").meshes[0]
        .indices
        .len()
}

/// A scene just picked: dropping it waits for its background BVH build, so that the
/// build does not run on into the next measurement (outside the timed part, see
/// [`fastest`]).
struct Picked {
    scene: Scene,
}

impl Drop for Picked {
    fn drop(&mut self) {
        self.scene.ensure_bvhs();
    }
}

fn first_pick(path: &Path) -> Picked {
    let scene =
        Scene::from_imported(import_file(path).expect("import the file")).expect("build the scene");
    let ray = Ray::new(DVec3::new(0.0, 0.0, 10.0), DVec3::NEG_Z).expect("a finite ray");
    black_box(scene.pick(&ray).expect("the sphere is hit").triangle);
    Picked { scene }
}

/// Writes `mesh` as a GLB through riss's own glTF writer.
fn write_glb(path: &Path, mesh: &common::TriMesh) -> std::io::Result<u64> {
    let scene = common::single_node_scene("sphere", mesh);
    let bytes = riss_scene::persist::gltf::to_glb(&scene).map_err(std::io::Error::other)?;
    std::fs::write(path, &bytes)?;
    Ok(bytes.len() as u64)
}

/// The fastest of `runs` runs of `f`.
fn fastest<T>(runs: usize, mut f: impl FnMut() -> T) -> Duration {
    (0..runs)
        .map(|_| {
            let start = Instant::now();
            let out = black_box(f());
            let took = start.elapsed();
            drop(out);
            took
        })
        .min()
        .unwrap_or_default()
}

/// One format: its file, the floor it is measured against, and the floor's name.
struct Case {
    name: &'static str,
    path: PathBuf,
    floor_name: &'static str,
    floor: fn(&Path) -> usize,
}

fn main() {
    let mesh = common::bumpy_sphere(1000, 501);
    assert_eq!(mesh.triangle_count(), 1_000_000);
    let temp = |ext: &str| {
        std::env::temp_dir().join(format!("riss-bench-formats-{}.{ext}", std::process::id()))
    };
    let cases = [
        Case {
            name: "stl",
            path: temp("stl"),
            floor_name: "read",
            floor: read,
        },
        Case {
            name: "obj",
            path: temp("obj"),
            floor_name: "tobj::load_obj",
            floor: tobj_alone,
        },
        Case {
            name: "glb",
            path: temp("glb"),
            floor_name: "read + gltf parse",
            floor: read_and_parse_gltf,
        },
    ];
    for case in &cases {
        let size = match case.name {
            "stl" => write_binary_stl(&case.path, &mesh),
            "obj" => common::write_obj(&case.path, &mesh),
            _ => write_glb(&case.path, &mesh),
        }
        .expect("write the file");
        println!(
            "{}: 1,000,000 triangles, {:.1} MB at {}",
            case.name,
            size as f64 / 1e6,
            case.path.display()
        );
    }
    drop(mesh);

    let mut criterion = Criterion::default().configure_from_args();
    for case in &cases {
        let mut group = criterion.benchmark_group(format!("{}_1m", case.name));
        group.sampling_mode(SamplingMode::Flat);
        group.sample_size(10);
        group.measurement_time(Duration::from_secs(20));
        group.bench_function("floor", |b| b.iter(|| (case.floor)(&case.path)));
        group.bench_function("import", |b| b.iter(|| import(&case.path)));
        group.bench_function("disk_to_first_pick", |b| {
            b.iter_with_large_drop(|| first_pick(&case.path))
        });
        group.finish();
    }
    criterion.final_summary();

    println!("\nsummary (fastest of {SUMMARY_RUNS} interleaved runs):");
    println!("| format | floor | floor time | import | disk to first pick | first pick / floor |");
    println!("|---|---|---:|---:|---:|---:|");
    let mut verdicts = Vec::new();
    for case in &cases {
        // Interleaved, so that every step sees the same mix of load.
        let (mut floor_time, mut import_time, mut pick_time) =
            (Duration::MAX, Duration::MAX, Duration::MAX);
        for _ in 0..SUMMARY_RUNS {
            floor_time = floor_time.min(fastest(3, || (case.floor)(&case.path)));
            import_time = import_time.min(fastest(1, || import(&case.path)));
            pick_time = pick_time.min(fastest(1, || first_pick(&case.path)));
        }
        let ratio = pick_time.as_secs_f64() / floor_time.as_secs_f64();
        println!(
            "| {} | {} | {:.1} ms | {:.1} ms | {:.1} ms | {ratio:.2} |",
            case.name,
            case.floor_name,
            floor_time.as_secs_f64() * 1e3,
            import_time.as_secs_f64() * 1e3,
            pick_time.as_secs_f64() * 1e3,
        );
        verdicts.push(format!(
            "{}: disk to first pick within 1.5x of {}: {} ({ratio:.2})",
            case.name,
            case.floor_name,
            if ratio <= 1.5 { "met" } else { "missed" }
        ));
    }
    println!("targets:");
    for verdict in verdicts {
        println!("   {verdict}");
    }
    for case in &cases {
        let _ = std::fs::remove_file(&case.path);
    }
}
