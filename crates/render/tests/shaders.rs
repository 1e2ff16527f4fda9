//! Every WGSL module the renderer compiles parses and validates with naga (the version
//! wgpu 30 uses), every file in `shaders/` is used, and the structs shared with the CPU
//! have the sizes the Rust side asserts.

use std::collections::BTreeSet;
use std::path::Path;

use naga::valid::{Capabilities, ValidationFlags, Validator};

fn parse(name: &str, source: &str) -> naga::Module {
    naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name} does not parse:\n{}", e.emit_to_string(source)))
}

#[test]
fn every_module_parses_and_validates() {
    for (name, source) in riss_render::shaders::modules() {
        let module = parse(name, &source);
        Validator::new(ValidationFlags::all(), Capabilities::PRIMITIVE_INDEX)
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name} does not validate:\n{}", e.emit_to_string(&source)));
    }
}

#[test]
fn every_file_in_the_shader_folder_is_used() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let on_disk: BTreeSet<String> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".wgsl"))
        .collect();
    let used: BTreeSet<String> = riss_render::shaders::FILES
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(on_disk, used);
    // The compiled-in text is the file's text.
    for (file, text) in [
        ("common.wgsl", riss_render::shaders::COMMON),
        ("mesh.wgsl", riss_render::shaders::MESH),
        ("grid.wgsl", riss_render::shaders::GRID),
        ("overlay.wgsl", riss_render::shaders::OVERLAY),
    ] {
        assert_eq!(std::fs::read_to_string(folder.join(file)).unwrap(), text);
    }
}

#[test]
fn shared_structs_have_the_rust_sizes() {
    let source = riss_render::shaders::mesh();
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
