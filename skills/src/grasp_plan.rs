//! `PlanGrasp`: ask the planner for a grasp on the chosen object, with every other point above
//! the plane as obstacles.

use executive::{LeafContext, LeafError, NodeModel, Registry, RegistryError};
use interfaces::{GraspRequest, PointSet};

use crate::error::SkillError;
use crate::link::RobotLink;
use crate::stacking::standing_on;
use crate::values::{ArmChoice, KindChoice, Object, PlannedGrasp, Scene};

/// Registers `PlanGrasp`.
pub fn register(registry: &mut Registry) -> Result<(), RegistryError> {
    registry.register_async(
        NodeModel::action("PlanGrasp")
            .describe(
                "Plan a feasible, collision-free grasp on the object; the other objects and \
                 points above the plane are obstacles (for an object standing on another: \
                 planned from that one's top face, the points above it obstacles).",
            )
            .input::<Scene>("scene", "the perceived scene")
            .input::<Object>("object", "the object to grasp")
            .input_default::<KindChoice>("kind", "any", "any, side or top")
            .input_default::<ArmChoice>("arm", "auto", "auto, right or left")
            .output::<PlannedGrasp>("grasp", "the chosen grasp"),
        plan_grasp,
    )?;
    Ok(())
}

/// Every point above the plane that is not the object's.
pub(crate) fn obstacles(scene: &interfaces::SceneObjects, object_id: u32) -> PointSet {
    let mut bytes = scene.other_points.xyz_le_f32.clone();
    for o in scene.objects.iter().filter(|o| o.id != object_id) {
        bytes.extend_from_slice(&o.points.xyz_le_f32);
    }
    PointSet { xyz_le_f32: bytes }
}

/// How far above the face an object stands on an obstacle point must lie to be one, metres:
/// the face's own points, with the depth noise, stay below it (perception's lowest object
/// point above a plane is 8 mm within a metre), and every pose of the hand stays above it.
const ABOVE_FACE_M: f32 = 0.012;

/// The support to plan from and the obstacles above it: the plane and every other point, or,
/// for an object standing on another, that object's top face and the points above it (the
/// face under the object is below every pose of the hand).
fn support_and_obstacles(
    scene: &interfaces::SceneObjects,
    object: &interfaces::PerceivedObject,
    plane_height_m: f64,
) -> Result<(f64, PointSet), SkillError> {
    let all = obstacles(scene, object.id);
    let Some((below, face_z)) = standing_on(object, &scene.objects) else {
        return Ok((plane_height_m, all));
    };
    tracing::debug!(
        object = object.id,
        on = below.id,
        face_z,
        "the object stands on another: planning from its top face"
    );
    let points = all
        .to_points()
        .map_err(|e| SkillError::Task(format!("the scene's obstacle points are malformed: {e}")))?;
    let floor = face_z as f32 + ABOVE_FACE_M;
    let above: Vec<[f32; 3]> = points.into_iter().filter(|p| p[2] > floor).collect();
    Ok((face_z, PointSet::from_points(&above)))
}

async fn plan_grasp(ctx: LeafContext) -> Result<(), LeafError> {
    let Scene(scene) = ctx.input("scene")?;
    let Object(object) = ctx.input("object")?;
    let kind: KindChoice = ctx.input("kind")?;
    let arm: ArmChoice = ctx.input("arm")?;
    let link = ctx.resource::<RobotLink>()?.clone();
    let Some(plane) = &scene.plane else {
        return Err(SkillError::Task("the scene has no support plane".into()).into());
    };
    if object.points.is_empty() {
        return Err(SkillError::Task(format!(
            "object #{} carries no points (perceive with points)",
            object.id
        ))
        .into());
    }
    let state = link.state().await?;
    let mut geometry = link.geometry().with_lift(state.torso_lift_m);
    geometry.right.shoulder_base_m = state.right.shoulder_base_m;
    geometry.left.shoulder_base_m = state.left.shoulder_base_m;
    let (support_height_m, obstacles) = support_and_obstacles(&scene, &object, plane.height_m)?;
    let request = GraspRequest {
        object: object.points.clone(),
        obstacles,
        support_height_m,
        geometry: Some(geometry),
        kinds: kind.kinds(),
        arms: arm.arms(),
        with_candidates: false,
    };
    let plan = link.plan(&request).await?;
    let Some(grasp) = plan.chosen else {
        let mut reasons: Vec<(String, u32)> = plan.rejected.into_iter().collect();
        reasons.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let listed: Vec<String> = reasons.iter().map(|(r, n)| format!("{n} × {r}")).collect();
        return Err(SkillError::Task(format!(
            "no feasible grasp on object #{} at ({:.2}, {:.2}) m: {} candidates, rejected {}",
            object.id,
            object.centroid_m[0],
            object.centroid_m[1],
            plan.candidate_count,
            listed.join(", ")
        ))
        .into());
    };
    ctx.output("grasp", PlannedGrasp(grasp))?;
    Ok(())
}
