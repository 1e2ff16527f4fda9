//! Hidden lines against a brute-force oracle: sample points inside every visible piece are
//! seen (nothing along the ray to the viewer), those inside hidden pieces are not, and
//! every seen sample point of every extracted line lies on a visible piece. Random scenes
//! of boxes and cylinders (nested, touching, coplanar, mirrored and scaled nodes) and the
//! default scene, in principal, axonometric and oblique views.

use glam::{DQuat, DVec2, DVec3, Vec3};
use riss_drawing::lines::{LineOptions, extract_lines};
use riss_drawing::{DrawingOptions, DrawingView, ViewProjection, draw_view};
use riss_math::{Ray, WatertightRay};
use riss_scene::{Mesh, Scene, Transform};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn cuboid() -> Mesh {
    let p: Vec<Vec3> = (0..8)
        .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32) - 0.5)
        .collect();
    let indices = [
        0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6,
        1, 3, 5, 3, 7, 5,
    ];
    Mesh::new("box", p, &indices, None, [1.0; 4]).unwrap()
}

fn cylinder(segments: u32) -> Mesh {
    let mut p = Vec::new();
    for k in 0..segments {
        let a = k as f32 / segments as f32 * std::f32::consts::TAU;
        p.push(Vec3::new(0.5 * a.cos(), -0.5, 0.5 * a.sin()));
        p.push(Vec3::new(0.5 * a.cos(), 0.5, 0.5 * a.sin()));
    }
    let (bottom, top) = (p.len() as u32, p.len() as u32 + 1);
    p.push(Vec3::new(0.0, -0.5, 0.0));
    p.push(Vec3::new(0.0, 0.5, 0.0));
    let mut indices = Vec::new();
    for k in 0..segments {
        let (a0, a1) = (2 * k, 2 * k + 1);
        let (b0, b1) = (2 * ((k + 1) % segments), 2 * ((k + 1) % segments) + 1);
        indices.extend([a0, a1, b0, b0, a1, b1, bottom, a0, b0, top, b1, a1]);
    }
    Mesh::new("cylinder", p, &indices, None, [1.0; 4]).unwrap()
}

/// A thin closed cylinder around +Z from 0 to `length` whose caps are fans from one rim
/// vertex (no centre vertex): long sliver sides and sliver caps, as CAD exports make them.
fn fan_capped_cylinder(segments: u32, radius: f32, length: f32) -> Mesh {
    let mut p = Vec::new();
    for z in [0.0, length] {
        for k in 0..segments {
            let a = k as f32 / segments as f32 * std::f32::consts::TAU;
            p.push(Vec3::new(radius * a.cos(), radius * a.sin(), z));
        }
    }
    let n = segments;
    let mut indices = Vec::new();
    for k in 0..n {
        let next = (k + 1) % n;
        indices.extend([k, next, n + next, k, n + next, n + k]);
    }
    for k in 1..n - 1 {
        indices.extend([0, k + 1, k, n, n + k, n + k + 1]);
    }
    Mesh::new("rod", p, &indices, None, [1.0; 4]).unwrap()
}

/// Long thin rods in random directions, crossing each other: sliver triangles whose boxes
/// on the sheet are far larger than they are (split into slabs, narrowed by strips) and
/// runs of short rim edges that share occluder queries.
fn rods_scene(rng: &mut Rng) -> Scene {
    let mut scene = Scene::new();
    let rod = scene.add_mesh(fan_capped_cylinder(16, 0.06, 4.0));
    for k in 0..8 {
        let axis = DVec3::new(
            rng.unit() * 2.0 - 1.0,
            rng.unit() * 2.0 - 1.0,
            rng.unit() * 2.0 - 1.0,
        )
        .normalize();
        let t = Transform {
            translation: DVec3::new(
                rng.unit() * 3.0 - 1.5,
                rng.unit() * 3.0 - 1.5,
                rng.unit() * 3.0 - 1.5,
            ) - axis * 2.0,
            rotation: DQuat::from_rotation_arc(DVec3::Z, axis),
            scale: DVec3::ONE,
        };
        scene
            .add_node(None, format!("rod{k}"), t, Some(rod))
            .unwrap();
    }
    scene
}

