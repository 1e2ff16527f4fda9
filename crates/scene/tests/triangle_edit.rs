//! Triangle work on meshes and scenes against brute-force expectations: subsets keep the
//! exact triangles, flips reverse exactly the chosen ones, loose parts partition a mesh,
//! vertex moves refit the BVH so that picks agree with a loop over every triangle, and
//! nodes inserted and removed in bulk come back exactly.

use glam::{DVec3, Vec3};
use riss_math::Ray;
use riss_scene::topology::{
    grown_selection, loose_parts, selection_measures, shrunk_selection, similar_triangles,
    welded_vertices_of,
};
use riss_scene::{Mesh, Scene, Transform};

mod common;
use common::{brute_force, unit_cube};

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

/// A triangle as the bits of its corners, in its winding, rotated to start at its
/// smallest corner (a rotation keeps the winding).
type Corners = [[u32; 3]; 3];

fn corners(mesh: &Mesh, t: usize) -> Corners {
    let [a, b, c] = mesh.triangles()[t];
    let bits = |v: u32| mesh.positions()[v as usize].to_array().map(f32::to_bits);
    let tri = [bits(a), bits(b), bits(c)];
    let start = (0..3).min_by_key(|&k| tri[k]).unwrap();
    [tri[start], tri[(start + 1) % 3], tri[(start + 2) % 3]]
}

fn multiset(mesh: &Mesh) -> Vec<Corners> {
    let mut all: Vec<Corners> = (0..mesh.triangle_count())
        .map(|t| corners(mesh, t))
        .collect();
    all.sort_unstable();
    all
}

/// `count` unit cubes side by side, each with its own 8 vertices (so loose), with
/// normals, and a few repeated vertices as OBJ and STL have them.
fn cubes(count: usize) -> Mesh {
    let cube = unit_cube();
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for k in 0..count {
        let base = positions.len() as u32;
        let offset = Vec3::new(2.0 * k as f32, 0.0, 0.0);
        positions.extend(cube.positions().iter().map(|&p| p + offset));
        indices.extend(cube.triangles().iter().flatten().map(|&i| i + base));
    }
    // A repeated vertex: triangle 0 of cube 0 uses a copy of its first corner.
    let first = indices[0] as usize;
    positions.push(positions[first]);
    indices[0] = positions.len() as u32 - 1;
    let normals = riss_scene::compute_vertex_normals(&positions, &indices);
    Mesh::new(
        "cubes",
        positions,
        &indices,
        Some(normals),
        [0.5, 0.6, 0.7, 1.0],
    )
    .unwrap()
}

#[test]
fn subset_and_without_partition_the_triangles_exactly_and_drop_unused_vertices() {
    let mesh = cubes(5);
    let mut rng = Rng(0x1234_5678_9ABC_DEF1);
    for _ in 0..20 {
        let chosen: Vec<u32> = (0..mesh.triangle_count() as u32)
            .filter(|_| rng.next().is_multiple_of(3))
            .collect();
        let part = mesh.subset("part", &chosen);
        let rest = mesh.without(&chosen);
        assert_eq!(part.triangle_count(), chosen.len());
        assert_eq!(rest.triangle_count(), mesh.triangle_count() - chosen.len());
        let mut both = multiset(&part);
        both.extend(multiset(&rest));
        both.sort_unstable();
        assert_eq!(
            both,
            multiset(&mesh),
            "separate keeps every triangle exactly"
        );
        for piece in [&part, &rest] {
            let mut used = vec![false; piece.positions().len()];
            piece
                .triangles()
                .iter()
                .flatten()
                .for_each(|&v| used[v as usize] = true);
            assert!(used.iter().all(|&u| u), "no unused vertex is kept");
            assert_eq!(piece.normals().unwrap().len(), piece.positions().len());
            assert_eq!(piece.color(), mesh.color());
        }
        // Normals go with their vertices.
        for (k, &t) in chosen.iter().enumerate() {
            for c in 0..3 {
                let from = mesh.triangles()[t as usize][c] as usize;
                let to = part.triangles()[k][c] as usize;
                assert_eq!(part.normals().unwrap()[to], mesh.normals().unwrap()[from]);
            }
        }
    }
    // Everything and nothing.
    let all: Vec<u32> = (0..mesh.triangle_count() as u32).collect();
    assert_eq!(mesh.without(&all).triangle_count(), 0);
    assert_eq!(mesh.without(&all).positions().len(), 0);
    assert_eq!(multiset(&mesh.subset("all", &all)), multiset(&mesh));
    assert_eq!(mesh.subset("none", &[]).triangle_count(), 0);
}

