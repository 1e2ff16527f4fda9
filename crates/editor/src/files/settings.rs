//! The editor settings kept between runs.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::recent::RecentFiles;
use crate::views::{LAYOUT_2X2, ViewKind, ViewMode};

/// The views of the four panes when nothing was saved: the editor's 2x2 layout (front
/// and side above, top below the front, perspective).
pub const DEFAULT_VIEW_KINDS: [ViewKind; 4] = LAYOUT_2X2;

/// The most decimals the inspector shows (f64 has about 16 significant digits).
pub const MAX_INSPECTOR_PRECISION: usize = 15;

/// What one of the four panes shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ViewSettings {
    /// The view's name as [`ViewKind`]'s `Display` writes it (`top`, `front`, `side`,
    /// `persp`, ...).
    #[serde(default)]
    pub kind_name: String,
    /// How the pane draws, stored by [`ViewMode::name`]; a name that is not a mode
    /// reads as the default (shaded), so a hand-edited file cannot fail the whole file.
    #[serde(
        default,
        serialize_with = "mode_to_name",
        deserialize_with = "mode_from_name"
    )]
    pub mode: ViewMode,
    /// The section position in [0, 1]: the fraction of the scene's depth cut away along
    /// the view direction; 0 is no section.
    #[serde(default)]
    pub section: f32,
}

fn mode_to_name<S: Serializer>(mode: &ViewMode, serializer: S) -> Result<S::Ok, S::Error> {
    serializer.serialize_str(mode.name())
}

fn mode_from_name<'de, D: Deserializer<'de>>(deserializer: D) -> Result<ViewMode, D::Error> {
    let name = String::deserialize(deserializer)?;
    Ok(ViewMode::from_name(&name).unwrap_or_default())
}

impl ViewSettings {
    /// A shaded, uncut view of `kind`.
    pub fn new(kind: ViewKind) -> Self {
        Self {
            kind_name: kind.name().to_owned(),
            mode: ViewMode::default(),
            section: 0.0,
        }
    }

    /// The view, if [`ViewSettings::kind_name`] names one.
    pub fn kind(&self) -> Option<ViewKind> {
        self.kind_name.parse().ok()
    }

    /// Replaces what a hand-edited file got wrong with the pane's default: an unknown
    /// view, a section outside [0, 1] (an unknown mode was replaced when read).
    fn clamp(&mut self, slot: usize) {
        self.kind_name = match self.kind() {
            Some(kind) => kind.name().to_owned(),
            None => DEFAULT_VIEW_KINDS[slot.min(3)].name().to_owned(),
        };
        self.section = if self.section.is_finite() {
            self.section.clamp(0.0, 1.0)
        } else {
            0.0
        };
    }
}

/// Reads `views` from a list of any length: missing panes get their defaults, extra
/// entries are ignored, so a hand-edited list cannot fail the whole file.
fn views_from_list<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<[ViewSettings; 4], D::Error> {
    let list = Vec::<ViewSettings>::deserialize(deserializer)?;
    let mut views = default_views();
    for (slot, view) in views.iter_mut().zip(list) {
        *slot = view;
    }
    Ok(views)
}

fn default_views() -> [ViewSettings; 4] {
    DEFAULT_VIEW_KINDS.map(ViewSettings::new)
}

/// The editor settings kept between runs. Missing fields take their defaults and unknown
/// ones are ignored, so files from older and newer versions load. The triangle-selection
/// mode is deliberately not kept: starting in it surprises.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EditorSettings {
    /// Recently opened files.
    pub recent: RecentFiles,
    /// Decimals the inspector shows, at most [`MAX_INSPECTOR_PRECISION`].
    pub inspector_precision: usize,
    /// Whether the orthographic views pan and zoom together.
    pub linked_views: bool,
    /// Grid snap step in scene units (> 0).
    pub grid_snap: f64,
    /// Rotation snap step in degrees, in (0, 180].
    pub angle_snap_degrees: f64,
    /// Object snapping's master switch.
    pub object_snap: bool,
    /// The object snap kinds, by name (`vertex`, `midpoint`, ...; unknown names are
    /// dropped when read).
    pub snap_kinds: Vec<String>,
    /// The object snap tolerance in points, in [1, 100].
    pub snap_tolerance: f64,
    /// Whether orthographic panes snap only to visible surfaces.
    pub snap_visible_only: bool,
    /// Where the vertical split between the left and right panes lies, as a fraction of
    /// the width in [0.1, 0.9].
    pub split_x: f32,
    /// Where the horizontal split between the upper and lower panes lies, as a fraction
    /// of the height in [0.1, 0.9].
    pub split_y: f32,
    /// The pane shown alone (0..4), if one is maximised.
    pub maximised: Option<usize>,
    /// The four panes: upper left, upper right, lower left, lower right.
    #[serde(deserialize_with = "views_from_list")]
    pub views: [ViewSettings; 4],
}

