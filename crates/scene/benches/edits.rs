//! Moving nodes of the pick bench's 10,000-node hierarchy (separate meshes): the subtree's
//! world transforms and boxes, the ancestors' boxes, the top-level BVH refitted and the
//! visible box, side by side with the full rebuild an edit cost before (every node's world
//! data and a new top-level BVH), printed as a ratio. Target: at most 1 ms per move.
//!
//! `cargo bench -p riss-scene --bench edits`

mod common;

use std::hint::black_box;
use std::time::{Duration, Instant};

use common::hierarchy_scene;
use criterion::Criterion;
use glam::DVec3;
use riss_scene::{NodeId, Scene};

/// Mean time of `run` over `iterations` calls.
fn mean(iterations: u32, mut run: impl FnMut(u32)) -> Duration {
    let start = Instant::now();
    for i in 0..iterations {
        run(i);
    }
    start.elapsed() / iterations
}

/// Nudges `node` back and forth by a hundredth of a unit (an interactive drag's step).
fn nudge(scene: &mut Scene, node: NodeId, i: u32) {
    let mut t = *scene.node(node).expect("live").local_transform();
    t.translation += DVec3::X * if i.is_multiple_of(2) { 0.01 } else { -0.01 };
    scene.set_local_transform(node, t).expect("finite");
}

fn main() {
    let mut criterion = Criterion::default()
        .configure_from_args()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let mut scene = hierarchy_scene(false, 7);
    let named = |scene: &Scene, name: &str| {
        scene
            .nodes()
            .find(|(_, n)| n.name() == name)
            .map(|(id, _)| id)
            .expect("the hierarchy names its nodes")
    };
    let group = named(&scene, "g4_5");
    let leaf = scene.node(group).expect("live").children()[37];
    let mut summary = Vec::new();
    for (what, node) in [("one leaf node", leaf), ("a group of 100 nodes", group)] {
        criterion.bench_function(&format!("move {what}"), |b| {
            let mut i = 0;
            b.iter(|| {
                nudge(&mut scene, node, i);
                i += 1;
            })
        });
        let refit = mean(400, |i| nudge(&mut scene, node, i));
        let rebuild = mean(20, |i| {
            nudge(&mut scene, node, i);
            scene.rebuild_world_data();
        });
        summary.push(format!(
            "move {what}: {:.1} us (target <= 1000 us: {}), with a full rebuild {:.1} us, {:.0}x",
            refit.as_secs_f64() * 1e6,
            if refit <= Duration::from_millis(1) {
                "met"
            } else {
                "MISSED"
            },
            rebuild.as_secs_f64() * 1e6,
            rebuild.as_secs_f64() / refit.as_secs_f64()
        ));
    }
    // The visible box is cached: a hover asks for it without walking the nodes.
    let visible = mean(10_000, |_| {
        black_box(scene.visible_world_aabb());
    });
    let walk = mean(100, |_| {
        black_box(
            scene
                .nodes()
                .filter(|(_, n)| n.effectively_visible())
                .fold(riss_math::DAabb::EMPTY, |b, (_, n)| {
                    b.union(&n.world_aabb())
                }),
        );
    });
    summary.push(format!(
        "visible world box: {:.2} ns cached, {:.1} us walking every node ({:.0}x)",
        visible.as_secs_f64() * 1e9,
        walk.as_secs_f64() * 1e6,
        walk.as_secs_f64() / visible.as_secs_f64().max(1e-12)
    ));
    criterion.final_summary();
    println!("\nedits summary:");
    for line in summary {
        println!("  {line}");
    }
}
