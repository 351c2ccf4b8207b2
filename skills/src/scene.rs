//! Perceiving the scene and choosing an object in it.

use executive::{LeafContext, LeafError, NodeModel, Registry, RegistryError};
use interfaces::{HeadCommand, PerceivedObject, SceneObjects, SupportBand};

use crate::error::{SkillError, require_reached};
use crate::link::RobotLink;
use crate::selection::{Criteria, select};
use crate::values::{Colour, Object, Preference, Scene};

/// Registers `PerceiveScene`, `SelectObject` and `SceneHasObject`.
pub fn register(registry: &mut Registry) -> Result<(), RegistryError> {
    registry.register_async(
        with_support_ports(NodeModel::action("PerceiveScene"))
            .describe("Perceive the support plane and the objects on it in a frame captured now.")
            .input_default::<u32>("min_objects", "1", "fail when fewer objects are seen")
            .output::<Scene>("scene", "the perceived scene")
            .output::<f64>("surface_height_m", "height of the support plane"),
        perceive_scene,
    )?;
    let selector = |model: NodeModel| {
        model
            .inout::<Scene>("scene", "the perceived scene")
            .input_default::<Preference>(
                "prefer",
                "closest",
                "closest, largest, smallest, tallest or flattest",
            )
            .input_default::<Colour>("colour", "any", "any, a colour name, or r;g;b to match")
            .input_default::<f64>(
                "colour_tolerance_deg",
                "14",
                "allowed hue difference, degrees",
            )
            .input_optional::<f64>("min_height_m", "objects lower than this are ignored")
            .input_optional::<f64>("max_height_m", "objects taller than this are ignored")
            .input_optional::<f64>(
                "min_extent_m",
                "objects whose footprint is smaller are ignored",
            )
            .input_optional::<f64>(
                "max_extent_m",
                "objects whose footprint is larger are ignored",
            )
            .input_default::<bool>(
                "skip_contained",
                "true",
                "ignore objects lying inside a larger object (a basket's contents)",
            )
    };
    registry.register_async(
        selector(NodeModel::action("SelectObject"))
            .describe(
                "Choose an object of the scene: filtered by colour and size, ranked by preference.",
            )
            .output::<Object>("object", "the chosen object"),
        select_object,
    )?;
    registry.register_async(
        with_support_ports(selector(NodeModel::action("SearchObject")))
            .describe(
                "Look for an object: for each head pan in turn, perceive and select; stops at \
                 the first view where an object passes the filters.",
            )
            .input_default::<Vec<f64>>(
                "pans_rad",
                "0;0.45;-0.45;0.8;-0.8",
                "head pans to try in order, radians (positive left)",
            )
            .input_default::<f64>("tilt_rad", "0.75", "head tilt while searching, radians")
            .output::<Object>("object", "the chosen object")
            .output::<f64>("surface_height_m", "height of the support plane"),
        search_object,
    )?;
    registry.register_sync(
        selector(NodeModel::condition("SceneHasObject"))
            .describe("SUCCESS when the scene holds an object that passes the filters."),
        scene_has_object,
    )?;
    Ok(())
}

/// Perceives a fresh frame and requires a support plane in it (in `support` when given, else
/// in perception's band for tables and shelves).
pub(crate) async fn perceive_plane(
    link: &RobotLink,
    when: &str,
    support: Option<SupportBand>,
) -> Result<SceneObjects, SkillError> {
    let scene = link.perceive(support).await?;
    if tracing::enabled!(tracing::Level::DEBUG) {
        let seen: Vec<String> = scene
            .objects
            .iter()
            .map(crate::selection::describe)
            .collect();
        let plane = scene.plane.as_ref().map(|p| p.height_m);
        tracing::debug!(when, ?plane, note = ?scene.note, others = scene.other_points.xyz_le_f32.len() / 12, objects = %seen.join("; "), "perceived");
    }
    if scene.plane.is_none() {
        let why = scene
            .note
            .clone()
            .unwrap_or_else(|| "no plane found".into());
        return Err(SkillError::Task(format!(
            "no support plane in view {when}: {why}"
        )));
    }
    Ok(scene)
}

async fn perceive_scene(ctx: LeafContext) -> Result<(), LeafError> {
    let min_objects: u32 = ctx.input("min_objects")?;
    let link = ctx.resource::<RobotLink>()?.clone();
    let scene = perceive_plane(&link, "", support_band(&ctx)?).await?;
    let height = scene.plane.as_ref().map(|p| p.height_m).unwrap_or_default();
    if (scene.objects.len() as u32) < min_objects {
        return Err(SkillError::Task(format!(
            "perceived {} objects on the surface at {height:.2} m, need {min_objects}",
            scene.objects.len()
        ))
        .into());
    }
    ctx.output("surface_height_m", height)?;
    ctx.output("scene", Scene(scene))?;
    Ok(())
}

/// The support band of the `support_min_m` and `support_max_m` ports: both or neither.
pub(crate) fn support_band(ctx: &LeafContext) -> Result<Option<SupportBand>, LeafError> {
    match (
        ctx.has_input("support_min_m"),
        ctx.has_input("support_max_m"),
    ) {
        (false, false) => Ok(None),
        (true, true) => {
            let band = SupportBand {
                min_height_m: ctx.input("support_min_m")?,
                max_height_m: ctx.input("support_max_m")?,
            };
            if band.min_height_m < band.max_height_m {
                Ok(Some(band))
            } else {
                Err(SkillError::Task(format!(
                    "support_min_m {} must be below support_max_m {}",
                    band.min_height_m, band.max_height_m
                ))
                .into())
            }
        }
        _ => Err(SkillError::Task(
            "give both support_min_m and support_max_m (the support plane's height band), or \
             neither"
                .into(),
        )
        .into()),
    }
}

