//! The material-library loader that tobj calls for each `mtllib` line: it opens only
//! files inside the model's folder ([`crate::import::sandbox`]), reads their bytes with
//! the OBJ reader's Latin-1 fallback, and deletes the lines that would make tobj's MTL
//! parser fail the whole file (or panic: `Kd 1 1` panics in its `parse_float3`).

use std::borrow::Cow;
use std::collections::HashSet;
use std::panic::catch_unwind;
use std::path::Path;

use super::decode::decode_text;
use super::lex::Lines;
use super::scan::{Fix, Scan, apply_fixes};
use super::{Materials, Warnings, no_materials};
use crate::import::sandbox;
use crate::panic_message;

/// Material libraries larger than this are not read (a real one is a few KiB).
const MAX_MTL_BYTES: u64 = 64 << 20;

/// Loads the libraries of one `mtllib` line. The loader never fails tobj's load: every
/// problem is a warning and gives no materials.
pub(super) fn load_material_libraries(
    spec: &str,
    material_dir: Option<&Path>,
    line: Option<usize>,
    warnings: &mut Warnings,
) -> tobj::MTLLoadResult {
    let Some(dir) = material_dir else {
        warnings.warn(line, || {
            format!("material library `{spec}` not read (no folder to read materials from)")
        });
        return no_materials();
    };
    // `mtllib a.mtl b.mtl` names two files, but a file name may also contain spaces:
    // take the whole value as one name if that file exists.
    let whole_exists = spec.contains(char::is_whitespace)
        && sandbox::resolve_in(dir, spec).is_ok_and(|file| file.is_file());
    let names: Vec<&str> = if whole_exists {
        vec![spec]
    } else {
        spec.split_whitespace().collect()
    };
    let mut all = Vec::new();
    for name in names {
        match sandbox::resolve_in(dir, name) {
            Ok(file) => all.extend(read_material_file(&file, name, line, warnings)),
            Err(why) => warnings.warn(line, || {
                format!("material library `{name}` refused: {why}; the file was not opened")
            }),
        }
    }
    let mut result = no_materials();
    if let Ok((list, map)) = &mut result {
        for material in all {
            map.insert(material.name.clone(), list.len());
            list.push(material);
        }
    }
    result
}

/// Reads and parses one MTL file; every problem is a warning.
fn read_material_file(
    file: &Path,
    name: &str,
    obj_line: Option<usize>,
    warnings: &mut Warnings,
) -> Materials {
    // Only regular files of sane size: a FIFO would block and a huge file is not an MTL.
    match std::fs::metadata(file) {
        Err(error) => {
            warnings.warn(obj_line, || {
                format!(
                    "material library `{name}` not found ({}: {error})",
                    file.display()
                )
            });
            return Vec::new();
        }
        Ok(meta) if !meta.is_file() => {
            warnings.warn(obj_line, || {
                format!("material library `{name}` is not a regular file; not read")
            });
            return Vec::new();
        }
        Ok(meta) if meta.len() > MAX_MTL_BYTES => {
            warnings.warn(obj_line, || {
                format!(
                    "material library `{name}` is {} bytes; not read",
                    meta.len()
                )
            });
            return Vec::new();
        }
        Ok(_) => {}
    }
    let bytes = match std::fs::read(file) {
        Ok(bytes) => bytes,
        Err(error) => {
            warnings.warn(obj_line, || {
                format!("material library `{name}` cannot be read: {error}")
            });
            return Vec::new();
        }
    };
    let text = match decode_text(file, &bytes, "MTL", warnings) {
        Ok(text) => text,
        Err(error) => {
            warnings.warn(obj_line, || format!("material library not used: {error}"));
            return Vec::new();
        }
    };
    let text = apply_fixes(&text, &mtl_fixes(&text, file, warnings));
    let parsed = catch_unwind(|| tobj::load_mtl_buf(&mut text.as_bytes()));
    match parsed {
        Ok(Ok((materials, _))) => materials,
        Ok(Err(error)) => {
            warnings.warn_in(Some(file), None, || {
                format!("cannot parse material library ({error}); its materials are not used")
            });
            Vec::new()
        }
        Err(payload) => {
            warnings.warn_in(Some(file), None, || {
                format!(
                    "material parser failed ({}); its materials are not used",
                    panic_message(payload.as_ref())
                )
            });
            Vec::new()
        }
    }
}

/// Edits that delete the MTL lines tobj's parser would fail the whole file on (or panic
/// on: `Kd` with fewer than 3 numbers), each with a warning, and turn lone CRs into LFs.
fn mtl_fixes(text: &str, file: &Path, warnings: &mut Warnings) -> Vec<Fix> {
    let mut fixes = Vec::new();
    for line in Lines::new(text) {
        let trimmed = line.text.trim();
        let mut words = trimmed.split_whitespace();
        let problem = match words.next() {
            Some("newmtl") if trimmed[6..].trim().is_empty() => Some("material without a name"),
            Some("Ka" | "Kd" | "Ks" | "Ke") => {
                let numbers: Vec<Option<f32>> =
                    words.take(3).map(|word| word.parse().ok()).collect();
                if numbers.len() < 3 {
                    Some("colour needs 3 numbers")
                } else if numbers.contains(&None) {
                    Some("colour is not 3 numbers (spectral and xyz colours are not supported)")
                } else {
                    None
                }
            }
            Some("Ns" | "Ni" | "d") => match words.next().map(str::parse::<f32>) {
                Some(Ok(_)) => None,
                _ => Some("value is not a number"),
            },
            Some("illum") => match words.next().map(str::parse::<u8>) {
                Some(Ok(_)) => None,
                _ => Some("illumination model is not a number from 0 to 255"),
            },
            Some(
                key @ ("map_Ka" | "map_Kd" | "map_Ks" | "map_Ns" | "map_ns" | "map_NS" | "map_Bump"
                | "map_bump" | "bump" | "map_d"),
            ) => {
                // tobj takes the texture name from a fixed byte offset of the line.
                let skip = match key {
                    "map_Bump" | "map_bump" => 8,
                    "bump" => 4,
                    "map_d" => 5,
                    _ => 6,
                };
                match trimmed.get(skip..).map(str::trim) {
                    Some(name) if !name.is_empty() => None,
                    _ => Some("texture map without a file name"),
                }
            }
            _ => None,
        };
        if let Some(problem) = problem {
            warnings.warn_in(Some(file), Some(line.number), || {
                format!("{problem}; line ignored")
            });
            fixes.push(Fix::delete(line.start..line.start + line.text.len()));
        }
        if let Some(cr) = line.lone_cr {
            fixes.push(Fix {
                range: cr..cr + 1,
                with: Cow::Borrowed("\n"),
            });
        }
    }
    fixes
}

/// Warns about each `usemtl` name that no loaded library defines.
pub(super) fn warn_unknown_materials(
    found: &Scan<'_>,
    materials: &Materials,
    warnings: &mut Warnings,
) {
    let names: HashSet<&str> = materials.iter().map(|m| m.name.as_str()).collect();
    for &(name, line) in &found.material_uses {
        if !names.contains(name) {
            warnings.warn(Some(line), || {
                format!(
                    "material `{name}` is not defined in any material library; default colour used"
                )
            });
        }
    }
}
