//! A plan on a camera-captured scene drawn like the seed paper's Fig. 3: rejected candidates
//! faint, feasible ones red and sized by score, the chosen one as an RGB frame.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use fixture::{RIGHT_ARM_SPOT, TABLE_Z_M, can, scene, table_ii_object};
use interfaces::RobotGeometry;
use planner::{PlannerOptions, RenderOptions, plan, render_top_down};

#[test]
fn tea_box_plan_renders_as_a_png() {
    let sc = scene(
        table_ii_object("tea box", RIGHT_ARM_SPOT, 0.5),
        vec![can("can", [0.47, -0.01], 0.033, 0.12)],
        31,
    );
    let opts = PlannerOptions {
        with_candidates: true,
        ..Default::default()
    };
    let p = plan(
        &sc.object,
        &sc.obstacles,
        TABLE_Z_M,
        &RobotGeometry::cosero(),
        &opts,
    )
    .unwrap();
    let img = render_top_down(&p, &sc.object, &sc.obstacles, &RenderOptions::default());
    let chosen = p.chosen.unwrap();
    let (c, r) = img
        .pixel_of([chosen.grasp_pose.position[0], chosen.grasp_pose.position[1]])
        .unwrap();
    assert_eq!(
        img.pixel(c, r),
        Some([0, 0, 230]),
        "the chosen grasp's centre"
    );
    let mut png = Vec::new();
    img.write_png(&mut png).unwrap();
    assert!(png.len() > 1000);
    if let Some(dir) = std::env::var_os("MANTIS_RENDER_DIR") {
        std::fs::write(std::path::Path::new(&dir).join("fig3_tea_box.png"), &png).unwrap();
    }
}