/// Boxes and cylinders: some nested in a parent with its own transform, two touching
/// face to face (coplanar), one mirrored, one scaled non-uniformly.
fn random_scene(rng: &mut Rng) -> Scene {
    let mut scene = Scene::new();
    let b = scene.add_mesh(cuboid());
    let c = scene.add_mesh(cylinder(12));
    let group = scene
        .add_node(
            None,
            "group",
            Transform {
                translation: DVec3::new(0.3, 0.1, -0.2),
                rotation: DQuat::from_rotation_y(0.4),
                scale: DVec3::ONE,
            },
            None,
        )
        .unwrap();
    for k in 0..6 {
        let mesh = if rng.next().is_multiple_of(2) { b } else { c };
        let t = Transform {
            translation: DVec3::new(
                rng.unit() * 4.0 - 2.0,
                rng.unit() * 2.0,
                rng.unit() * 4.0 - 2.0,
            ),
            rotation: DQuat::from_euler(glam::EulerRot::YXZ, rng.unit() * 3.0, rng.unit(), 0.0),
            scale: DVec3::new(0.5 + rng.unit(), 0.5 + rng.unit(), 0.5 + rng.unit()),
        };
        let parent = (k % 3 == 0).then_some(group);
        scene
            .add_node(parent, format!("part{k}"), t, Some(mesh))
            .unwrap();
    }
    // Two boxes touching face to face, and a mirrored one.
    let at = DVec3::new(rng.unit(), 0.0, rng.unit());
    scene
        .add_node(None, "touch_a", Transform::from_translation(at), Some(b))
        .unwrap();
    scene
        .add_node(
            None,
            "touch_b",
            Transform::from_translation(at + DVec3::X),
            Some(b),
        )
        .unwrap();
    let mirrored = Transform {
        translation: DVec3::new(-1.0, 1.5, 1.0),
        rotation: DQuat::IDENTITY,
        scale: DVec3::new(-1.0, 0.7, 1.2),
    };
    scene.add_node(None, "mirrored", mirrored, Some(c)).unwrap();
    scene
}

/// Whether anything of the scene lies along the ray from `p` towards the viewer (the
/// projector reversed, up to the eye of a perspective view), beyond a tolerance of the
/// scene's size: every triangle tested.
fn seen(scene: &Scene, p: DVec3, projection: &ViewProjection, tolerance: f64) -> bool {
    let projector = projection.projector_at(p);
    let reach = match projection {
        ViewProjection::Central(c) => (c.eye() - p).length(),
        ViewProjection::Parallel(_) => f64::INFINITY,
    };
    let ray = Ray::new(p, -projector).unwrap();
    for (_, node) in scene.nodes() {
        let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
            continue;
        };
        if !node.effectively_visible() {
            continue;
        }
        let world = node.world_from_local();
        let watertight = WatertightRay::new(&ray);
        for t in 0..mesh.triangle_count() {
            let [a, b, c] = mesh.triangle_vertices(t).map(|v| world.transform_point3(v));
            // A face seen edge-on (the ray in its plane, to rounding) hides nothing: a ray
            // grazing it hits it anywhere along its length by rounding alone.
            let normal = (b - a).cross(c - a).normalize_or_zero();
            if normal.dot(projector).abs() < 1e-6 {
                continue;
            }
            if let Some(hit) = watertight.intersect(a, b, c, reach)
                && hit.t > tolerance
                && kept(projection, p - projector * hit.t)
            {
                return false;
            }
        }
    }
    true
}

/// Whether a perspective view's near plane keeps world point `p` (parallel views keep all).
fn kept(projection: &ViewProjection, p: DVec3) -> bool {
    projection
        .near_clip()
        .is_none_or(|plane| plane.distance(p) >= 0.0)
}