#[test]
fn flipped_reverses_exactly_the_chosen_triangles_and_their_normals() {
    let mesh = cubes(3);
    let chosen: Vec<u32> = (0..mesh.triangle_count() as u32).step_by(3).collect();
    let flipped = mesh.flipped(&chosen);
    assert_eq!(flipped.triangle_count(), mesh.triangle_count());
    for t in 0..mesh.triangle_count() {
        let before = mesh.triangle_vertices(t);
        let after = flipped.triangle_vertices(t);
        let normal = |v: [DVec3; 3]| (v[1] - v[0]).cross(v[2] - v[0]);
        if chosen.contains(&(t as u32)) {
            assert_eq!(after, [before[0], before[2], before[1]]);
            assert!(normal(after).dot(normal(before)) < 0.0);
            for c in 0..3 {
                let n0 = mesh.normals().unwrap()[mesh.triangles()[t][c] as usize];
                let n1 = flipped.normals().unwrap()[flipped.triangles()[t][[0, 2, 1][c]] as usize];
                assert_eq!(n1, -n0, "the vertex normal turns round with its triangle");
            }
        } else {
            assert_eq!(after, before);
            for c in 0..3 {
                let n0 = mesh.normals().unwrap()[mesh.triangles()[t][c] as usize];
                let n1 = flipped.normals().unwrap()[flipped.triangles()[t][c] as usize];
                assert_eq!(n1, n0, "triangles not flipped keep their normals");
            }
        }
    }
    // Flipping the same triangles again gives the original triangles back.
    let twice = flipped.flipped(&chosen);
    for t in 0..mesh.triangle_count() {
        assert_eq!(twice.triangle_vertices(t), mesh.triangle_vertices(t));
    }
}

#[test]
fn loose_parts_partition_the_mesh_welding_repeated_vertices() {
    let mesh = cubes(7);
    let parts = loose_parts(&mesh);
    assert_eq!(
        parts.len(),
        7,
        "the repeated vertex welds back into its cube"
    );
    assert!(parts.iter().all(|p| p.len() == 12));
    let mut all: Vec<u32> = parts.concat();
    all.sort_unstable();
    assert_eq!(all, (0..mesh.triangle_count() as u32).collect::<Vec<_>>());
    // 100,000 loose triangles; degenerate ones and an edge shared by three triangles.
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for k in 0..100_000u32 {
        let x = (k % 1000) as f32 * 3.0;
        let y = (k / 1000) as f32 * 3.0;
        positions.extend([
            Vec3::new(x, y, 0.0),
            Vec3::new(x + 1.0, y, 0.0),
            Vec3::new(x, y + 1.0, 0.0),
        ]);
        indices.extend([3 * k, 3 * k + 1, 3 * k + 2]);
    }
    let fin = positions.len() as u32;
    positions.extend([
        Vec3::new(-10.0, 0.0, 0.0),
        Vec3::new(-10.0, 1.0, 0.0),
        Vec3::new(-11.0, 0.0, 0.0),
        Vec3::new(-9.0, 0.0, 0.0),
        Vec3::new(-10.0, 0.0, 1.0),
    ]);
    // Three triangles on the edge (fin, fin+1), and a degenerate one on its first vertex.
    indices.extend([
        fin,
        fin + 1,
        fin + 2,
        fin,
        fin + 1,
        fin + 3,
        fin,
        fin + 1,
        fin + 4,
        fin,
        fin,
        fin,
    ]);
    let many = Mesh::new("many", positions, &indices, None, [1.0; 4]).unwrap();
    let parts = loose_parts(&many);
    assert_eq!(parts.len(), 100_001);
    assert_eq!(
        parts.last().unwrap(),
        &vec![100_000, 100_001, 100_002, 100_003]
    );
}

#[test]
fn similar_grow_and_shrink_follow_the_faces_of_a_cube() {
    let mesh = cubes(2);
    // Triangle 2 is on -y of the first cube (its normal -y).
    let all = similar_triangles(&mesh, 2, 1.0, false);
    assert_eq!(all, vec![2, 3, 14, 15], "both cubes' -y faces");
    let connected = similar_triangles(&mesh, 2, 1.0, true);
    assert_eq!(
        connected,
        vec![2, 3],
        "only the face joined to the picked one"
    );
    // 90 degrees: every face but the opposite one, connected through edges.
    assert_eq!(similar_triangles(&mesh, 2, 90.0, true).len(), 10);
    assert!(similar_triangles(&mesh, 99, 10.0, false).is_empty());
    // Grow from one triangle: every triangle of its cube shares a vertex with... not all.
    let grown = grown_selection(&mesh, &[2]);
    assert!(grown.contains(&2) && grown.len() > 2 && grown.iter().all(|&t| t < 12));
    let whole: Vec<u32> = (0..12).collect();
    assert_eq!(
        grown_selection(&mesh, &whole),
        whole,
        "nothing joins the other cube"
    );
    assert_eq!(
        shrunk_selection(&mesh, &whole),
        whole,
        "a closed part has no border"
    );
    assert!(shrunk_selection(&mesh, &[2, 3]).is_empty());
}

