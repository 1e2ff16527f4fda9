//! Node selection: click picking that cycles through what lies behind on repeated clicks,
//! Shift to add, Ctrl to toggle, and box selection.

use glam::DVec2;
use riss_scene::selection::{RectMode, RectQuery, kept_triangle_count, triangles_in_rect};
use riss_scene::{Hit, NodeId, Scene};

/// How a click or box combines with the current selection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SelectOp {
    /// Plain click: select only this.
    Replace,
    /// Shift: add to the selection.
    Add,
    /// Ctrl: toggle membership.
    Toggle,
}

/// How far (pixels) a second click may be from the first and still count as "the same
/// spot" for cycling.
pub const CYCLE_RADIUS_PX: f64 = 3.0;

/// Remembers the last click so that clicking again at the same spot selects the next
/// node behind the previous one.
#[derive(Debug, Clone, Default)]
pub struct ClickCycler {
    last: Option<(DVec2, Vec<NodeId>, usize)>,
}

impl ClickCycler {
    /// A cycler with no history.
    pub fn new() -> Self {
        Self::default()
    }

    /// The node a click at `cursor` selects, given every hit under it (nearest first, as
    /// [`Scene::pick_all`] returns them): the nearest node, or — when this click is at
    /// the same spot as the last one and sees the same nodes — the next node behind
    /// the one selected then, wrapping around.
    pub fn click(&mut self, cursor: DVec2, hits: &[Hit]) -> Option<NodeId> {
        let mut nodes: Vec<NodeId> = Vec::new();
        for hit in hits {
            if !nodes.contains(&hit.node) {
                nodes.push(hit.node);
            }
        }
        if nodes.is_empty() {
            self.last = None;
            return None;
        }
        let index = match &self.last {
            Some((at, previous, index))
                if at.distance(cursor) <= CYCLE_RADIUS_PX && *previous == nodes =>
            {
                (index + 1) % nodes.len()
            }
            _ => 0,
        };
        let chosen = nodes[index];
        self.last = Some((cursor, nodes, index));
        Some(chosen)
    }

    /// Forgets the last click (after the scene changed, or the cursor left the view).
    pub fn reset(&mut self) {
        self.last = None;
    }
}

/// The selection after clicking `clicked` (or empty space) with `op`. The last entry is
/// the active node.
pub fn apply_click(selected: &[NodeId], clicked: Option<NodeId>, op: SelectOp) -> Vec<NodeId> {
    apply_many(selected, &clicked.into_iter().collect::<Vec<_>>(), op)
}

/// The selection after a box (or click) chose `chosen` with `op`.
pub fn apply_many(selected: &[NodeId], chosen: &[NodeId], op: SelectOp) -> Vec<NodeId> {
    match op {
        SelectOp::Replace => chosen.to_vec(),
        SelectOp::Add => {
            let mut out: Vec<NodeId> = selected
                .iter()
                .copied()
                .filter(|id| !chosen.contains(id))
                .collect();
            out.extend_from_slice(chosen);
            out
        }
        SelectOp::Toggle => {
            let mut out: Vec<NodeId> = selected
                .iter()
                .copied()
                .filter(|id| !chosen.contains(id))
                .collect();
            out.extend(chosen.iter().copied().filter(|id| !selected.contains(id)));
            out
        }
    }
}