/// Whether `p` is seen, or `None` when that is ambiguous: the point lies within a hair
/// (on the sheet) of the outline of a triangle in front of it, where which side a ray
/// grazing that edge falls on decides nothing about the drawing.
fn seen_clearly(
    scene: &Scene,
    projection: &ViewProjection,
    p: DVec3,
    tolerance: f64,
    hair: f64,
) -> Option<bool> {
    let q = projection.project(p);
    for (_, node) in scene.nodes() {
        let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
            continue;
        };
        let world = node.world_from_local();
        // What the near plane of a perspective view keeps of each triangle.
        let parts = (0..mesh.triangle_count()).flat_map(|t| {
            let corners = mesh.triangle_vertices(t).map(|c| world.transform_point3(c));
            match projection.near_clip() {
                Some(plane) => plane.clip_triangle(corners),
                None => vec![corners],
            }
        });
        for corners in parts {
            let v = corners.map(|c| projection.project(c));
            if v.iter().all(|c| c.z >= q.z - tolerance) {
                continue;
            }
            for k in 0..3 {
                let (a, b) = (v[k], v[(k + 1) % 3]);
                let d = (b - a).truncate();
                if d.length() == 0.0 {
                    continue;
                }
                let s = ((q - a).truncate().dot(d) / d.length_squared()).clamp(0.0, 1.0);
                let near = a + (b - a) * s;
                if (near.truncate() - q.truncate()).length() < hair && near.z < q.z - tolerance {
                    return None;
                }
            }
        }
    }
    Some(seen(scene, p, projection, tolerance))
}

/// Distance from `p` to segment a-b (2D).
fn to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let s = ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0);
    (a + d * s - p).length()
}

fn check(scene: &Scene, view: DrawingView, what: &str) -> (usize, usize, usize) {
    check_within(scene, view, what, 1e-6)
}

/// [`check`] with samples within `hair` (of the scene's size) of an outline in front of
/// them left out as ambiguous.
fn check_within(scene: &Scene, view: DrawingView, what: &str, hair: f64) -> (usize, usize, usize) {
    let drawing = draw_view(scene, view, &DrawingOptions::default());
    let projection = view.projection(scene);
    let size = scene.visible_world_aabb().size().max_element();
    let tolerance = 1e-9 * size.max(1.0) * 10.0;
    let hair = hair * size.max(1.0);
    let (mut visible_samples, mut hidden_samples, mut ambiguous) = (0, 0, 0);
    for polyline in drawing.polylines() {
        let world: Vec<DVec3> = polyline.world().collect();
        for pair in world.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let length = (projection.project(b) - projection.project(a))
                .truncate()
                .length();
            if length < 1e-6 * size {
                continue;
            }
            for s in [0.31, 0.5, 0.69] {
                let p = a + (b - a) * s;
                let Some(is_seen) = seen_clearly(scene, &projection, p, tolerance, hair) else {
                    ambiguous += 1;
                    continue;
                };
                assert_eq!(
                    is_seen,
                    polyline.is_visible(),
                    "{what} {view}: {} piece of {} at {p} (from {a} to {b}) is {} by brute force",
                    if polyline.is_visible() {
                        "visible"
                    } else {
                        "hidden"
                    },
                    polyline.path,
                    if is_seen { "seen" } else { "not seen" }
                );
                if is_seen {
                    visible_samples += 1;
                } else {
                    hidden_samples += 1;
                }
            }
        }
    }
    // Completeness: every seen sample of every extracted line is on a visible piece.
    let lines = extract_lines(scene, projection.viewer(), &LineOptions::default());
    let visible: Vec<(DVec2, DVec2)> = drawing
        .polylines()
        .filter(|p| p.is_visible())
        .flat_map(|p| {
            let points: Vec<DVec2> = p.points().collect();
            points.windows(2).map(|w| (w[0], w[1])).collect::<Vec<_>>()
        })
        .collect();
    for line in &lines {
        for s in [0.23, 0.5, 0.77] {
            let p = line.a + (line.b - line.a) * s;
            if !kept(&projection, p)
                || seen_clearly(scene, &projection, p, tolerance, hair) != Some(true)
            {
                continue;
            }
            let q = projection.project(p).truncate();
            let near = visible
                .iter()
                .map(|&(a, b)| to_segment(q, a, b))
                .fold(f64::INFINITY, f64::min);
            assert!(
                near < 1e-7 * size.max(1.0),
                "{what} {view}: seen point {p} of a {:?} line of node {} is on no visible piece ({near})",
                line.kind,
                line.node
            );
        }
    }
    (visible_samples, hidden_samples, ambiguous)
}