impl Default for EditorSettings {
    fn default() -> Self {
        Self {
            recent: RecentFiles::default(),
            inspector_precision: 4,
            linked_views: true,
            grid_snap: 1.0,
            angle_snap_degrees: 15.0,
            object_snap: true,
            snap_kinds: riss_scene::snap::SnapKinds::default_set()
                .iter()
                .map(|k| k.name().to_owned())
                .collect(),
            snap_tolerance: riss_scene::snap::DEFAULT_SNAP_TOLERANCE,
            snap_visible_only: false,
            split_x: 0.5,
            split_y: 0.5,
            maximised: None,
            views: default_views(),
        }
    }
}

/// Why stored settings could not be read (the editor then starts with the defaults).
#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    /// Not JSON, or a field of the wrong type.
    #[error("cannot read the editor settings: {0}")]
    Json(#[from] serde_json::Error),
}

impl EditorSettings {
    /// The object snap kinds the settings name.
    pub fn snap_kind_set(&self) -> riss_scene::snap::SnapKinds {
        self.snap_kinds
            .iter()
            .filter_map(|name| riss_scene::snap::SnapKind::from_name(name))
            .collect()
    }

    /// Stores a set of object snap kinds by name.
    pub fn set_snap_kinds(&mut self, kinds: riss_scene::snap::SnapKinds) {
        self.snap_kinds = kinds.iter().map(|k| k.name().to_owned()).collect();
    }

    /// The settings as JSON (out-of-range values clamped first, so it always reads back).
    pub fn to_json(&self) -> String {
        let mut clean = self.clone();
        clean.clamp();
        // These types have only string keys and finite numbers after clamping, so
        // serde_json cannot fail; an empty object (all defaults) is the safe fallback.
        serde_json::to_string_pretty(&clean).unwrap_or_else(|_| "{}".to_owned())
    }

    /// Reads settings written by [`EditorSettings::to_json`] or edited by hand: missing
    /// fields take their defaults, unknown ones are ignored and out-of-range values are
    /// clamped, so the layout is always usable.
    pub fn from_json(text: &str) -> Result<Self, SettingsError> {
        let mut settings: Self = serde_json::from_str(text)?;
        settings.clamp();
        Ok(settings)
    }

