//! The one path policy for files a model names: OBJ `mtllib` libraries and glTF buffer
//! URIs (after percent-decoding) are both resolved here, so that a file can make riss
//! read only files inside its own folder.
//!
//! A name is split at `/` and at `\` (Windows separators, common in OBJ files written on
//! Windows); `.` and `..` are resolved lexically. Refused: absolute paths (a leading
//! separator or a drive letter), a `..` that climbs out of the folder, `:` in any segment
//! (a drive letter, a URI scheme, or an NTFS alternate data stream such as
//! `model.mtl:hidden`), NUL characters, and names that leave no file name. The check is
//! on the name alone: a symbolic link inside the folder is followed.

use std::path::{Path, PathBuf};

/// Why a path named in a model file is not opened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub(crate) enum Refused {
    /// The path is absolute (`/etc/passwd`, `\share`, `C:\models`).
    #[error("absolute paths may not be read")]
    Absolute,
    /// A `..` climbs out of the model's folder.
    #[error("it leads out of the model's folder")]
    LeavesFolder,
    /// A segment contains `:`.
    #[error("':' in a path segment")]
    Colon,
    /// The path contains a NUL character.
    #[error("it contains a NUL character")]
    Nul,
    /// Nothing is left once `.` and empty segments are dropped.
    #[error("it names no file")]
    NoFile,
}

/// Resolves `name`, a relative path written in a model file, inside `folder`, or says why
/// it is refused (see the module documentation for the policy).
pub(crate) fn resolve_in(folder: &Path, name: &str) -> Result<PathBuf, Refused> {
    if name.contains('\0') {
        return Err(Refused::Nul);
    }
    let bytes = name.as_bytes();
    let drive_letter = bytes.len() >= 2 && bytes[0].is_ascii_alphabetic() && bytes[1] == b':';
    if name.starts_with(['/', '\\']) || drive_letter {
        return Err(Refused::Absolute);
    }
    let mut parts: Vec<&str> = Vec::new();
    for part in name.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => {
                if parts.pop().is_none() {
                    return Err(Refused::LeavesFolder);
                }
            }
            _ if part.contains(':') => return Err(Refused::Colon),
            part => parts.push(part),
        }
    }
    if parts.is_empty() {
        return Err(Refused::NoFile);
    }
    let mut file = folder.to_path_buf();
    file.extend(parts);
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_stay_inside_the_folder() {
        let dir = Path::new("/models/a");
        assert_eq!(
            resolve_in(dir, "x.mtl").unwrap(),
            Path::new("/models/a/x.mtl")
        );
        assert_eq!(
            resolve_in(dir, "sub\\x.mtl").unwrap(),
            Path::new("/models/a/sub/x.mtl")
        );
        assert_eq!(
            resolve_in(dir, "./sub/../x.mtl").unwrap(),
            Path::new("/models/a/x.mtl")
        );
        let refused = |name| resolve_in(dir, name).unwrap_err();
        assert_eq!(refused("../x.mtl"), Refused::LeavesFolder);
        assert_eq!(refused("sub/../../x.mtl"), Refused::LeavesFolder);
        assert_eq!(refused("..\\..\\etc\\passwd"), Refused::LeavesFolder);
        assert_eq!(refused("/etc/passwd"), Refused::Absolute);
        assert_eq!(refused("\\\\server\\share\\x.mtl"), Refused::Absolute);
        assert_eq!(refused("C:\\models\\x.mtl"), Refused::Absolute);
        assert_eq!(refused("sub/x.mtl:stream"), Refused::Colon);
        assert_eq!(refused("sub/c:/x.mtl"), Refused::Colon);
        assert_eq!(refused("x\0.mtl"), Refused::Nul);
        assert_eq!(refused("."), Refused::NoFile);
        assert_eq!(refused(""), Refused::NoFile);
    }
}