const VIEWS: [DrawingView; 9] = [
    DrawingView::Front,
    DrawingView::Top,
    DrawingView::Right,
    DrawingView::Left,
    DrawingView::Isometric,
    DrawingView::Dimetric,
    DrawingView::Cavalier(45.0),
    DrawingView::Cabinet(30.0),
    DrawingView::Perspective(None),
];

/// At least `least` samples judged seen and as many hidden, and under 5 % ambiguous.
fn assert_judged_enough((seen, hidden, ambiguous): (usize, usize, usize), least: usize) {
    assert!(
        seen > least && hidden > least,
        "{seen} seen, {hidden} hidden"
    );
    assert!(
        ambiguous * 20 < seen + hidden,
        "{ambiguous} ambiguous samples of {}",
        seen + hidden
    );
}

/// [`check`] of every view of `rounds` scenes made by `make` from one seed; at least
/// `least` samples judged.
fn check_scenes(seed: u64, rounds: usize, make: fn(&mut Rng) -> Scene, what: &str, least: usize) {
    let mut rng = Rng(seed);
    let (mut seen_total, mut hidden_total, mut ambiguous_total) = (0, 0, 0);
    for round in 0..rounds {
        let scene = make(&mut rng);
        for view in VIEWS {
            let (v, h, a) = check(&scene, view, &format!("{what} {round}"));
            seen_total += v;
            hidden_total += h;
            ambiguous_total += a;
        }
    }
    assert_judged_enough((seen_total, hidden_total, ambiguous_total), least);
}

#[test]
fn pieces_agree_with_brute_force_on_random_scenes() {
    check_scenes(0x5EED_0FD2_A31A_6500, 6, random_scene, "scene", 1000);
}

#[test]
fn pieces_agree_with_brute_force_on_crossing_sliver_rods() {
    check_scenes(0x0D5_11FE_A5B0_2026, 1, rods_scene, "rods", 300);
}

/// Open parts, whose faces turned away from the viewer hide like the others: tubes (a
/// cylinder's side without its caps, seen inside through its ends) and boxes without a
/// lid, placed at random so that they overlap on the sheet. Their outlines fold: at a
/// tube's silhouette a face turned towards the viewer meets one turned away, both on one
/// side of the edge on the sheet.
fn open_parts_scene(rng: &mut Rng) -> Scene {
    let mut scene = Scene::new();
    let tube = {
        let closed = cylinder(12);
        // Each segment's four triangles: two of the side, then the two caps' (see
        // `cylinder`).
        let indices: Vec<u32> = closed
            .triangles()
            .chunks(4)
            .flat_map(|segment| segment[..2].iter().flatten().copied().collect::<Vec<_>>())
            .collect();
        Mesh::new(
            "tube",
            closed.positions().to_vec(),
            &indices,
            None,
            [1.0; 4],
        )
        .unwrap()
    };
    let tray = {
        let closed = cuboid();
        // The box without its top (+y) face, the triangles 6 and 7 (see `cuboid`).
        let indices: Vec<u32> = closed
            .triangles()
            .iter()
            .enumerate()
            .filter(|(t, _)| *t != 6 && *t != 7)
            .flat_map(|(_, tri)| *tri)
            .collect();
        Mesh::new(
            "tray",
            closed.positions().to_vec(),
            &indices,
            None,
            [1.0; 4],
        )
        .unwrap()
    };
    let (tube, tray) = (scene.add_mesh(tube), scene.add_mesh(tray));
    for k in 0..8 {
        let t = Transform {
            translation: DVec3::new(
                rng.unit() * 2.0 - 1.0,
                rng.unit() * 2.0 - 1.0,
                rng.unit() * 2.0 - 1.0,
            ),
            rotation: DQuat::from_euler(
                glam::EulerRot::YXZ,
                rng.unit() * 3.0,
                rng.unit() * 3.0,
                0.0,
            ),
            scale: DVec3::new(0.6 + rng.unit(), 0.6 + rng.unit(), 0.6 + rng.unit()),
        };
        let mesh = if k % 2 == 0 { tube } else { tray };
        scene
            .add_node(None, format!("open{k}"), t, Some(mesh))
            .unwrap();
    }
    scene
}

#[test]
fn pieces_agree_with_brute_force_on_open_parts() {
    check_scenes(
        0x0BE7_7A1B_5C0F_FEE5,
        3,
        open_parts_scene,
        "open parts",
        500,
    );
}

