#![allow(clippy::unwrap_used, clippy::expect_used)]
use std::time::Instant;
fn cpu_ns() -> u64 { std::fs::read_to_string("/proc/thread-self/schedstat").unwrap().split_whitespace().next().unwrap().parse().unwrap() }
fn main() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/pick_and_place.toml");
    let scenario = sim::Scenario::load(&path).unwrap();
    let mut s = sim::Simulation::new(&scenario, 7).unwrap();
    s.head(&interfaces::HeadCommand { pan_rad: 0.0, tilt_rad: 0.75 });
    let w = &s.world;
    let t_cam = w.t_map_base() * sim::render::t_base_camera_of(w);
    let i = interfaces::Intrinsics::kinect(640, 480);
    let intr = [i.fx as f32, i.fy as f32, i.cx as f32, i.cy as f32];
    for _ in 0..3 { sim::render::cast_image(w, &t_cam, intr, 640, 480); }
    let t = Instant::now();
    let c0 = cpu_ns();
    for _ in 0..9 { sim::render::cast_image(w, &t_cam, intr, 640, 480); }
    println!("cast cpu per frame {} ms", (cpu_ns() - c0) as f64 / 9e6);
    let c0 = cpu_ns();
    for _ in 0..9 { s.noise.apply(&sim::render::cast_image(w, &t_cam, intr, 640, 480), 1, 1); }
    println!("cast+noise cpu per frame {} ms", (cpu_ns() - c0) as f64 / 9e6);
    println!("cast10 {:?}", t.elapsed());
    let mut empty = w.clone(); empty.bodies.clear();
    let c0 = cpu_ns();
    for _ in 0..9 { sim::render::cast_image(&empty, &t_cam, intr, 640, 480); }
    println!("floor only cpu per frame {} ms", (cpu_ns() - c0) as f64 / 9e6);
    for keep in 0..w.bodies.len() {
        let mut one = w.clone(); one.bodies = vec![w.bodies[keep].clone()];
        let c0 = cpu_ns();
        for _ in 0..9 { sim::render::cast_image(&one, &t_cam, intr, 640, 480); }
        println!("{} cpu per frame {} ms", w.bodies[keep].name, (cpu_ns() - c0) as f64 / 9e6);
    }
    let t = Instant::now();
    let img = sim::render::cast_image(w, &t_cam, intr, 640, 480);
    println!("cast {:?}", t.elapsed());
    let t = Instant::now();
    let _ = s.noise.apply(&img, 1, 1);
    println!("noise {:?}", t.elapsed());
    let mut counts = std::collections::BTreeMap::new();
    for id in &img.ids { *counts.entry(*id).or_insert(0) += 1; }
    println!("{counts:?}");
    for (k, b) in w.bodies.iter().enumerate() { println!("{k} {} parts {}", b.name, b.parts.len()); }
}