    /// Brings every value into its range (non-finite numbers take the default).
    pub fn clamp(&mut self) {
        let defaults = Self::default();
        self.recent.normalize();
        self.inspector_precision = self.inspector_precision.min(MAX_INSPECTOR_PRECISION);
        self.grid_snap = if self.grid_snap.is_finite() && self.grid_snap > 0.0 {
            self.grid_snap.clamp(1e-6, 1e6)
        } else {
            defaults.grid_snap
        };
        self.angle_snap_degrees =
            if self.angle_snap_degrees.is_finite() && self.angle_snap_degrees > 0.0 {
                self.angle_snap_degrees.clamp(0.01, 180.0)
            } else {
                defaults.angle_snap_degrees
            };
        self.snap_tolerance = if self.snap_tolerance.is_finite() {
            self.snap_tolerance.clamp(1.0, 100.0)
        } else {
            defaults.snap_tolerance
        };
        self.snap_kinds
            .retain(|name| riss_scene::snap::SnapKind::from_name(name).is_some());
        let split = |value: f32, default: f32| {
            if value.is_finite() {
                value.clamp(0.1, 0.9)
            } else {
                default
            }
        };
        self.split_x = split(self.split_x, defaults.split_x);
        self.split_y = split(self.split_y, defaults.split_y);
        self.maximised = self.maximised.filter(|&i| i < self.views.len());
        for (slot, view) in self.views.iter_mut().enumerate() {
            view.clamp(slot);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::test_support::{OBJ, write};
    use std::path::PathBuf;

    #[test]
    fn settings_round_trip_through_json() {
        let dir = tempfile::tempdir().unwrap();
        let mut settings = EditorSettings::default();
        settings.recent.add(&write(dir.path(), "a.obj", OBJ));
        settings.inspector_precision = 6;
        settings.linked_views = false;
        settings.grid_snap = 0.25;
        settings.angle_snap_degrees = 5.0;
        settings.split_x = 0.3;
        settings.split_y = 0.7;
        settings.maximised = Some(3);
        settings.views[1].mode = ViewMode::XRay;
        settings.views[2].section = 0.4;
        let back = EditorSettings::from_json(&settings.to_json()).unwrap();
        assert_eq!(back, settings);
        assert_eq!(
            EditorSettings::from_json(&EditorSettings::default().to_json()).unwrap(),
            EditorSettings::default()
        );
    }

    #[test]
    fn defaults_are_the_documented_ones() {
        let settings = EditorSettings::default();
        assert_eq!(settings.inspector_precision, 4);
        assert!(settings.linked_views);
        assert_eq!(settings.grid_snap, 1.0);
        assert_eq!(settings.angle_snap_degrees, 15.0);
        assert_eq!((settings.split_x, settings.split_y), (0.5, 0.5));
        assert_eq!(settings.maximised, None);
        let names: Vec<&str> = settings
            .views
            .iter()
            .map(|v| v.kind_name.as_str())
            .collect();
        assert_eq!(names, ["front", "side", "top", "persp"]);
        assert!(settings.views.iter().all(|v| v.mode == ViewMode::Shaded));
        assert_eq!(settings.views[3].kind(), Some(ViewKind::Perspective));
    }

    #[test]
    fn out_of_range_settings_are_clamped() {
        let text = r#"{
            "inspector_precision": 99,
            "grid_snap": -2,
            "angle_snap_degrees": 720,
            "split_x": 0.0,
            "split_y": 5.5,
            "maximised": 7,
            "views": [
                {"kind_name": "Grundriss", "mode": "X-Ray", "section": 3},
                {"kind_name": "sideways", "mode": "cartoon", "section": -1}
            ],
            "recent": ["/a.obj", "/a.obj", "/b.obj"]
        }"#;
        let settings = EditorSettings::from_json(text).unwrap();
        assert_eq!(settings.inspector_precision, MAX_INSPECTOR_PRECISION);
        assert_eq!(settings.grid_snap, 1.0);
        assert_eq!(settings.angle_snap_degrees, 180.0);
        assert_eq!(settings.split_x, 0.1);
        assert_eq!(settings.split_y, 0.9);
        assert_eq!(settings.maximised, None);
        assert_eq!(settings.views[0].kind_name, "top");
        assert_eq!(settings.views[0].mode, ViewMode::XRay);
        assert_eq!(settings.views[0].section, 1.0);
        // An unknown view falls back to the pane's default (pane 1: the side view).
        assert_eq!(settings.views[1].kind_name, "side");
        assert_eq!(settings.views[1].mode, ViewMode::Shaded);
        assert_eq!(settings.views[1].section, 0.0);
        // Missing panes keep theirs.
        assert_eq!(settings.views[3], ViewSettings::new(ViewKind::Perspective));
        assert_eq!(
            settings.recent.entries(),
            &[PathBuf::from("/a.obj"), PathBuf::from("/b.obj")]
        );

        // Non-finite values never reach the JSON, so it reads back.
        let bad = EditorSettings {
            split_x: f32::NAN,
            grid_snap: f64::INFINITY,
            ..EditorSettings::default()
        };
        let back = EditorSettings::from_json(&bad.to_json()).unwrap();
        assert_eq!(back, EditorSettings::default());
    }

    #[test]
    fn partial_and_unknown_fields_still_load() {
        let settings =
            EditorSettings::from_json(r#"{"linked_views": false, "from_the_future": [1, 2]}"#)
                .unwrap();
        assert!(!settings.linked_views);
        assert_eq!(settings.inspector_precision, 4);
        assert_eq!(settings.views, EditorSettings::default().views);

        let settings =
            EditorSettings::from_json(r#"{"views": [{"kind_name": "left"}, {}]}"#).unwrap();
        assert_eq!(settings.views[0].kind_name, "left");
        assert_eq!(settings.views[0].mode, ViewMode::Shaded);
        assert_eq!(settings.views[1].kind_name, "side");

        assert_eq!(
            EditorSettings::from_json("{}").unwrap(),
            EditorSettings::default()
        );
        assert!(EditorSettings::from_json("not json").is_err());
        assert!(EditorSettings::from_json(r#"{"split_x": "wide"}"#).is_err());
    }
}