/// Thin closed cylinders of many segments, most along the axes, placed by baking their
/// transforms into f32 positions as exports do: at every silhouette a side face is seen
/// within rounding of edge-on, its two long edges a hair apart on the sheet and far apart
/// in depth.
fn baked_cylinders_scene(rng: &mut Rng) -> Scene {
    let rod = fan_capped_cylinder(64, 0.04, 8.0);
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for k in 0..10 {
        let axis = if k % 4 == 3 {
            DVec3::new(rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5).normalize()
        } else {
            [DVec3::X, DVec3::Y, DVec3::Z][k % 3]
        };
        let rotation = DQuat::from_rotation_arc(DVec3::Z, axis);
        let start = DVec3::new(
            rng.unit() * 16.0 - 8.0,
            rng.unit() * 16.0 - 8.0,
            rng.unit() * 16.0 - 8.0,
        );
        let base = positions.len() as u32;
        positions.extend(
            rod.positions()
                .iter()
                .map(|p| (start + rotation * p.as_dvec3()).as_vec3()),
        );
        indices.extend(rod.triangles().iter().flatten().map(|&i| base + i));
    }
    let mesh = Mesh::new("cylinders", positions, &indices, None, [1.0; 4]).unwrap();
    let mut scene = Scene::new();
    let mesh = scene.add_mesh(mesh);
    scene
        .add_node(None, "cylinders", Transform::IDENTITY, Some(mesh))
        .unwrap();
    scene
}

#[test]
fn silhouettes_of_baked_thin_cylinders_are_seen_wherever_nothing_covers_them() {
    // Only samples within a millionth of the tolerance of an outline in front are left
    // out: a silhouette next to its own side face seen edge-on, which does not cover
    // it, is judged like any other line.
    let mut rng = Rng(0xC7_11AD_E125_0003);
    let scene = baked_cylinders_scene(&mut rng);
    let (mut seen_total, mut hidden_total, mut ambiguous_total) = (0, 0, 0);
    for view in [DrawingView::Front, DrawingView::Top, DrawingView::Right] {
        let (v, h, a) = check_within(&scene, view, "baked cylinders", 1e-13);
        seen_total += v;
        hidden_total += h;
        ambiguous_total += a;
    }
    assert_judged_enough((seen_total, hidden_total, ambiguous_total), 300);
}

#[test]
fn perspective_views_from_inside_the_scene_agree_with_brute_force() {
    // Eyes among the parts, near planes cutting through some of them: strong perspective,
    // and what lies nearer than the near plane is cut away, lines and occluders alike.
    let mut rng = Rng(0x9E75_1DE5_CE4E_0001);
    let (mut seen_total, mut hidden_total, mut ambiguous_total) = (0, 0, 0);
    for round in 0..4 {
        let scene = random_scene(&mut rng);
        let eye = DVec3::new(rng.unit() * 2.0 - 1.0, 0.5 + rng.unit(), 2.5);
        let target = DVec3::new(rng.unit() - 0.5, 0.5, -1.0);
        let camera = riss_math::CentralProjection::new(eye, target, DVec3::Y, 0.3).unwrap();
        let (v, h, a) = check(
            &scene,
            DrawingView::Perspective(Some(camera)),
            &format!("scene {round}"),
        );
        seen_total += v;
        hidden_total += h;
        ambiguous_total += a;
    }
    assert_judged_enough((seen_total, hidden_total, ambiguous_total), 200);
}

#[test]
fn pieces_agree_with_brute_force_on_the_default_scene() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/default_scene.gltf"
    );
    let imported = riss_scene::import::import_file(std::path::Path::new(path)).unwrap();
    let scene = Scene::from_imported(imported).unwrap();
    for view in VIEWS {
        // Built of axis-aligned parts resting on each other, the default scene has many
        // edges exactly behind others (a box's back edges behind its front ones): those
        // samples are ambiguous, the rest must agree.
        let (seen, hidden, ambiguous) = check(&scene, view, "default scene");
        assert!(
            seen + hidden > 200 && ambiguous < seen + hidden,
            "{view}: {ambiguous} ambiguous, {seen} seen, {hidden} hidden"
        );
    }
}