/// The optional ports of a support band.
pub(crate) fn with_support_ports(model: NodeModel) -> NodeModel {
    model
        .input_optional::<f64>(
            "support_min_m",
            "lowest support plane height to look for, metres (-0.05 with 0.1 for the floor)",
        )
        .input_optional::<f64>(
            "support_max_m",
            "highest support plane height to look for, metres (default: tables and shelves)",
        )
}

fn criteria(ctx: &LeafContext) -> Result<Criteria, LeafError> {
    let optional = |port: &str| -> Result<Option<f64>, LeafError> {
        Ok(if ctx.has_input(port) {
            Some(ctx.input(port)?)
        } else {
            None
        })
    };
    Ok(Criteria {
        prefer: ctx.input("prefer")?,
        colour: if ctx.has_input("colour") {
            ctx.input::<Colour>("colour")?.0
        } else {
            None
        },
        colour_tolerance_deg: ctx.input("colour_tolerance_deg")?,
        min_height_m: optional("min_height_m")?,
        max_height_m: optional("max_height_m")?,
        min_extent_m: optional("min_extent_m")?,
        max_extent_m: optional("max_extent_m")?,
        skip_contained: ctx.input("skip_contained")?,
    })
}

async fn select_object(ctx: LeafContext) -> Result<(), LeafError> {
    let Scene(scene) = ctx.input("scene")?;
    let criteria = criteria(&ctx)?;
    let object = select(&scene.objects, &criteria).map_err(SkillError::Task)?;
    ctx.output("object", Object(object.clone()))?;
    Ok(())
}

async fn search_object(ctx: LeafContext) -> Result<(), LeafError> {
    let pans: Vec<f64> = ctx.input("pans_rad")?;
    let tilt_rad: f64 = ctx.input("tilt_rad")?;
    let criteria = criteria(&ctx)?;
    let support = support_band(&ctx)?;
    let link = ctx.resource::<RobotLink>()?.clone();
    let mut last = String::from("no head pans to try");
    for pan_rad in pans {
        let head = link.head(&HeadCommand { pan_rad, tilt_rad }).await?;
        require_reached(head, "turn the head")?;
        let view = format!("with the head at {pan_rad:.2} rad");
        let scene = match perceive_plane(&link, &view, support).await {
            Ok(scene) => scene,
            Err(e) => {
                last = e.to_string();
                continue;
            }
        };
        match select(&scene.objects, &criteria) {
            Ok(object) => {
                let object = object.clone();
                let height = scene.plane.as_ref().map(|p| p.height_m).unwrap_or_default();
                ctx.output("object", Object(object))?;
                ctx.output("surface_height_m", height)?;
                ctx.output("scene", Scene(scene))?;
                return Ok(());
            }
            Err(e) => last = format!("with the head at {pan_rad:.2} rad: {e}"),
        }
    }
    Err(SkillError::Task(format!("searched every head pan; last view: {last}")).into())
}

/// Turns the head towards a point of the base frame, keeping its tilt.
pub(crate) async fn look_towards(link: &RobotLink, xy: [f64; 2]) -> Result<(), SkillError> {
    let state = link.state().await?;
    let pan_rad = xy[1].atan2(xy[0]).clamp(-1.5, 1.5);
    let head = link
        .head(&HeadCommand {
            pan_rad,
            tilt_rad: state.head_tilt_rad,
        })
        .await?;
    require_reached(head, "turn the head").map(|_| ())
}

/// Height of the depth camera above the shoulders of a Cosero-like robot (the pan-tilt joint
/// 0.35 m above them, the optical centre 0.05 m above the joint), metres.
const CAMERA_ABOVE_SHOULDER_M: f64 = 0.40;

/// Points the head at a point of the base frame: pan towards it, tilt down to it from the
/// camera's height.
pub(crate) async fn look_at_point(link: &RobotLink, p: [f64; 3]) -> Result<(), SkillError> {
    let state = link.state().await?;
    let camera_z = state.right.shoulder_base_m[2] + CAMERA_ABOVE_SHOULDER_M;
    let pan_rad = p[1].atan2(p[0]).clamp(-1.5, 1.5);
    let tilt_rad = (camera_z - p[2]).atan2(p[0].hypot(p[1])).clamp(0.0, 1.3);
    let head = link.head(&HeadCommand { pan_rad, tilt_rad }).await?;
    require_reached(head, "point the head").map(|_| ())
}

fn scene_has_object(ctx: &LeafContext) -> Result<bool, LeafError> {
    let Scene(scene) = ctx.input("scene")?;
    let criteria = criteria(ctx)?;
    Ok(select(&scene.objects, &criteria).is_ok())
}

/// The object of `scene` nearest to where `previous` is expected now (base frame, metres),
/// if one lies within 0.12 m of it.
pub(crate) fn find_again(
    scene: &SceneObjects,
    expected_xy: [f64; 2],
    previous: &PerceivedObject,
) -> Option<PerceivedObject> {
    let size = |o: &PerceivedObject| o.extents_m[0].max(o.extents_m[1]);
    scene
        .objects
        .iter()
        .map(|o| {
            let d = (o.centroid_m[0] - expected_xy[0]).hypot(o.centroid_m[1] - expected_xy[1]);
            (d + 0.5 * (size(o) - size(previous)).abs(), d, o)
        })
        .filter(|(_, d, o)| *d < 0.12 + size(o).max(size(previous)) / 2.0)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, _, o)| o.clone())
}
