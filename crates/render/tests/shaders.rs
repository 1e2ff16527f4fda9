//! The shaders as the pipelines compile them: every module parses and validates with naga
//! (the version wgpu 30 uses) and has the entry points its pipeline names; the `.wgsl`
//! files in `crates/render/shaders/` are exactly the files the pipelines use (no file is
//! left unvalidated or unused); and the structs shared with the CPU have the sizes the
//! Rust side asserts.

use std::collections::BTreeSet;
use std::path::Path;

use naga::ShaderStage;
use naga::valid::{Capabilities, ValidationFlags, Validator};
use riss_render::pipelines;

fn parse(name: &str, source: &str) -> naga::Module {
    naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name} does not parse:\n{}", e.emit_to_string(source)))
}

#[test]
fn every_pipeline_module_validates_and_has_the_pipeline_entry_points() {
    for pipeline in pipelines::all() {
        let name = format!("{} ({})", pipeline.module.label, pipeline.label);
        let source = pipeline.module.source();
        let module = parse(&name, &source);
        // PRIMITIVE_INDEX is the one feature the renderer asks the device for.
        Validator::new(ValidationFlags::all(), Capabilities::PRIMITIVE_INDEX)
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name} does not validate:\n{}", e.emit_to_string(&source)));
        for (entry, stage) in [
            (pipeline.vertex_entry, ShaderStage::Vertex),
            (pipeline.fragment_entry, ShaderStage::Fragment),
        ] {
            assert!(
                module
                    .entry_points
                    .iter()
                    .any(|e| e.name == entry && e.stage == stage),
                "{name}: no {stage:?} entry point {entry}"
            );
        }
    }
}

#[test]
fn the_shader_folder_holds_exactly_the_files_the_pipelines_use() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let on_disk: BTreeSet<String> = std::fs::read_dir(&folder)
        .unwrap_or_else(|e| panic!("{}: {e}", folder.display()))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".wgsl"))
        .collect();
    let used: BTreeSet<String> = pipelines::all()
        .iter()
        .flat_map(|p| p.module.files)
        .map(|file| file.name.to_owned())
        .collect();
    assert_eq!(
        on_disk,
        used,
        "left: the .wgsl files in {}, right: the files the pipelines compile",
        folder.display()
    );
}

#[test]
fn shared_structs_have_the_rust_sizes() {
    let source = riss_render::shaders::MESH_MODULE.source();
    let module = parse("mesh.wgsl", &source);
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let mut found = BTreeSet::new();
    for (handle, ty) in module.types.iter() {
        let Some(name) = &ty.name else { continue };
        if let Some((_, size)) = riss_render::STRUCT_SIZES.iter().find(|(n, _)| n == name) {
            assert_eq!(layouter[handle].size as usize, *size, "{name}");
            found.insert(name.clone());
        }
    }
    assert_eq!(
        found.len(),
        riss_render::STRUCT_SIZES.len(),
        "found {found:?}"
    );
}
