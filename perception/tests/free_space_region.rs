//! Free-space mode: with a region of the base frame, no support plane is looked for and the
//! objects are the clusters of the points inside the region (an object a person holds out).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/table_scene.rs"]
mod table_scene;

use interfaces::BaseBox;
use perception::{Perception, PerceptionParams};
use table_scene::{Solid, TableScene};

fn scene() -> TableScene {
    TableScene::dining_table(vec![
        // Tall: its upper part reaches into the region.
        Solid::Cylinder {
            x: 0.75,
            y: 0.15,
            radius: 0.04,
            height: 0.25,
        },
        // Low: entirely below the region.
        Solid::Box {
            x: 0.80,
            y: -0.20,
            yaw_rad: 0.3,
            length: 0.16,
            width: 0.08,
            height: 0.08,
        },
    ])
}

#[test]
fn only_the_points_inside_the_region_make_objects() {
    let truth = scene();
    let frame = truth.render(640, 480, 3);
    let region = BaseBox {
        min_m: [0.3, -0.6, 0.88],
        max_m: [1.3, 0.6, 1.4],
    };
    let mut perception = Perception::new(PerceptionParams::default());
    perception.set_region(Some(region));
    let (scene, _) = perception.perceive_frame(&frame).unwrap();
    assert_eq!(scene.objects.len(), 1, "{:?}", scene.note);
    let o = &scene.objects[0];
    assert!(
        (o.centroid_m[0] - 0.75).abs() < 0.03 && (o.centroid_m[1] - 0.15).abs() < 0.03,
        "{:?}",
        o.centroid_m
    );
    assert!(
        o.points_base
            .iter()
            .all(|p| { region.contains([f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]) })
    );
    // Its top is the cylinder's (0.74 + 0.25 m), measured from the region's bottom.
    assert!((o.height_m - (0.99 - 0.88)).abs() < 0.01, "{}", o.height_m);
    let support = scene.support.as_ref().unwrap();
    assert!((support.fit.offset_m - 0.88).abs() < 1e-9);

    // Back in table-top mode, both solids are there.
    perception.set_region(None);
    let (scene, _) = perception.perceive_frame(&frame).unwrap();
    assert_eq!(scene.objects.len(), 2, "{:?}", scene.note);
}
