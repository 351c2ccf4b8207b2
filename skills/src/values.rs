//! The typed values skills pass to each other through the blackboard.
//!
//! Each wraps an `interfaces` message so it can carry a node-model type name (what Groot2 and
//! `mantis check` show) and travel as a typed blackboard entry; literals are JSON.

use std::str::FromStr;

use executive::{PortValue, Value, port_value_via_serde};
use interfaces::{Arm, Grasp, GraspKind, PerceivedObject, SceneObjects};
use serde::{Deserialize, Serialize};

/// A perceived scene: the support plane and the objects on it, in the base frame at the time
/// it was perceived.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Scene(pub SceneObjects);
port_value_via_serde!(Scene, "Scene");

/// One perceived object (with its points).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Object(pub PerceivedObject);
port_value_via_serde!(Object, "Object");

/// A planned grasp.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct PlannedGrasp(pub Grasp);
port_value_via_serde!(PlannedGrasp, "Grasp");

/// What an arm holds after a successful grasp, and how it was taken.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Held {
    /// The arm that holds it.
    pub arm: Arm,
    /// The grasp that took it (poses in the base frame of that moment).
    pub grasp: Grasp,
    /// Extents of the object `[length, width, height]`, metres, as perceived.
    pub extents_m: [f64; 3],
    /// Height of the grasp frame above the object's bottom, metres.
    pub grip_height_m: f64,
    /// Mean colour as perceived, when known.
    pub mean_rgb: Option<[u8; 3]>,
}
port_value_via_serde!(Held, "Held");

impl Held {
    /// What the grasp's arm holds after `grasp` took `object`, gripped `grip_height_m` above
    /// its bottom.
    pub fn new(grasp: Grasp, object: &PerceivedObject, grip_height_m: f64) -> Self {
        Held {
            arm: grasp.arm,
            grasp,
            extents_m: object.extents_m,
            grip_height_m,
            mean_rgb: object.mean_rgb,
        }
    }
}

/// Which arm a skill should use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArmChoice {
    /// Whichever the planner finds best.
    Auto,
    /// The right arm.
    Right,
    /// The left arm.
    Left,
}

impl ArmChoice {
    /// The arms this choice allows.
    pub fn arms(self) -> Vec<Arm> {
        match self {
            ArmChoice::Auto => vec![],
            ArmChoice::Right => vec![Arm::Right],
            ArmChoice::Left => vec![Arm::Left],
        }
    }
}

impl FromStr for ArmChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "auto" | "any" => Ok(ArmChoice::Auto),
            "right" => Ok(ArmChoice::Right),
            "left" => Ok(ArmChoice::Left),
            other => Err(format!(
                "`{other}` is not an arm; expected auto, right or left"
            )),
        }
    }
}

/// Which grasp kinds a plan may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KindChoice {
    /// Side or top, as the planner chooses.
    Any,
    /// Side grasps only.
    Side,
    /// Top grasps only.
    Top,
}

impl KindChoice {
    /// The kinds this choice allows.
    pub fn kinds(self) -> Vec<GraspKind> {
        match self {
            KindChoice::Any => vec![],
            KindChoice::Side => vec![GraspKind::Side],
            KindChoice::Top => vec![GraspKind::Top],
        }
    }
}

impl FromStr for KindChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "any" | "auto" => Ok(KindChoice::Any),
            "side" => Ok(KindChoice::Side),
            "top" => Ok(KindChoice::Top),
            other => Err(format!(
                "`{other}` is not a grasp kind; expected any, side or top"
            )),
        }
    }
}

/// How `SelectObject` ranks the objects that pass its filters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preference {
    /// Nearest to the robot (horizontal distance from the base origin).
    Closest,
    /// Largest footprint.
    Largest,
    /// Smallest footprint.
    Smallest,
    /// Tallest.
    Tallest,
    /// Flattest (lowest).
    Flattest,
}

impl FromStr for Preference {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "closest" => Ok(Preference::Closest),
            "largest" => Ok(Preference::Largest),
            "smallest" => Ok(Preference::Smallest),
            "tallest" => Ok(Preference::Tallest),
            "flattest" => Ok(Preference::Flattest),
            other => Err(format!(
                "`{other}` is not a preference; expected closest, largest, smallest, tallest or flattest"
            )),
        }
    }
}

/// Implements [`PortValue`] for a small enum written as a word in the XML.
macro_rules! word_port_value {
    ($t:ty, $name:expr) => {
        impl PortValue for $t {
            fn type_name() -> String {
                String::from($name)
            }
            fn parse_port(text: &str) -> Result<Self, String> {
                text.parse()
            }
            fn into_value(self) -> Value {
                Value::Object(std::sync::Arc::new(self))
            }
            fn from_value(value: &Value) -> Result<Self, String> {
                match value {
                    Value::Str(s) => s.parse(),
                    Value::Object(o) => o.as_any().downcast_ref::<$t>().copied().ok_or_else(|| {
                        format!("a {} value cannot be read as {}", o.type_name(), $name)
                    }),
                    other => Err(format!(
                        "a {} value cannot be read as {}",
                        other.type_name(),
                        $name
                    )),
                }
            }
        }
    };
}

word_port_value!(ArmChoice, "ArmChoice");
word_port_value!(KindChoice, "GraspKindChoice");
word_port_value!(Preference, "Preference");

/// A colour filter: `any`, a name (`red`, `green`, `blue`, `yellow`, `white`, `black`,
/// `orange`, `purple`, `brown`, `grey`) or `r;g;b` with components 0–255.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Colour(pub Option<[u8; 3]>);

impl FromStr for Colour {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let named = match s.trim() {
            "any" | "" => return Ok(Colour(None)),
            "red" => Some([210, 30, 30]),
            "green" => Some([40, 170, 60]),
            "blue" => Some([40, 60, 200]),
            "yellow" => Some([230, 200, 40]),
            "white" => Some([240, 240, 240]),
            "black" => Some([25, 25, 25]),
            "orange" => Some([240, 130, 20]),
            "purple" => Some([130, 40, 160]),
            "brown" => Some([130, 80, 40]),
            "grey" | "gray" => Some([128, 128, 128]),
            _ => None,
        };
        if let Some(rgb) = named {
            return Ok(Colour(Some(rgb)));
        }
        let parts: Vec<&str> = s.split(';').map(str::trim).collect();
        let rgb: Option<Vec<u8>> = parts.iter().map(|p| p.parse::<u8>().ok()).collect();
        match rgb.as_deref() {
            Some([r, g, b]) => Ok(Colour(Some([*r, *g, *b]))),
            _ => Err(format!(
                "`{s}` is not a colour; expected any, a name (red, green, blue, yellow, white, black, orange, purple, brown, grey) or r;g;b with 0–255"
            )),
        }
    }
}

word_port_value!(Colour, "Colour");

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn words_parse_and_errors_list_the_choices() {
        assert_eq!("left".parse::<ArmChoice>().unwrap(), ArmChoice::Left);
        assert!(
            "middle"
                .parse::<ArmChoice>()
                .unwrap_err()
                .contains("auto, right or left")
        );
        assert_eq!(
            "top".parse::<KindChoice>().unwrap().kinds(),
            vec![GraspKind::Top]
        );
        assert_eq!(
            "10;20;30".parse::<Colour>().unwrap(),
            Colour(Some([10, 20, 30]))
        );
        assert_eq!(
            "red".parse::<Colour>().unwrap(),
            Colour(Some([210, 30, 30]))
        );
        assert_eq!("any".parse::<Colour>().unwrap(), Colour(None));
        assert!("300;0;0".parse::<Colour>().is_err());
    }
}
