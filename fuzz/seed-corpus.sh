#!/usr/bin/env bash
# Fills fuzz/corpus/obj_import, fuzz/corpus/gltf_import, fuzz/corpus/stl_import and
# fuzz/corpus/ply_import with the seed inputs
# (docs/fuzzing.md). Safe to run again: it only adds files.
#
# The seeds ship with the repository (the same files `cargo test` in fuzz/ checks). The
# shared data folder (../shared beside the repository, or $RISS_SHARED) adds the files
# that may not be copied into it; the script says whether it found one, and fails when
# $RISS_SHARED names a folder that does not exist.
set -euo pipefail
fuzz=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$fuzz")
if [ -n "${RISS_SHARED:-}" ] && [ ! -d "$RISS_SHARED/data" ]; then
    echo "RISS_SHARED=$RISS_SHARED has no data/ folder" >&2
    exit 1
fi
shared=${RISS_SHARED:-$root/../shared}
obj=$fuzz/corpus/obj_import
gltf=$fuzz/corpus/gltf_import
stl=$fuzz/corpus/stl_import
ply=$fuzz/corpus/ply_import
mkdir -p "$obj" "$gltf" "$stl" "$ply"

# Copies every file under $2 into $1, named after its path (so that same-named files
# from different folders do not overwrite each other).
copy_tree() {
    local into=$1 from=$2 prefix=$3
    if [ ! -d "$from" ]; then
        echo "$from is missing; it is part of the repository" >&2
        exit 1
    fi
    find "$from" -type f -print0 | while IFS= read -r -d '' file; do
        local rel=${file#"$from"/}
        cp "$file" "$into/$prefix-${rel//\//_}"
    done
}

# OBJ: the test data of riss-scene (the licensed real meshes, the malformed and hostile
# files of bad-obj/ with the AFL crashers of tinyobjloader, the kept fuzz crashers).
copy_tree "$obj" "$root/crates/scene/tests/data" tests

# glTF: the seeds written by seeds/make_gltf_seeds.py, the default scene, the
# EXT_meshopt_compression files written by gltfpack, and the kept crashers.
copy_tree "$gltf" "$fuzz/seeds/gltf" seed
copy_tree "$gltf" "$root/crates/scene/tests/data/gltf-meshopt" meshopt
cp "$root/assets/default_scene.gltf" "$gltf/assets-default_scene.gltf"
copy_tree "$gltf" "$root/crates/scene/tests/data/fuzz-crashers/gltf" crasher

# STL: the licensed real files (binary and ASCII, multi-solid, no extension), the
# malformed ones written for the tests, and the kept crashers (when there are any).
copy_tree "$stl" "$root/crates/scene/tests/data/stl" tests
copy_tree "$stl" "$root/crates/scene/tests/data/bad-stl" bad
if [ -d "$root/crates/scene/tests/data/fuzz-crashers/stl" ]; then
    copy_tree "$stl" "$root/crates/scene/tests/data/fuzz-crashers/stl" crasher
fi

# PLY: the licensed real files of assimp's tests (ASCII and binary, CRLF header, point
# cloud, a published exploit payload), without their README and licence text, and the
# kept crashers (when there are any).
copy_tree "$ply" "$root/crates/scene/tests/data/ply" tests
rm -f "$ply/tests-README.md" "$ply/tests-LICENSE-assimp"
if [ -d "$root/crates/scene/tests/data/bad-ply" ]; then
    copy_tree "$ply" "$root/crates/scene/tests/data/bad-ply" bad
fi
if [ -d "$root/crates/scene/tests/data/fuzz-crashers/ply" ]; then
    copy_tree "$ply" "$root/crates/scene/tests/data/fuzz-crashers/ply" crasher
fi

# From the shared folder, the OBJ and MTL files the repository lacks: the meshes without
# a licence (suzanne, teapot) and the two stress files of bad-obj; not the Stanford
# scans (bunny, armadillo, dragon: too slow per input).
if [ -d "$shared/data" ]; then
    added=0
    for file in "$shared"/data/meshes/*.obj "$shared"/data/meshes/*.mtl "$shared"/data/bad-obj/*; do
        [ -f "$file" ] || continue
        name=$(basename "$file")
        folder=$(basename "$(dirname "$file")")
        case $name in
            stanford-bunny.obj | armadillo.obj | dragon.obj | *.md) continue ;;
        esac
        [ -e "$root/crates/scene/tests/data/$folder/$name" ] && continue
        cp "$file" "$obj/shared-$folder-$name"
        added=$((added + 1))
    done
    echo "shared data: $added extra OBJ/MTL files from $shared/data"
else
    echo "shared data: none at $shared (only the repository's seeds are used)"
fi

echo "obj_import: $(find "$obj" -type f | wc -l) files; gltf_import: $(find "$gltf" -type f | wc -l) files; stl_import: $(find "$stl" -type f | wc -l) files; ply_import: $(find "$ply" -type f | wc -l) files"
