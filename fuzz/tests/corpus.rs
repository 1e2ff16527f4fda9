//! The fuzz targets' checks as plain tests, over the seed corpus that ships with the
//! repository (what `seed-corpus.sh` copies, less the optional files of `../shared`):
//!
//! - OBJ: everything under `crates/scene/tests/data` (the licensed real meshes, the 61
//!   hostile files and 79 AFL crashers of `bad-obj/`, and the kept fuzz crashers);
//! - glTF: `fuzz/seeds/gltf`, `assets/default_scene.gltf`, the EXT_meshopt_compression
//!   files of `gltf-meshopt` and the kept glTF crashers;
//! - STL: `crates/scene/tests/data/stl` (the licensed real files), `bad-stl` (malformed
//!   files written for the tests) and the kept STL crashers, when there are any;
//! - PLY: `crates/scene/tests/data/ply` (the licensed real files, less their README and
//!   licence text) and the kept PLY crashers, when there are any.
//!
//! Every input must pass what the fuzzer checks ([`riss_fuzz::check_obj`],
//! [`riss_fuzz::check_gltf`], [`riss_fuzz::check_stl`], [`riss_fuzz::check_ply`]). A corpus
//! folder that is missing or empty fails the test:
//! a corpus that silently shrank would otherwise pass with nothing checked.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// The repository root (the fuzz crate lives in `fuzz/`).
fn repository() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fuzz/ has a parent folder")
        .to_path_buf()
}

/// Every file under `dir`, sorted; panics with the folder's name when there is none.
fn corpus_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut folders = vec![dir.to_path_buf()];
    while let Some(folder) = folders.pop() {
        let entries = std::fs::read_dir(&folder).unwrap_or_else(|error| {
            panic!(
                "corpus folder {} cannot be read ({error}); it is part of the repository",
                folder.display()
            )
        });
        for entry in entries {
            let path = entry.expect("a readable folder entry").path();
            if path.is_dir() {
                folders.push(path);
            } else {
                files.push(path);
            }
        }
    }
    assert!(
        !files.is_empty(),
        "corpus folder {} has no files; it is part of the repository",
        dir.display()
    );
    files.sort();
    files
}

/// Runs `check` on every file and fails with the list of inputs that failed and why.
fn check_all(files: &[PathBuf], check: fn(&[u8])) {
    let mut failures = Vec::new();
    for file in files {
        let bytes = std::fs::read(file)
            .unwrap_or_else(|error| panic!("cannot read {}: {error}", file.display()));
        if let Err(payload) = catch_unwind(AssertUnwindSafe(|| check(&bytes))) {
            failures.push(format!(
                "{}: {}",
                file.display(),
                riss_scene::panic_message(payload.as_ref())
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} inputs failed:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

#[test]
fn obj_corpus_passes_the_fuzz_checks() {
    let data = repository().join("crates/scene/tests/data");
    let files = corpus_files(&data);
    // The parts the corpus is made of, each checked to be there.
    for part in [
        "meshes",
        "bad-obj",
        "bad-obj/tinyobjloader_afl",
        "fuzz-crashers/obj",
    ] {
        corpus_files(&data.join(part));
    }
    check_all(&files, riss_fuzz::check_obj);
}

#[test]
fn gltf_corpus_passes_the_fuzz_checks() {
    let root = repository();
    let mut files = corpus_files(&root.join("fuzz/seeds/gltf"));
    files.extend(corpus_files(
        &root.join("crates/scene/tests/data/fuzz-crashers/gltf"),
    ));
    files.extend(corpus_files(
        &root.join("crates/scene/tests/data/gltf-meshopt"),
    ));
    let default_scene = root.join("assets/default_scene.gltf");
    assert!(
        default_scene.is_file(),
        "{} is missing; it is part of the repository",
        default_scene.display()
    );
    files.push(default_scene);
    check_all(&files, riss_fuzz::check_gltf);
}

#[test]
fn stl_corpus_passes_the_fuzz_checks() {
    let data = repository().join("crates/scene/tests/data");
    let mut files = corpus_files(&data.join("stl"));
    files.extend(corpus_files(&data.join("bad-stl")));
    // Crashers are kept only when fuzzing finds some.
    let crashers = data.join("fuzz-crashers/stl");
    if crashers.is_dir() {
        files.extend(corpus_files(&crashers));
    }
    check_all(&files, riss_fuzz::check_stl);
}

#[test]
fn ply_corpus_passes_the_fuzz_checks() {
    let data = repository().join("crates/scene/tests/data");
    let mut files: Vec<PathBuf> = corpus_files(&data.join("ply"))
        .into_iter()
        .filter(|file| {
            let name = file.file_name().and_then(|name| name.to_str());
            !matches!(name, Some("README.md" | "LICENSE-assimp"))
        })
        .collect();
    // Hostile files and crashers are kept only when there are some.
    for part in ["bad-ply", "fuzz-crashers/ply"] {
        let folder = data.join(part);
        if folder.is_dir() {
            files.extend(corpus_files(&folder));
        }
    }
    check_all(&files, riss_fuzz::check_ply);
}