#[test]
fn selection_measures_give_area_and_boxes_in_both_frames() {
    let mesh = cubes(1);
    let world = glam::DAffine3::from_scale_rotation_translation(
        DVec3::new(2.0, 3.0, 4.0),
        glam::DQuat::IDENTITY,
        DVec3::new(10.0, 0.0, 0.0),
    );
    let all: Vec<u32> = (0..12).collect();
    let m = selection_measures(&mesh, &world, &all);
    assert_eq!(m.triangles, 12);
    assert!((m.local_area - 6.0).abs() < 1e-12);
    // Faces 2x3 (two), 2x4 (two), 3x4 (two).
    assert!((m.world_area - 2.0 * (6.0 + 8.0 + 12.0)).abs() < 1e-9);
    assert_eq!(m.local_box.min, DVec3::splat(-0.5));
    assert_eq!(m.world_box.min, DVec3::new(9.0, -1.5, -2.0));
    assert_eq!(m.world_box.max, DVec3::new(11.0, 1.5, 2.0));
}

#[test]
fn moved_vertices_refit_the_bvh_and_picks_agree_with_brute_force() {
    // A grid big enough for a BVH, in a node with a transform.
    let n = 40;
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            positions.push(Vec3::new(i as f32, j as f32, 0.0));
        }
    }
    for j in 0..n {
        for i in 0..n {
            let v = j * (n + 1) + i;
            indices.extend([v, v + 1, v + n + 1, v + 1, v + n + 2, v + n + 1]);
        }
    }
    let mesh = Mesh::new("grid", positions, &indices, None, [1.0; 4]).unwrap();
    assert!(mesh.has_bvh());
    let mut scene = Scene::new();
    let id = scene.add_mesh(mesh);
    let node = scene
        .add_node(
            None,
            "grid",
            Transform {
                translation: DVec3::new(5.0, 0.0, 0.0),
                rotation: glam::DQuat::from_rotation_x(0.3),
                scale: DVec3::splat(0.5),
            },
            Some(id),
        )
        .unwrap();
    // Lift a patch of the grid's selected triangles by 7 local units.
    let patch: Vec<u32> = (0..indices.len() as u32 / 3)
        .filter(|t| t % 7 < 3 && t % 400 < 200)
        .collect();
    let vertices = welded_vertices_of(scene.mesh(id).unwrap(), &patch);
    let before_box = scene.node(node).unwrap().world_aabb();
    let moved: Vec<(u32, Vec3)> = vertices
        .iter()
        .map(|&v| {
            (
                v,
                scene.mesh(id).unwrap().positions()[v as usize] + Vec3::new(0.0, 0.0, 7.0),
            )
        })
        .collect();
    let revision = scene.mesh(id).unwrap().revision();
    // With normals, as files have them: those around the moved vertices follow.
    scene
        .edit_mesh(id, |m| {
            let mut with_normals = Mesh::new(
                "grid",
                m.positions().to_vec(),
                &m.triangles().concat(),
                Some(riss_scene::compute_vertex_normals(
                    m.positions(),
                    &m.triangles().concat(),
                )),
                [1.0; 4],
            )?;
            std::mem::swap(m, &mut with_normals);
            Ok(())
        })
        .unwrap();
    scene.edit_mesh(id, |m| m.move_vertices(&moved)).unwrap();
    let mesh = scene.mesh(id).unwrap();
    let indices = mesh.triangles().concat();
    let fresh = riss_scene::compute_vertex_normals(mesh.positions(), &indices);
    for (v, (got, want)) in mesh.normals().unwrap().iter().zip(&fresh).enumerate() {
        assert!(
            (*got - *want).length() < 1e-5,
            "normal {v}: {got} vs {want}"
        );
    }
    let used = riss_math::Aabb::from_points(indices.iter().map(|&v| mesh.positions()[v as usize]));
    assert_eq!(
        mesh.local_aabb(),
        used,
        "the box of the used vertices, exactly"
    );
    assert_ne!(scene.mesh(id).unwrap().revision(), revision);
    assert!(
        scene.node(node).unwrap().world_aabb() != before_box,
        "the box follows"
    );
    assert!((scene.mesh(id).unwrap().local_aabb().max.z - 7.0).abs() < 1e-6);
    let check = |scene: &Scene, rng: &mut Rng| {
        let b = scene.node(node).unwrap().world_aabb();
        for _ in 0..400 {
            let target = b.min + (b.max - b.min) * DVec3::new(rng.unit(), rng.unit(), rng.unit());
            let origin =
                target + DVec3::new(rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5) * 40.0;
            let Ok(ray) = Ray::new(origin, target - origin) else {
                continue;
            };
            let expected = brute_force(scene, &ray).first().map(|h| (h.1, h.2));
            let got = scene.pick(&ray).map(|h| (h.triangle, h.t));
            match (expected, got) {
                (None, None) => {}
                (Some((_, te)), Some((_, tg))) => assert!((te - tg).abs() <= 1e-9 * te.max(1.0)),
                other => panic!("pick {other:?} disagrees with brute force for {ray:?}"),
            }
        }
    };
    let mut rng = Rng(0xFACE_FEED_0123_4567);
    check(&scene, &mut rng);
    // After a rebuild the same.
    scene
        .edit_mesh(id, |m| {
            m.rebuild_bvh();
            Ok(())
        })
        .unwrap();
    check(&scene, &mut rng);
    // A bad index changes nothing.
    let bad = scene.edit_mesh(id, |m| m.move_vertices(&[(u32::MAX, Vec3::ZERO)]));
    assert!(bad.is_err());
    let nan = scene.edit_mesh(id, |m| m.move_vertices(&[(0, Vec3::NAN)]));
    assert!(nan.is_err());
    assert!(scene.mesh(id).unwrap().positions()[0].is_finite());
}