/// The shown nodes that a box selects (`query`'s rectangle in its view; its
/// `visible_only` is not used): with [`RectMode::Inside`] nodes whose every triangle lies
/// inside, with [`RectMode::Touching`] nodes with any triangle touching it; in depth-first
/// order. The query's section plane counts as in click picking: what it cuts away whole is
/// not there (a node cut away whole is never selected; a node cut in part is inside when
/// what is left of it is).
pub fn nodes_in_rect(scene: &Scene, query: &RectQuery) -> Vec<NodeId> {
    let query = RectQuery {
        visible_only: false,
        ..*query
    };
    scene
        .depth_first()
        .into_iter()
        .map(|(id, _)| id)
        .filter(|&id| {
            let Some(node) = scene.node(id) else {
                return false;
            };
            if !node.effectively_visible() {
                return false;
            }
            let kept = kept_triangle_count(scene, id, &query.options);
            if kept == 0 {
                return false;
            }
            let chosen = triangles_in_rect(scene, id, &query);
            match query.mode {
                RectMode::Inside => chosen.len() == kept,
                RectMode::Touching => !chosen.is_empty(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::{SceneSource, load_scene};
    use crate::views::{ViewKind, frame_all};
    use glam::DVec3;
    use riss_math::{Ray, Viewport};
    use riss_scene::PickOptions;

    #[test]
    fn repeated_clicks_cycle_through_what_lies_behind() {
        let scene = load_scene(&SceneSource::Default).unwrap().scene;
        // Straight down through the shoulder, the column and the base plate.
        let ray = Ray::new(DVec3::new(0.0, 5.0, 0.0), DVec3::NEG_Y).unwrap();
        let hits = scene.pick_all(&ray, &PickOptions::default());
        let names: Vec<String> = {
            let mut seen = Vec::new();
            for h in &hits {
                let path = scene.path(h.node).unwrap();
                if !seen.contains(&path) {
                    seen.push(path);
                }
            }
            seen
        };
        assert!(names.len() >= 3, "{names:?}");
        let mut cycler = ClickCycler::new();
        let spot = DVec2::new(100.0, 100.0);
        let first = cycler.click(spot, &hits).unwrap();
        assert_eq!(scene.path(first).unwrap(), names[0]);
        let second = cycler.click(spot + DVec2::new(1.0, 1.0), &hits).unwrap();
        assert_eq!(scene.path(second).unwrap(), names[1]);
        for _ in 2..names.len() {
            cycler.click(spot, &hits);
        }
        assert_eq!(cycler.click(spot, &hits), Some(first), "wraps around");
        // Moving away starts over at the nearest.
        cycler.click(spot, &hits);
        assert_eq!(
            cycler.click(spot + DVec2::new(10.0, 0.0), &hits),
            Some(first)
        );
        assert_eq!(cycler.click(spot, &[]), None);
    }

    #[test]
    fn modifiers_combine_selections() {
        let (a, b, c) = (
            NodeId::from_index(1),
            NodeId::from_index(2),
            NodeId::from_index(3),
        );
        assert_eq!(apply_click(&[a, b], Some(c), SelectOp::Replace), vec![c]);
        assert_eq!(apply_click(&[a, b], None, SelectOp::Replace), vec![]);
        assert_eq!(
            apply_click(&[a, b], Some(a), SelectOp::Add),
            vec![b, a],
            "re-adding makes it active"
        );
        assert_eq!(apply_click(&[a, b], Some(a), SelectOp::Toggle), vec![b]);
        assert_eq!(
            apply_click(&[a, b], Some(c), SelectOp::Toggle),
            vec![a, b, c]
        );
        assert_eq!(apply_click(&[a, b], None, SelectOp::Add), vec![a, b]);
    }

    #[test]
    fn box_selects_nodes_inside_or_touching() {
        let scene = load_scene(&SceneSource::Default).unwrap().scene;
        let viewport = Viewport::full(800.0, 600.0);
        let camera = frame_all(ViewKind::Top, scene.visible_world_aabb(), 800, 600);
        let everything = nodes_in_rect(
            &scene,
            &RectQuery::new(camera, viewport, DVec2::ZERO, DVec2::new(800.0, 600.0)),
        );
        let shown = scene
            .nodes()
            .filter(|(_, n)| n.effectively_visible() && n.mesh().is_some())
            .count();
        assert_eq!(
            everything.len(),
            shown,
            "frame all shows every node inside the view"
        );
        // A small box around the column's centre in the top view touches the column
        // and the plate below it, but holds none of them wholly.
        let centre = camera
            .project_to_pixel(DVec3::new(0.0, 1.0, 0.0), &viewport)
            .unwrap()
            .truncate();
        let small = RectQuery::new(camera, viewport, centre - 2.0, centre + 2.0);
        let touching = nodes_in_rect(
            &scene,
            &RectQuery {
                mode: RectMode::Touching,
                ..small
            },
        );
        let paths: Vec<String> = touching.iter().map(|&id| scene.path(id).unwrap()).collect();
        assert!(paths.iter().any(|p| p.ends_with("/column")), "{paths:?}");
        assert!(
            paths.iter().any(|p| p.ends_with("/base_plate")),
            "{paths:?}"
        );
        assert!(!paths.iter().any(|p| p.contains("bolt")), "{paths:?}");
        let inside = nodes_in_rect(&scene, &small);
        assert!(inside.is_empty(), "{inside:?}");
    }
}
