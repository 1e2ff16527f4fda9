//! The view area: four panes in a 2x2 layout with draggable splitters (or one maximised),
//! each with a header (view kind, mode, section slider, maximise) and its 3D image, and
//! the mouse input of each pane turned into editor calls.

use std::sync::Arc;

use glam::{DVec2, DVec3};
use riss_editor::ViewMode;
use riss_render::{DrawList, PixelRect, View};

use crate::ui::gpu::PaneCallback;
use riss_editor::state::{DragTool, EditorState, Modifiers, SelectionMode};
use riss_editor::transform_tool::ToolKind;
use riss_editor::views::ViewKind;

/// Height of a pane's header (points).
pub const HEADER_HEIGHT: f32 = 24.0;
/// Splitter grab width (points).
const SPLITTER: f32 = 6.0;

/// Layout and drag state of the view area that lives across frames.
#[derive(Debug, Clone)]
pub struct ViewArea {
    /// Vertical splitter position, fraction of the width.
    pub split_x: f32,
    /// Horizontal splitter position, fraction of the height.
    pub split_y: f32,
    drag: Option<PaneDrag>,
    last_hover: Option<(usize, DVec2)>,
    last_tool_pointer: Option<egui::Pos2>,
}

impl Default for ViewArea {
    fn default() -> Self {
        Self {
            split_x: 0.5,
            split_y: 0.5,
            drag: None,
            last_hover: None,
            last_tool_pointer: None,
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum PaneDrag {
    Box {
        pane: usize,
        start: DVec2,
        end: DVec2,
    },
    Tool,
    Navigate,
}

/// The display name of a view kind in a header (German name first for the three
/// classic views, as the drawing tradition names them).
pub fn view_title(kind: ViewKind) -> &'static str {
    match kind {
        ViewKind::Top => "Grundriss (Top)",
        ViewKind::Bottom => "Bottom",
        ViewKind::Front => "Aufriss (Front)",
        ViewKind::Back => "Back",
        ViewKind::Side => "Kreuzriss (Side)",
        ViewKind::OppositeSide => "Left",
        ViewKind::Perspective => "Perspective",
        ViewKind::Isometric => "Isometric",
        ViewKind::Dimetric => "Dimetric",
        ViewKind::Trimetric => "Trimetric",
        ViewKind::Cavalier => "Cavalier (oblique)",
        ViewKind::Cabinet => "Cabinet (oblique)",
    }
}

/// The panes' rectangles in `area`: four quadrants split at the splitters, or one
/// maximised pane filling it.
pub fn pane_rects(
    area: egui::Rect,
    split: (f32, f32),
    maximised: Option<usize>,
) -> [Option<egui::Rect>; 4] {
    if let Some(index) = maximised {
        let mut rects = [None; 4];
        rects[index.min(3)] = Some(area);
        return rects;
    }
    let x = area.left() + area.width() * split.0;
    let y = area.top() + area.height() * split.1;
    let half = SPLITTER * 0.5;
    [
        Some(egui::Rect::from_min_max(
            area.min,
            egui::pos2(x - half, y - half),
        )),
        Some(egui::Rect::from_min_max(
            egui::pos2(x + half, area.top()),
            egui::pos2(area.right(), y - half),
        )),
        Some(egui::Rect::from_min_max(
            egui::pos2(area.left(), y + half),
            egui::pos2(x - half, area.bottom()),
        )),
        Some(egui::Rect::from_min_max(
            egui::pos2(x + half, y + half),
            area.max,
        )),
    ]
}

fn to_dvec(p: egui::Pos2, origin: egui::Pos2) -> DVec2 {
    DVec2::new(f64::from(p.x - origin.x), f64::from(p.y - origin.y))
}

fn modifiers(ui: &egui::Ui) -> Modifiers {
    let m = ui.input(|i| i.modifiers);
    Modifiers {
        shift: m.shift,
        ctrl: m.command,
        alt: m.alt,
    }
}

/// Draws the view area into `ui`'s remaining space and handles its input. `list` is the
/// scene's draw list for this revision; `gpu_ready` says whether the views can be drawn
/// (otherwise each pane shows `gpu_error`).
pub fn show(
    ui: &mut egui::Ui,
    state: &mut EditorState,
    area_state: &mut ViewArea,
    list: Option<(u64, Arc<DrawList>)>,
    gpu_error: Option<&str>,
) {
    let area = ui.available_rect_before_wrap();
    ui.allocate_rect(area, egui::Sense::hover());
    if state.maximised.is_none() {
        splitters(ui, area, area_state);
    }
    let rects = pane_rects(
        area,
        (area_state.split_x, area_state.split_y),
        state.maximised,
    );
    let mut hovered_any = false;
    for (index, rect) in rects.into_iter().enumerate() {
        let Some(rect) = rect else {
            continue;
        };
        hovered_any |= pane(ui, state, area_state, index, rect, list.clone(), gpu_error);
    }
    if !hovered_any && area_state.last_hover.take().is_some() && area_state.drag.is_none() {
        state.hover_none();
    }
    // A tool started in one pane follows the cursor over the rest of the window too, in
    // its own pane's pixels (beyond its edges).
    let pointer = ui.input(|i| i.pointer.hover_pos());
    if let Some((tool_pane, _)) = state.tool_pivot()
        && let Some(Some(rect)) = rects.get(tool_pane)
        && let Some(pos) = pointer
        && area_state.last_tool_pointer != Some(pos)
    {
        area_state.last_tool_pointer = Some(pos);
        let view_origin = rect.min + egui::vec2(0.0, HEADER_HEIGHT);
        let inside = egui::Rect::from_min_max(view_origin, rect.max).contains(pos);
        if !inside && area_state.drag.is_none() {
            state.tool_update(to_dvec(pos, view_origin));
        }
    }
}

fn splitters(ui: &mut egui::Ui, area: egui::Rect, area_state: &mut ViewArea) {
    let x = area.left() + area.width() * area_state.split_x;
    let y = area.top() + area.height() * area_state.split_y;
    let vertical = egui::Rect::from_center_size(
        egui::pos2(x, area.center().y),
        egui::vec2(SPLITTER, area.height()),
    );
    let horizontal = egui::Rect::from_center_size(
        egui::pos2(area.center().x, y),
        egui::vec2(area.width(), SPLITTER),
    );
    let v = ui
        .interact(vertical, ui.scope_id().with("split x"), egui::Sense::drag())
        .on_hover_cursor(egui::CursorIcon::ResizeHorizontal);
    let h = ui
        .interact(
            horizontal,
            ui.scope_id().with("split y"),
            egui::Sense::drag(),
        )
        .on_hover_cursor(egui::CursorIcon::ResizeVertical);
    if v.dragged() && area.width() > 0.0 {
        area_state.split_x = (area_state.split_x + v.drag_delta().x / area.width()).clamp(0.1, 0.9);
    }
    if h.dragged() && area.height() > 0.0 {
        area_state.split_y =
            (area_state.split_y + h.drag_delta().y / area.height()).clamp(0.1, 0.9);
    }
    if v.double_clicked() || h.double_clicked() {
        area_state.split_x = 0.5;
        area_state.split_y = 0.5;
    }
    ui.painter()
        .rect_filled(vertical, 0.0, ui.visuals().extreme_bg_color);
    ui.painter()
        .rect_filled(horizontal, 0.0, ui.visuals().extreme_bg_color);
}

/// One pane; returns whether the pointer is over its view.
fn pane(
    ui: &mut egui::Ui,
    state: &mut EditorState,
    area_state: &mut ViewArea,
    index: usize,
    rect: egui::Rect,
    list: Option<(u64, Arc<DrawList>)>,
    gpu_error: Option<&str>,
) -> bool {
    let header = egui::Rect::from_min_size(rect.min, egui::vec2(rect.width(), HEADER_HEIGHT));
    let view_rect = egui::Rect::from_min_max(egui::pos2(rect.left(), header.bottom()), rect.max);
    pane_header(ui, state, index, header);
    if view_rect.width() < 2.0 || view_rect.height() < 2.0 {
        return false;
    }
    let size = DVec2::new(f64::from(view_rect.width()), f64::from(view_rect.height()));
    state.set_pane_size(index, size);

    let response = ui.interact(
        view_rect,
        ui.scope_id().with(("pane", index)),
        egui::Sense::click_and_drag(),
    );

    // The 3D image.
    let ppp = ui.ctx().pixels_per_point();
    let pixels = [
        (view_rect.width() * ppp).round().max(1.0) as u32,
        (view_rect.height() * ppp).round().max(1.0) as u32,
    ];
    match (list, gpu_error) {
        (Some((revision, list)), None) => {
            let p = state.panes[index];
            let mut view = View::new(p.view.camera, PixelRect::full(pixels[0], pixels[1]));
            view.mode = crate::ui::gpu::render_mode(p.mode);
            view.section = state.section_plane(index);
            ui.painter().add(egui_wgpu::Callback::new_paint_callback(
                view_rect,
                PaneCallback {
                    pane: index,
                    // The revision the list was built for: a pane drawn after a click
                    // in an earlier pane must not label the old list as new.
                    revision,
                    list,
                    view,
                    size: pixels,
                },
            ));
        }
        (_, error) => {
            ui.painter()
                .rect_filled(view_rect, 0.0, ui.visuals().extreme_bg_color);
            ui.painter().text(
                view_rect.center(),
                egui::Align2::CENTER_CENTER,
                error.unwrap_or("The views cannot be drawn on this GPU."),
                egui::FontId::proportional(13.0),
                ui.visuals().error_fg_color,
            );
        }
    }

    let origin = view_rect.min;
    let pointer = response.hover_pos();
    if let Some(pos) = pointer {
        let pixel = to_dvec(pos, origin);
        if area_state.last_hover != Some((index, pixel)) {
            area_state.last_hover = Some((index, pixel));
            state.hover(index, pixel);
        }
    }
    handle_pointer(ui, state, area_state, index, &response, origin);
    overlays(ui, state, area_state, index, view_rect);
    pointer.is_some()
}

fn pane_header(ui: &mut egui::Ui, state: &mut EditorState, index: usize, header: egui::Rect) {
    ui.painter()
        .rect_filled(header, 0.0, ui.visuals().faint_bg_color);
    let mut child = ui.new_child(
        egui::UiBuilder::new()
            .max_rect(header.shrink2(egui::vec2(4.0, 1.0)))
            .layout(egui::Layout::left_to_right(egui::Align::Center))
            .id_salt(("pane header", index)),
    );
    let ui = &mut child;
    let kind = state.panes[index].view.kind;
    let mut chosen = kind;
    egui::ComboBox::from_id_salt(("view kind", index))
        .selected_text(view_title(kind))
        .width(130.0)
        .show_ui(ui, |ui| {
            for k in ViewKind::ALL {
                ui.selectable_value(&mut chosen, k, view_title(k));
            }
        })
        .response
        .on_hover_text("View");
    if chosen != kind {
        state.set_view_kind(index, chosen);
    }
    let projection_label = if state.panes[index].view.camera.is_orthographic() {
        "Ortho"
    } else {
        "Persp"
    };
    if ui
        .small_button(projection_label)
        .on_hover_text("Switch orthographic / perspective (5)")
        .clicked()
    {
        state.toggle_projection(index);
    }
    let mode = state.panes[index].mode;
    let mut chosen_mode = mode;
    egui::ComboBox::from_id_salt(("view mode", index))
        .selected_text(mode.label())
        .width(80.0)
        .show_ui(ui, |ui| {
            for m in ViewMode::ALL {
                ui.selectable_value(&mut chosen_mode, m, m.label());
            }
        })
        .response
        .on_hover_text("Render mode");
    if chosen_mode != mode {
        state.set_render_mode(index, chosen_mode);
    }
    let mut section = state.panes[index].section;
    let slider = ui
        .add(
            egui::Slider::new(&mut section, 0.0..=1.0)
                .show_value(false)
                .text("Section"),
        )
        .on_hover_text("Moves the near plane into the model; picking ignores what it cuts away");
    if slider.changed() {
        state.set_section(index, section);
    }
    ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
        // Plain text: egui's bundled fonts have no window-control glyphs.
        let label = if state.maximised.is_some() {
            "Restore"
        } else {
            "Max"
        };
        if ui
            .small_button(label)
            .on_hover_text("Maximise / restore (Ctrl+Space)")
            .clicked()
        {
            state.toggle_maximised(index);
        }
    });
}