#[test]
fn nodes_inserted_and_removed_in_bulk_come_back_exactly() {
    let mut scene = Scene::new();
    let cube = scene.add_mesh(unit_cube());
    let root = scene
        .add_node(None, "root", Transform::IDENTITY, None)
        .unwrap();
    let a = scene
        .add_node(
            Some(root),
            "a",
            Transform::from_translation(DVec3::X),
            Some(cube),
        )
        .unwrap();
    let b = scene
        .add_node(Some(root), "b", Transform::IDENTITY, Some(cube))
        .unwrap();
    let pieces: Vec<(String, Option<riss_scene::MeshId>)> =
        (0..50).map(|k| (format!("p{k}"), Some(cube))).collect();
    let ids = scene.insert_siblings_after(a, pieces).unwrap();
    let children = scene.node(root).unwrap().children().to_vec();
    assert_eq!(children.len(), 52);
    assert_eq!(children[0], a);
    assert_eq!(&children[1..51], &ids[..]);
    assert_eq!(children[51], b);
    // Same parent transform as `a`: the same world box.
    assert_eq!(
        scene.node(ids[7]).unwrap().world_aabb(),
        scene.node(a).unwrap().world_aabb()
    );
    // Remove every other one, then restore.
    let some: Vec<_> = ids.iter().copied().step_by(2).collect();
    let removed = scene.remove_many(&some).unwrap();
    assert_eq!(scene.node(root).unwrap().children().len(), 27);
    assert!(scene.node(some[3]).is_none());
    scene.restore_many(removed).unwrap();
    assert_eq!(scene.node(root).unwrap().children(), &children[..]);
    let ray = Ray::new(DVec3::new(1.0, 0.0, 10.0), DVec3::NEG_Z).unwrap();
    assert!(
        scene
            .pick_all(&ray, &riss_scene::PickOptions::default())
            .iter()
            .any(|h| h.node == ids[0])
    );
    // Refused: a node under another listed one, a dead id.
    assert!(scene.remove_many(&[root, a]).is_err());
    assert!(
        scene
            .remove_many(&[riss_scene::NodeId::from_index(999)])
            .is_err()
    );
    assert_eq!(scene.node(root).unwrap().children().len(), 52);
}

#[test]
fn unique_names_count_on_after_the_stem() {
    let mut scene = Scene::new();
    for name in ["arm", "arm.001", "arm.003", "leg.002"] {
        scene
            .add_node(None, name, Transform::IDENTITY, None)
            .unwrap();
    }
    assert_eq!(
        scene.unique_names("arm", 3),
        ["arm.002", "arm.004", "arm.005"]
    );
    assert_eq!(scene.unique_names("arm.001", 1), ["arm.002"]);
    assert_eq!(scene.unique_names("hand", 2), ["hand", "hand.001"]);
    assert_eq!(scene.unique_names("leg.002", 1), ["leg.001"]);
    assert_eq!(scene.unique_names("v1.5", 1), ["v1.5"]);
    assert!(scene.unique_names("x", 0).is_empty());
}
