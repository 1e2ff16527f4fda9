//! Loading a scene: a file through [`riss_scene::import::import_file`], or the default
//! scene compiled into the binary, timed in two parts.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use riss_scene::Scene;
use riss_scene::import::{ImportWarning, ImportedScene};

use crate::Error;

/// The default scene (`assets/default_scene.gltf`, made by
/// `scripts/make_default_scene.py`), compiled into the binary.
pub const DEFAULT_SCENE_GLTF: &[u8] = include_bytes!("../../../../assets/default_scene.gltf");

/// The name the default scene goes by in messages.
pub const DEFAULT_SCENE_NAME: &str = "default_scene.gltf";

/// Where a scene comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SceneSource {
    /// The embedded default scene.
    Default,
    /// A file (`.obj`, `.gltf`, `.glb`, `.stl`, or an STL without a known extension).
    File(PathBuf),
}

impl SceneSource {
    /// `-` and `default` name the embedded default scene; anything else is a path.
    pub fn from_arg(arg: &str) -> Self {
        if arg == "-" || arg.eq_ignore_ascii_case("default") {
            SceneSource::Default
        } else {
            SceneSource::File(PathBuf::from(arg))
        }
    }

    /// The name used in messages and output: the path as given, or
    /// [`DEFAULT_SCENE_NAME`].
    pub fn label(&self) -> String {
        match self {
            SceneSource::Default => DEFAULT_SCENE_NAME.to_owned(),
            SceneSource::File(path) => path.display().to_string(),
        }
    }
}

/// A loaded scene with what its loading reported.
#[derive(Debug)]
pub struct LoadedScene {
    /// Where it came from.
    pub source: SceneSource,
    /// The scene graph, with world boxes and BVHs built.
    pub scene: Scene,
    /// Problems the importer worked around.
    pub warnings: Vec<ImportWarning>,
    /// Time to read and parse the file into an [`ImportedScene`] (triangulation and
    /// normals included).
    pub parse_time: Duration,
    /// Time of [`Scene::from_imported`]: meshes with their BVHs, nodes, world transforms
    /// and boxes, and the top-level BVH. riss-scene does not time the BVHs apart.
    pub build_time: Duration,
}

/// Imports the default scene without building a scene graph.
pub fn import_default_scene() -> Result<ImportedScene, Error> {
    Ok(riss_scene::import::gltf::import_gltf_bytes(
        Path::new(DEFAULT_SCENE_NAME),
        DEFAULT_SCENE_GLTF,
        None,
    )?)
}

/// Loads a scene and times the two steps.
pub fn load_scene(source: &SceneSource) -> Result<LoadedScene, Error> {
    let start = Instant::now();
    let imported = match source {
        SceneSource::Default => import_default_scene()?,
        SceneSource::File(path) => riss_scene::import::import_file(path)?,
    };
    let parse_time = start.elapsed();
    let warnings = imported.warnings.clone();
    let start = Instant::now();
    let scene = Scene::from_imported(imported).map_err(|source_error| Error::BuildScene {
        path: PathBuf::from(source.label()),
        source: source_error,
    })?;
    let build_time = start.elapsed();
    Ok(LoadedScene {
        source: source.clone(),
        scene,
        warnings,
        parse_time,
        build_time,
    })
}