fn handle_pointer(
    ui: &egui::Ui,
    state: &mut EditorState,
    area_state: &mut ViewArea,
    index: usize,
    response: &egui::Response,
    origin: egui::Pos2,
) {
    let mods = modifiers(ui);
    let pixel_of = |p: egui::Pos2| to_dvec(p, origin);
    state.set_ctrl_held(mods.ctrl);

    // Zoom to the cursor with the wheel.
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0
            && let Some(pos) = response.hover_pos()
        {
            let factor = (f64::from(scroll) * 0.0025).exp();
            state.zoom(index, pixel_of(pos), factor);
        }
    }

    // Clicks.
    if response.clicked_by(egui::PointerButton::Primary)
        && let Some(pos) = response.interact_pointer_pos()
    {
        state.click(index, pixel_of(pos), mods);
    }
    if response.clicked_by(egui::PointerButton::Secondary)
        && let Some(pos) = response.interact_pointer_pos()
    {
        if state.tool_active() {
            state.cancel_tool();
        } else if mods.shift {
            state.place_cursor(index, pixel_of(pos));
        }
    }

    // Drags: primary selects or transforms; middle and secondary navigate.
    if response.drag_started_by(egui::PointerButton::Primary)
        && let Some(pos) = ui.input(|i| i.pointer.press_origin())
    {
        let start = pixel_of(pos);
        if state.tool_active() {
            area_state.drag = Some(PaneDrag::Tool);
        } else {
            let kind = match state.drag_tool {
                DragTool::Move => Some(ToolKind::Move),
                DragTool::Rotate => Some(ToolKind::Rotate),
                DragTool::Scale => Some(ToolKind::Scale),
                DragTool::Select => {
                    // Dragging a selected node moves it (object mode).
                    let on_selected = state.mode == SelectionMode::Objects
                        && !mods.shift
                        && !mods.ctrl
                        && state
                            .hits(index, start)
                            .first()
                            .is_some_and(|h| state.doc.selected.contains(&h.node));
                    on_selected.then_some(ToolKind::Move)
                }
            };
            let started = kind.is_some_and(|kind| state.begin_tool(kind, index, start, true));
            area_state.drag = Some(if started {
                PaneDrag::Tool
            } else {
                PaneDrag::Box {
                    pane: index,
                    start,
                    end: start,
                }
            });
        }
    }
    if response.dragged_by(egui::PointerButton::Primary)
        && let Some(pos) = response.interact_pointer_pos()
    {
        match &mut area_state.drag {
            Some(PaneDrag::Box { end, .. }) => *end = pixel_of(pos),
            Some(PaneDrag::Tool) => state.tool_update(pixel_of(pos)),
            _ => {}
        }
    }
    if response.drag_stopped_by(egui::PointerButton::Primary) {
        match area_state.drag.take() {
            Some(PaneDrag::Box { pane, start, end }) if start.distance(end) > 2.0 => {
                state.box_select(pane, start, end, mods);
            }
            Some(PaneDrag::Tool) if state.tool_from_drag() => state.tool_confirm(),
            _ => {}
        }
    }
    for button in [egui::PointerButton::Middle, egui::PointerButton::Secondary] {
        if response.dragged_by(button) {
            area_state.drag = Some(PaneDrag::Navigate);
            let delta = response.drag_delta();
            let delta = DVec2::new(f64::from(delta.x), f64::from(delta.y));
            let orthographic = state.panes[index].view.camera.is_orthographic()
                && state.panes[index].view.kind.is_orthographic();
            if orthographic || mods.shift {
                state.pan(index, delta);
            } else {
                state.orbit(index, delta);
            }
        }
        if response.drag_stopped_by(button) {
            area_state.drag = None;
        }
    }
}

