#!/usr/bin/env bash
# Fills fuzz/corpus/obj_import and fuzz/corpus/gltf_import with the seed inputs
# (docs/fuzzing.md). Safe to run again: it only adds files. The shared data folder is
# ../shared beside the repository, or $RISS_SHARED; it is skipped when absent.
set -euo pipefail
fuzz=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$fuzz")
shared=${RISS_SHARED:-$root/../shared}
obj=$fuzz/corpus/obj_import
gltf=$fuzz/corpus/gltf_import
mkdir -p "$obj" "$gltf"

# Copies every file under $2 into $1, named after its path (so that same-named files
# from different folders do not overwrite each other).
copy_tree() {
    local into=$1 from=$2 prefix=$3
    [ -d "$from" ] || return 0
    find "$from" -type f -print0 | while IFS= read -r -d '' file; do
        local rel=${file#"$from"/}
        cp "$file" "$into/$prefix-${rel//\//_}"
    done
}

# OBJ: the malformed and hostile files (with the AFL crashers of tinyobjloader), the
# test data, and the real meshes except the big Stanford scans (slow to fuzz).
copy_tree "$obj" "$shared/data/bad-obj" shared-bad-obj
copy_tree "$obj" "$root/crates/scene/tests/data" tests
copy_tree "$obj" "$root/crates/scene/tests/data/fuzz-crashers/obj" crasher
if [ -d "$shared/data/meshes" ]; then
    for file in "$shared"/data/meshes/*.obj "$shared"/data/meshes/*.mtl; do
        case $(basename "$file") in
            stanford-bunny.obj | armadillo.obj | dragon.obj) ;;
            *) cp "$file" "$obj/shared-meshes-$(basename "$file")" ;;
        esac
    done
fi

# glTF: the seeds written by seeds/make_gltf_seeds.py, the default scene, and the kept
# crashers.
copy_tree "$gltf" "$fuzz/seeds/gltf" seed
cp "$root/assets/default_scene.gltf" "$gltf/assets-default_scene.gltf"
copy_tree "$gltf" "$root/crates/scene/tests/data/fuzz-crashers/gltf" crasher

echo "obj_import: $(find "$obj" -type f | wc -l) files; gltf_import: $(find "$gltf" -type f | wc -l) files"