/// Projects a world point into a pane (points relative to the view's top-left).
fn screen_of(state: &EditorState, index: usize, world: DVec3) -> Option<DVec2> {
    let p = &state.panes[index];
    let projected = p.view.camera.project_to_pixel(world, &p.viewport())?;
    (projected.z >= 0.0 && projected.z <= 1.0).then(|| projected.truncate())
}

/// A snap marker: a square for vertices and box points, a triangle for midpoints, a
/// circle for centres and origins, an X for intersections, a right angle for
/// perpendiculars, an hourglass for edges, a diamond for faces, a plus for the grid and
/// the 3D cursor (after the shapes CAD users know).
fn draw_snap_marker(
    painter: &egui::Painter,
    p: egui::Pos2,
    kind: riss_scene::snap::SnapKind,
    stroke: egui::Stroke,
) {
    use riss_scene::snap::SnapKind as K;
    let r = 6.0;
    let at = |x: f32, y: f32| p + egui::vec2(x, y);
    let poly = |points: Vec<egui::Pos2>| {
        painter.add(egui::Shape::closed_line(points, stroke));
    };
    match kind {
        K::Vertex | K::Box => {
            painter.rect_stroke(
                egui::Rect::from_center_size(p, egui::vec2(2.0 * r, 2.0 * r)),
                0.0,
                stroke,
                egui::StrokeKind::Middle,
            );
        }
        K::Midpoint => poly(vec![at(0.0, -r), at(r, r * 0.8), at(-r, r * 0.8)]),
        K::Centre | K::Origin => {
            painter.circle_stroke(p, r, stroke);
        }
        K::Intersection => {
            painter.line_segment([at(-r, -r), at(r, r)], stroke);
            painter.line_segment([at(-r, r), at(r, -r)], stroke);
        }
        K::Perpendicular => {
            painter.line_segment([at(-r, -r), at(-r, r)], stroke);
            painter.line_segment([at(-r, r), at(r, r)], stroke);
            painter.line_segment([at(-r, 0.0), at(0.0, 0.0)], stroke);
            painter.line_segment([at(0.0, 0.0), at(0.0, r)], stroke);
        }
        K::Edge => poly(vec![at(-r, -r), at(r, -r), at(-r, r), at(r, r)]),
        K::Face => poly(vec![at(0.0, -r), at(r, 0.0), at(0.0, r), at(-r, 0.0)]),
        K::Grid | K::Cursor => {
            painter.line_segment([at(-r, 0.0), at(r, 0.0)], stroke);
            painter.line_segment([at(0.0, -r), at(0.0, r)], stroke);
        }
    }
}

fn overlays(
    ui: &egui::Ui,
    state: &EditorState,
    area_state: &ViewArea,
    index: usize,
    rect: egui::Rect,
) {
    let painter = ui.painter().with_clip_rect(rect);
    let to_screen = |p: DVec2| rect.min + egui::vec2(p.x as f32, p.y as f32);
    // The view's name in its corner.
    painter.text(
        rect.left_top() + egui::vec2(6.0, 4.0),
        egui::Align2::LEFT_TOP,
        view_title(state.panes[index].view.kind),
        egui::FontId::proportional(12.0),
        egui::Color32::from_gray(200),
    );
    // The 3D cursor: a red and white ring with a crosshair.
    if let Some(c) = screen_of(state, index, state.cursor_3d) {
        let c = to_screen(c);
        let red = egui::Color32::from_rgb(220, 60, 60);
        painter.circle_stroke(c, 7.0, egui::Stroke::new(1.5, red));
        painter.circle_stroke(c, 7.0, egui::Stroke::new(0.5, egui::Color32::WHITE));
        for (a, b) in [
            ((-12.0, 0.0), (-3.0, 0.0)),
            ((3.0, 0.0), (12.0, 0.0)),
            ((0.0, -12.0), (0.0, -3.0)),
            ((0.0, 3.0), (0.0, 12.0)),
        ] {
            painter.line_segment(
                [c + egui::vec2(a.0, a.1), c + egui::vec2(b.0, b.1)],
                egui::Stroke::new(1.0, egui::Color32::BLACK),
            );
        }
    }
    // Measure points and the line between them.
    let yellow = egui::Color32::from_rgb(250, 210, 60);
    let points: Vec<egui::Pos2> = [&state.measure.first, &state.measure.second]
        .into_iter()
        .flatten()
        .filter_map(|p| screen_of(state, index, p.world))
        .map(to_screen)
        .collect();
    for p in &points {
        painter.circle_filled(*p, 3.5, yellow);
    }
    if let [a, b] = points.as_slice() {
        painter.line_segment([*a, *b], egui::Stroke::new(1.5, yellow));
        if let Some(d) = state.measure.distance() {
            painter.text(
                a.lerp(*b, 0.5) + egui::vec2(4.0, -4.0),
                egui::Align2::LEFT_BOTTOM,
                riss_editor::inspect::format_scalar(d, state.precision),
                egui::FontId::monospace(12.0),
                yellow,
            );
        }
    }
    // The object snap: a marker shaped after its kind and a label in the pane whose
    // cursor found it, and the same 3D point as a small cross in the other views.
    if let Some(marker) = state.snap_marker()
        && let Some(p) = screen_of(state, index, marker.snap.world)
    {
        let p = to_screen(p);
        let green = egui::Color32::from_rgb(80, 230, 120);
        let stroke = egui::Stroke::new(1.5, green);
        if marker.pane == index {
            draw_snap_marker(&painter, p, marker.snap.kind, stroke);
            painter.text(
                p + egui::vec2(9.0, -9.0),
                egui::Align2::LEFT_BOTTOM,
                marker.snap.kind.name(),
                egui::FontId::proportional(12.0),
                green,
            );
        } else {
            let d = 4.0;
            painter.line_segment([p + egui::vec2(-d, -d), p + egui::vec2(d, d)], stroke);
            painter.line_segment([p + egui::vec2(-d, d), p + egui::vec2(d, -d)], stroke);
        }
    }
    // The base point of a move.
    if let Some(base) = state.base_point()
        && let Some(p) = screen_of(state, index, base)
    {
        let p = to_screen(p);
        let orange = egui::Color32::from_rgb(250, 150, 50);
        painter.circle_stroke(p, 5.0, egui::Stroke::new(1.5, orange));
        painter.circle_filled(p, 1.5, orange);
    }
    // The pivot of a transform in progress.
    if let Some((pane, pivot)) = state.tool_pivot()
        && let Some(p) = screen_of(state, index, pivot)
    {
        let p = to_screen(p);
        painter.circle_stroke(p, 4.0, egui::Stroke::new(1.5, egui::Color32::WHITE));
        if pane == index
            && let Some(hover) = &state.hover
            && hover.pane == index
        {
            painter.line_segment(
                [p, to_screen(hover.point)],
                egui::Stroke::new(1.0, egui::Color32::from_white_alpha(120)),
            );
        }
    }
    // The box being dragged.
    if let Some(PaneDrag::Box { pane, start, end }) = area_state.drag
        && pane == index
    {
        let r = egui::Rect::from_two_pos(to_screen(start), to_screen(end));
        painter.rect_filled(
            r,
            0.0,
            egui::Color32::from_rgba_unmultiplied(120, 170, 255, 30),
        );
        painter.rect_stroke(
            r,
            0.0,
            egui::Stroke::new(1.0, egui::Color32::from_rgb(120, 170, 255)),
            egui::StrokeKind::Inside,
        );
    }
    if state.measuring && state.hover.as_ref().is_some_and(|h| h.pane == index) {
        painter.text(
            rect.right_top() + egui::vec2(-6.0, 4.0),
            egui::Align2::RIGHT_TOP,
            "Measure: click two points (Esc ends)",
            egui::FontId::proportional(12.0),
            yellow,
        );
    }
}
